#pragma once
// The persistent queue and job table in SQLite. Every state change is one short write transaction, and
// each change names the state it expects (WHERE status = ...), so concurrent workers, cancels and
// recovery cannot overwrite one another. Reads outside a transaction go to read-only connections (WAL), so
// they run beside writes and beside one another.
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "server/job_record.hpp"
#include "server/sqlite_db.hpp"

namespace millkin::server {

struct JobFilter {
  std::optional<std::string> status;
  std::optional<std::string> process;
  std::int64_t after_seq = 0;  // cursor: only jobs with seq > after_seq
  int limit = 100;
};

struct RecoveryReport {
  std::vector<std::string> requeued;  // were running when the server died; will run again
  std::vector<std::string> failed;    // were running and out of attempts
  std::vector<std::string> queued;    // every job now accepted, oldest first (not yet given to Slurm)
  // With keep_slurm_jobs: jobs already submitted to Slurm and not finished (accepted, running, or cancelled
  // and not yet acknowledged), oldest first; the Slurm executor re-attaches to them.
  std::vector<std::string> in_slurm;
};

enum class KeyOutcome { kClaimed, kReplay, kDifferentBody, kInProgress };
struct KeyClaim {
  KeyOutcome outcome;
  std::string job_id;  // for kReplay
};

class JobStore {
 public:
  explicit JobStore(const std::filesystem::path& db_file);

  // With a non-empty idempotency_key (claimed by claim_key), the job row and the key's binding to it are
  // one transaction: a crash can leave neither or both, never a job whose key a restart would free.
  void insert(const JobRecord& job, const std::string& idempotency_key = "");
  std::optional<JobRecord> get(const std::string& id);
  std::vector<JobRecord> list(const JobFilter& filter);
  std::map<std::string, long> count_by_status();

  // accepted -> running; false when the job is no longer accepted (dismissed while queued).
  bool start(const std::string& id);
  void set_progress(const std::string& id, int percent, const std::string& message);
  bool finish_successful(const std::string& id, const std::string& summary, const std::string& arrays,
                         const std::string& result_path, const std::string& checksum);
  bool finish_failed(const std::string& id, const std::string& reason);
  // A running job the user cancelled has stopped: record when.
  void finish_cancelled(const std::string& id);
  // running -> accepted (the server is shutting down and will run it at the next start).
  void requeue(const std::string& id, const std::string& message);
  // Cancels (accepted/running) or dismisses (finished) a job; returns the status it had, or nullopt if
  // there is no such job.
  std::optional<std::string> dismiss(const std::string& id);

  // Whether a successful job other than except_id still serves the result file at `result_path` (jobs
  // stored before reuse made hard links share the first job's file name).
  bool result_path_in_use(const std::string& result_path, const std::string& except_id);
  // The retention sweep: finished (successful or failed) jobs that finished before `cutoff` (RFC 3339)
  // become dismissed with `message`; returns each one's id and result path (empty when it had none).
  std::vector<std::pair<std::string, std::string>> expire_finished_before(const std::string& cutoff,
                                                                          const std::string& message);

  std::optional<JobRecord> find_reusable(const std::string& input_hash, const std::string& spec,
                                         const std::string& engine_version);

  // At start-up, before any worker runs: jobs left running by a dead server run again (up to
  // max_attempts starts in all) or fail with the reason. With keep_slurm_jobs (the server runs its jobs on
  // Slurm), jobs that have a Slurm job id are left as they are: they went on running in Slurm and are
  // listed in in_slurm. Without it, their Slurm job ids are forgotten and they run here like any other.
  RecoveryReport recover(int max_attempts, bool keep_slurm_jobs = false);

  // The Slurm job that runs `id` (sbatch's id); recorded once, whatever the job's state (a cancel that
  // came while sbatch ran still needs the id to scancel it).
  bool set_slurm_job_id(const std::string& id, const std::string& slurm_job_id);

  KeyClaim claim_key(const std::string& key, const std::string& body_hash);
  void release_key(const std::string& key);

 private:
  using SqlValue = std::variant<std::int64_t, std::string, std::optional<std::string>>;
  // The one guarded write behind every state change: UPDATE jobs SET <set>, updated = ?1 WHERE id = ?2
  // [AND <guard>], with ?1 = now, ?2 = id and `values` bound from ?3 on; true when the job matched.
  bool transition(const std::string& id, const std::string& set, const std::string& guard,
                  const std::vector<SqlValue>& values = {});
  // The same inside a transaction the caller already holds (with the lock), at the caller's `now`.
  bool transition_locked(const std::string& id, const std::string& now, const std::string& set,
                         const std::string& guard, const std::vector<SqlValue>& values);

  Database db_;          // every write, and reads inside a write transaction
  ReaderPool readers_;  // reads outside one (status, listings, reuse look-ups)
};

}  // namespace millkin::server
