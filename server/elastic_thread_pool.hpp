#pragma once
// The HTTP connection pool. httplib gives each connection a thread for its whole keep-alive life, so with
// a fixed pool a few slow clients (one per thread) stall every other request, /health included (issue 11,
// finding 7: 16 slow connections blocked /health for 50 s). This pool keeps `core` threads and, when all
// are busy, starts more up to `max` (the connection cap); a thread beyond `core` ends after `idle` without
// work. Past the cap new connections wait in order for a free thread.
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <deque>
#include <functional>
#include <list>
#include <mutex>
#include <thread>

#include <httplib.h>

namespace millkin::server {

class ElasticThreadPool : public httplib::TaskQueue {
 public:
  ElasticThreadPool(std::size_t core, std::size_t max, std::chrono::milliseconds idle = std::chrono::seconds(30));
  ~ElasticThreadPool() override;
  void enqueue(std::function<void()> fn) override;
  void shutdown() override;

  std::size_t threads() const;  // now running (for tests and /metrics)

 private:
  void work(bool core);
  void reap_locked();  // joins threads that have ended

  const std::size_t core_, max_;
  const std::chrono::milliseconds idle_;
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<std::function<void()>> jobs_;
  std::list<std::thread> threads_;
  std::list<std::thread::id> ended_;
  std::size_t alive_ = 0, waiting_ = 0;
  bool stopping_ = false;
};

}  // namespace millkin::server
