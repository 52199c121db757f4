#include "server/local_executor.hpp"

#include <algorithm>

namespace millkin::server {

LocalExecutor::LocalExecutor(JobRunner& runner, std::size_t workers, std::size_t queue_limit)
    : runner_(runner), queue_limit_(queue_limit) {
  for (std::size_t i = 0; i < std::max<std::size_t>(1, workers); ++i) threads_.emplace_back([this] { work(); });
  if (runner_.job_timeout().count() > 0) watchdog_ = std::thread([this] { watch(); });
}

LocalExecutor::~LocalExecutor() { stop(); }

bool LocalExecutor::try_reserve() {
  std::lock_guard lock(mutex_);
  if (stopping_ || queue_.size() + reserved_ >= queue_limit_) return false;
  ++reserved_;
  return true;
}

void LocalExecutor::release_reservation() {
  std::lock_guard lock(mutex_);
  if (reserved_ > 0) --reserved_;
}

void LocalExecutor::submit(const std::string& job_id) {
  {
    std::lock_guard lock(mutex_);
    if (reserved_ > 0) --reserved_;
    queue_.push_back(job_id);
  }
  wake_.notify_one();
}

void LocalExecutor::resume(const std::string& job_id) {
  {
    std::lock_guard lock(mutex_);
    queue_.push_back(job_id);
  }
  wake_.notify_one();
}

void LocalExecutor::cancel(const std::string& job_id) {
  std::lock_guard lock(mutex_);
  std::erase(queue_, job_id);  // the store already says dismissed; a worker would skip it anyway
  if (auto it = running_.find(job_id); it != running_.end()) it->second.control->request_stop(StopReason::kUserCancel);
}

std::size_t LocalExecutor::queued() const {
  std::lock_guard lock(mutex_);
  return queue_.size();
}

std::size_t LocalExecutor::running() const {
  std::lock_guard lock(mutex_);
  return running_.size();
}

void LocalExecutor::stop() {
  {
    std::lock_guard lock(mutex_);
    if (stopping_ && threads_.empty()) return;
    stopping_ = true;
    for (auto& [id, r] : running_) r.control->request_stop(StopReason::kShutdown);
  }
  wake_.notify_all();
  watchdog_wake_.notify_all();
  for (auto& t : threads_)
    if (t.joinable()) t.join();
  threads_.clear();
  if (watchdog_.joinable()) watchdog_.join();
}

void LocalExecutor::work() {
  std::unique_lock lock(mutex_);
  while (true) {
    wake_.wait(lock, [this] { return stopping_ || !queue_.empty(); });
    if (stopping_) return;  // queued jobs stay accepted in the store and run at the next start
    const std::string id = queue_.front();
    queue_.pop_front();
    auto control = std::make_shared<RunControl>();
    running_[id] = {control, std::chrono::steady_clock::now()};
    lock.unlock();
    runner_.run(id, *control);
    lock.lock();
    running_.erase(id);
  }
}

void LocalExecutor::watch() {
  std::unique_lock lock(mutex_);
  const auto limit = runner_.job_timeout();
  while (!stopping_) {
    watchdog_wake_.wait_for(lock, std::chrono::milliseconds(100));
    const auto now = std::chrono::steady_clock::now();
    for (auto& [id, r] : running_)
      if (now - r.started > limit) r.control->request_stop(StopReason::kTimeout);
  }
}

}  // namespace millkin::server
