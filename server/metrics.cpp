#include "server/metrics.hpp"

#include <sstream>

namespace millkin::server {

void Metrics::request(int status, double seconds) {
  std::lock_guard lock(mutex_);
  ++requests_by_status_[status];
  request_seconds_sum_ += seconds;
  ++request_count_;
}

void Metrics::job_finished(const std::string& end_state, double seconds) {
  std::lock_guard lock(mutex_);
  ++finished_by_state_[end_state];
  job_seconds_sum_ += seconds;
}

std::string Metrics::render(const QueueGauges& g) const {
  std::ostringstream o;
  std::lock_guard lock(mutex_);
  o << "# HELP millkin_http_requests_total HTTP requests answered, by status code.\n"
    << "# TYPE millkin_http_requests_total counter\n";
  for (const auto& [code, n] : requests_by_status_)
    o << "millkin_http_requests_total{code=\"" << code << "\"} " << n << "\n";
  o << "# HELP millkin_http_request_duration_seconds Time spent in request handlers.\n"
    << "# TYPE millkin_http_request_duration_seconds summary\n"
    << "millkin_http_request_duration_seconds_sum " << request_seconds_sum_ << "\n"
    << "millkin_http_request_duration_seconds_count " << request_count_ << "\n";
  o << "# HELP millkin_jobs_submitted_total Jobs accepted for execution.\n"
    << "# TYPE millkin_jobs_submitted_total counter\n"
    << "millkin_jobs_submitted_total " << submitted_.load() << "\n";
  o << "# HELP millkin_jobs_reused_total Submissions answered from stored results of an identical spec.\n"
    << "# TYPE millkin_jobs_reused_total counter\n"
    << "millkin_jobs_reused_total " << reused_.load() << "\n";
  o << "# HELP millkin_queue_rejected_total Submissions refused with 503 because the queue was full.\n"
    << "# TYPE millkin_queue_rejected_total counter\n"
    << "millkin_queue_rejected_total " << rejected_.load() << "\n";
  o << "# HELP millkin_jobs_finished_total Job runs that ended, by end state.\n"
    << "# TYPE millkin_jobs_finished_total counter\n";
  for (const auto& [state, n] : finished_by_state_)
    o << "millkin_jobs_finished_total{state=\"" << state << "\"} " << n << "\n";
  o << "# HELP millkin_job_run_seconds_total Wall time spent running jobs.\n"
    << "# TYPE millkin_job_run_seconds_total counter\n"
    << "millkin_job_run_seconds_total " << job_seconds_sum_ << "\n";
  o << "# HELP millkin_jobs Jobs in the store, by status.\n# TYPE millkin_jobs gauge\n";
  for (const char* s : {"accepted", "running", "successful", "failed", "dismissed"}) {
    const auto it = g.jobs_by_status.find(s);
    o << "millkin_jobs{status=\"" << s << "\"} " << (it == g.jobs_by_status.end() ? 0 : it->second) << "\n";
  }
  o << "# HELP millkin_queue_depth Jobs waiting for a worker.\n# TYPE millkin_queue_depth gauge\n"
    << "millkin_queue_depth " << g.queued << "\n"
    << "# HELP millkin_queue_capacity Most jobs that may wait; beyond it submissions get 503.\n"
    << "# TYPE millkin_queue_capacity gauge\nmillkin_queue_capacity " << g.capacity << "\n"
    << "# HELP millkin_workers_busy Workers running a job.\n# TYPE millkin_workers_busy gauge\n"
    << "millkin_workers_busy " << g.running << "\n"
    << "# HELP millkin_workers Size of the worker pool.\n# TYPE millkin_workers gauge\n"
    << "millkin_workers " << g.workers << "\n";
  return o.str();
}

}  // namespace millkin::server
