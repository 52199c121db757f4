#pragma once
// The local executor: a bounded queue in memory (SQLite remains the truth) and a fixed pool of worker
// threads, plus a watchdog that stops jobs past the server's time limit.
#include <chrono>
#include <condition_variable>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include "server/executor.hpp"
#include "server/job_runner.hpp"

namespace millkin::server {

class LocalExecutor : public Executor {
 public:
  LocalExecutor(JobRunner& runner, std::size_t workers, std::size_t queue_limit);
  ~LocalExecutor() override;

  bool try_reserve() override;
  void release_reservation() override;
  void submit(const std::string& job_id) override;
  void resume(const std::string& job_id) override;
  void cancel(const std::string& job_id) override;
  std::size_t queued() const override;
  std::size_t running() const override;
  std::size_t capacity() const override { return queue_limit_; }
  std::size_t workers() const override { return threads_.size(); }
  void stop() override;

 private:
  struct Running {
    std::shared_ptr<RunControl> control;
    std::chrono::steady_clock::time_point started;
  };
  void work();
  void watch();

  JobRunner& runner_;
  const std::size_t queue_limit_;
  mutable std::mutex mutex_;
  std::condition_variable wake_;           // workers
  std::condition_variable watchdog_wake_;  // the watchdog, so a submit never wakes it instead of a worker
  std::deque<std::string> queue_;
  std::size_t reserved_ = 0;
  std::map<std::string, Running> running_;
  bool stopping_ = false;
  std::vector<std::thread> threads_;
  std::thread watchdog_;
};

}  // namespace millkin::server
