#pragma once
// Counters for GET /metrics, rendered in the Prometheus text exposition format (version 0.0.4).
#include <atomic>
#include <map>
#include <mutex>
#include <string>

namespace millkin::server {

struct QueueGauges {
  std::map<std::string, long> jobs_by_status;
  std::size_t queued = 0, running = 0, capacity = 0, workers = 0;
};

class Metrics {
 public:
  void request(int status, double seconds);
  void job_submitted() { ++submitted_; }
  void job_reused() { ++reused_; }
  void queue_rejected() { ++rejected_; }
  void job_finished(const std::string& end_state, double seconds);
  std::string render(const QueueGauges& gauges) const;

 private:
  mutable std::mutex mutex_;
  std::map<int, long> requests_by_status_;
  double request_seconds_sum_ = 0;
  long request_count_ = 0;
  std::map<std::string, long> finished_by_state_;
  double job_seconds_sum_ = 0;
  std::atomic<long> submitted_{0}, reused_{0}, rejected_{0};
};

}  // namespace millkin::server
