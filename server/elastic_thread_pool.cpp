#include "server/elastic_thread_pool.hpp"

#include <algorithm>

namespace millkin::server {

ElasticThreadPool::ElasticThreadPool(std::size_t core, std::size_t max, std::chrono::milliseconds idle)
    : core_(std::max<std::size_t>(core, 1)), max_(std::max(max, std::max<std::size_t>(core, 1))), idle_(idle) {
  std::lock_guard lock(mutex_);
  for (std::size_t k = 0; k < core_; ++k) {
    ++alive_;
    threads_.emplace_back([this] { work(true); });
  }
}

ElasticThreadPool::~ElasticThreadPool() { shutdown(); }

void ElasticThreadPool::enqueue(std::function<void()> fn) {
  std::lock_guard lock(mutex_);
  reap_locked();
  jobs_.push_back(std::move(fn));
  if (waiting_ >= jobs_.size()) {
    wake_.notify_one();
  } else if (alive_ < max_) {  // every thread busy: one more, up to the cap
    ++alive_;
    threads_.emplace_back([this] { work(false); });
  }
}

void ElasticThreadPool::work(bool core) {
  std::unique_lock lock(mutex_);
  for (;;) {
    ++waiting_;
    const bool got = core ? (wake_.wait(lock, [this] { return stopping_ || !jobs_.empty(); }), true)
                          : wake_.wait_for(lock, idle_, [this] { return stopping_ || !jobs_.empty(); });
    --waiting_;
    if (jobs_.empty() && (stopping_ || !got)) break;  // stopping, or an extra thread idle too long
    auto fn = std::move(jobs_.front());
    jobs_.pop_front();
    lock.unlock();
    fn();
    lock.lock();
  }
  --alive_;
  ended_.push_back(std::this_thread::get_id());
}

void ElasticThreadPool::reap_locked() {
  for (const auto id : ended_) {
    const auto t = std::find_if(threads_.begin(), threads_.end(), [id](const std::thread& x) { return x.get_id() == id; });
    if (t != threads_.end()) {
      t->join();  // it has left work(): the join is immediate
      threads_.erase(t);
    }
  }
  ended_.clear();
}

void ElasticThreadPool::shutdown() {
  std::list<std::thread> all;
  {
    std::lock_guard lock(mutex_);
    if (stopping_ && threads_.empty()) return;
    stopping_ = true;
    all.swap(threads_);
    ended_.clear();
  }
  wake_.notify_all();
  for (auto& t : all) t.join();
}

std::size_t ElasticThreadPool::threads() const {
  std::lock_guard lock(mutex_);
  return alive_;
}

}  // namespace millkin::server
