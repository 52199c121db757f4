#pragma once
// The Slurm executor of the server's job queue: every accepted job becomes one Slurm batch job that runs
// `millkin-run PROCESS spec.json --result ...` in the job's own directory (SlurmJobConfig::work_root/ID),
// and the server collects what it wrote. SQLite stays the truth: the Slurm job id is stored with the job
// the moment sbatch returns it, so a server restarted after a crash re-attaches to the jobs Slurm is still
// running and collects those that finished while it was down. One monitor thread does all the talking to
// Slurm (sbatch, squeue, scancel, sacct), every poll_interval or at once when a job is submitted or cancelled.
//
// A job's directory holds spec.json, job.sbatch, and per Slurm job S: slurm-S.log (stdout and stderr,
// millkin-run's progress lines included), result-S.json (common/process_result_json.hpp) and exit-S (the
// runner's exit status). Per S, so a job submitted twice (a crash between sbatch and the store's write)
// never mixes two runs' files. Successful jobs' directories are removed; failed ones keep theirs (the
// message names the log).
#include <condition_variable>
#include <cstddef>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "server/executor.hpp"
#include "server/job_store.hpp"
#include "server/metrics.hpp"
#include "server/result_storage.hpp"
#include "server/slurm_job_config.hpp"

namespace millkin::server {

// What squeue says of one Slurm job.
struct SlurmJobState {
  std::string state;   // %T: PENDING, RUNNING, COMPLETED, ...
  std::string reason;  // %r: why it pends
};

// The server's view of a Slurm state: still waiting, running (or ending), or over.
enum class SlurmPhase { kWaiting, kRunning, kEnded };
SlurmPhase slurm_phase(const std::string& state);
// Pending reasons under which a job never starts on its own (slurmctld queues what no node can meet).
bool slurm_never_starts(const std::string& reason);
// The batch script of one job (checked words only: it is the one place a stray quote would do harm).
std::string slurm_job_script(const SlurmJobConfig& config, const std::string& job_id, const std::string& process,
                             const std::filesystem::path& job_dir, const std::filesystem::path& data_dir,
                             std::chrono::seconds time_limit);
// The last "[ 42.0%] message" progress line millkin-run wrote to a log, as (percent, message).
std::optional<std::pair<int, std::string>> last_progress(const std::filesystem::path& log);

class SlurmJobExecutor : public Executor {
 public:
  // data_dir: the server's (engines keep their caches there); job_timeout 0: the partition's time limit.
  SlurmJobExecutor(JobStore& store, ResultStorage& storage, Metrics& metrics, SlurmJobConfig config,
                   std::filesystem::path data_dir, std::size_t queue_limit, std::chrono::seconds job_timeout);
  ~SlurmJobExecutor() override;

  bool try_reserve() override;
  void release_reservation() override;
  void submit(const std::string& job_id) override;
  // A recovered job: submitted if it has no Slurm job yet, re-attached to its Slurm job otherwise.
  void resume(const std::string& job_id) override;
  void cancel(const std::string& job_id) override;
  std::size_t queued() const override;
  std::size_t running() const override;
  std::size_t capacity() const override { return queue_limit_; }
  std::size_t workers() const override { return 0; }  // the cluster's nodes run the jobs, not the server
  // Stops the monitor; the Slurm jobs go on, and the next server re-attaches to them.
  void stop() override;

 private:
  struct Tracked {
    std::string slurm_id;
    bool running = false;
    std::chrono::steady_clock::time_point since = std::chrono::steady_clock::now();
  };
  void monitor();
  void poll();
  void take_up(const std::string& job_id);  // a job to submit or re-attach
  std::string for_users(const std::string& message) const;
  void collect(const std::string& job_id, const Tracked& t, const std::string& state);
  std::optional<std::map<std::string, SlurmJobState>> query(const std::vector<std::string>& slurm_ids);
  std::string final_state_from_accounting(const std::string& slurm_id);
  void scancel(const std::string& slurm_id);
  void finished(const std::string& job_id, const Tracked& t, const std::string& end);
  std::filesystem::path job_dir(const std::string& job_id) const { return config_.work_root / job_id; }

  JobStore& store_;
  ResultStorage& storage_;
  Metrics& metrics_;
  const SlurmJobConfig config_;
  const std::filesystem::path data_dir_;
  const std::size_t queue_limit_;
  const std::chrono::seconds job_timeout_;

  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::vector<std::string> incoming_;  // submitted or resumed, not yet taken up by the monitor
  std::set<std::string> cancels_;      // cancelled since the last poll
  std::size_t reserved_ = 0;
  bool stopping_ = false;
  std::map<std::string, Tracked> tracked_;  // in Slurm (monitor thread only, counted under mutex_)
  std::size_t running_count_ = 0;
  std::thread thread_;
};

}  // namespace millkin::server
