#include "server/job_runner.hpp"

#include <cmath>
#include <cstdlib>
#include <iostream>
#include <mutex>

#include "common/validation.hpp"
#include "server/bed_from_job.hpp"
#include "server/job_result.hpp"
#include "server/server_paths.hpp"

namespace millkin::server {

namespace {

// Engines may report thousands of times; the store is written when the whole percent or the message
// changes, at most every 100 ms for message-only changes.
class ProgressThrottle {
 public:
  ProgressThrottle(JobStore& store, std::string id) : store_(store), id_(std::move(id)) {}
  void operator()(double fraction, std::string_view message) {
    const int percent = static_cast<int>(std::floor(std::clamp(fraction, 0.0, 1.0) * 100.0));
    const auto now = std::chrono::steady_clock::now();
    std::lock_guard lock(mutex_);
    const bool percent_moved = percent != last_percent_;
    const bool message_moved = message != last_message_ && now - last_write_ > std::chrono::milliseconds(100);
    if (!percent_moved && !message_moved) return;
    last_percent_ = percent;
    last_message_ = std::string(message);
    last_write_ = now;
    try {
      store_.set_progress(id_, percent, last_message_);
    } catch (const DatabaseError&) {  // progress is best effort: a full disk must not stop the job
    }
  }

 private:
  JobStore& store_;
  std::string id_;
  std::mutex mutex_;  // an engine may report from several threads
  int last_percent_ = -1;
  std::string last_message_;
  std::chrono::steady_clock::time_point last_write_{};
};

}  // namespace

// An engine's message names files by where it wrote them; a response names them in the data directory.
std::string JobRunner::for_users(const std::string& message) const {
  std::vector<ServerRoot> roots = {{storage_.data_dir(), "the data directory"}};
  if (const char* engine_data = std::getenv("MILLKIN_DATA_DIR"); engine_data && *engine_data)
    roots.push_back({engine_data, "the data directory"});
  return without_server_paths(message, roots);
}

JobRunner::JobRunner(JobStore& store, const std::vector<ProcessInfo>& registry, ResultStorage& storage,
                     Metrics& metrics, std::chrono::seconds job_timeout)
    : store_(store), registry_(registry), storage_(storage), metrics_(metrics), job_timeout_(job_timeout) {}

const ProcessInfo* JobRunner::find(const std::string& id) const {
  for (const auto& p : registry_)
    if (p.id == id) return &p;
  return nullptr;
}

// A store that cannot be written (disk full) must not end the worker thread, and so the server: the job is
// failed if the store takes that write, and otherwise left running for the next start's recovery.
void JobRunner::run(const std::string& job_id, RunControl& control) {
  try {
    run_unguarded(job_id, control);
  } catch (const std::exception& e) {
    std::cerr << "millkin-server: job " << job_id << ": the job store could not record its end: " << e.what() << "\n";
    try {
      store_.finish_failed(job_id, std::string("the job store could not record this job's end (") + e.what() +
                                       "); its result was not stored");
    } catch (const std::exception&) {
      std::cerr << "millkin-server: job " << job_id << " stays running in the store until the next start\n";
    }
  }
}

void JobRunner::run_unguarded(const std::string& job_id, RunControl& control) {
  if (!store_.start(job_id)) return;  // cancelled while queued
  const auto t0 = std::chrono::steady_clock::now();
  const auto job = store_.get(job_id);
  const ProcessInfo* process = job ? find(job->process) : nullptr;
  if (!process) {
    store_.finish_failed(job_id, "process '" + (job ? job->process : std::string("?")) +
                                     "' is not available on this server");
    metrics_.job_finished("failed", 0);
    return;
  }
  auto throttle = std::make_shared<ProgressThrottle>(store_, job_id);
  JobContext ctx([throttle](double f, std::string_view msg) { (*throttle)(f, msg); }, &control.cancel);
  std::string end = "failed";
  try {
    // A bed from an earlier job is read now, not at submission: the store keeps the short spec.
    const nlohmann::json spec =
        resolve_bed_from_job(job->process, nlohmann::json::parse(job->spec), store_, storage_.data_dir());
    const ProcessResult result = process->run(spec, ctx);
    // false: cancelled after the engine's last safe point (the user asked for no result)
    end = store_job_result(store_, storage_, *job, result) ? "successful" : "dismissed";
  } catch (const Cancelled&) {
    switch (control.reason.load()) {
      case StopReason::kShutdown:
        store_.requeue(job_id, "interrupted by a server shutdown; runs again at the next start");
        end = "requeued";
        break;
      case StopReason::kTimeout:
        store_.finish_failed(job_id, "stopped: exceeded the server's job time limit of " +
                                         std::to_string(job_timeout_.count()) + " s");
        break;
      default:
        store_.finish_cancelled(job_id);
        end = "dismissed";
    }
  } catch (const ValidationError& e) {
    store_.finish_failed(job_id, for_users(e.what()));
  } catch (const StorageRefused& e) {
    store_.finish_failed(job_id, for_users(e.what()));
  } catch (const std::exception& e) {
    store_.finish_failed(job_id, for_users(std::string("engine error: ") + e.what()));
  } catch (...) {
    store_.finish_failed(job_id, "engine error: unknown exception");
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (end != "requeued") metrics_.job_finished(end, seconds);
}

}  // namespace millkin::server
