#pragma once
// Slurm job-array executor: one array task per impact. Task K runs
//   millkin-run dem-impact task_K.json --json out_K.json
// in a work directory; the study writes the task files and the sbatch script, submits it with
// `sbatch --parsable` (no shell: an argument vector), polls `squeue -j ID` until no task of the array is left (cancelling the array with
// `scancel ID` if the job is cancelled), then collects out_K.json in task order.
// Packings shared by several impacts (study/packing_groups.hpp) are settled once: a settle array (task P
// settles packing P into the work directory's bed cache: settle_P.json, its first impact cut to one step),
// then one impact array per rank r (the r-th impact of every packing, array index = packing) submitted
// with --dependency=aftercorr on the settle array, so packing P's impacts start as soon as P is settled and
// all read the cached bed. Without shared packings it is the one array above.
// Not `sbatch --wait`: on a real slurmctld it polls at 2, 8, then 32 s, so even a one-second array
// takes ~42 s to be seen finished (measured, see docs/study.md).
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "common/host_config.hpp"
#include "study/impact_executor.hpp"
#include "study/slurm_job_settings.hpp"

namespace millkin::study {

// Everything the executor needs for one study: the host's programs and work directory
// (common/host_config.hpp, never the spec's) and the spec's job settings (study/slurm_job_settings.hpp).
struct SlurmOptions {
  std::filesystem::path work_dir;           // shared between the submit host and the nodes
  std::string millkin_run = "millkin-run";  // path of the runner on the nodes
  std::string partition;                    // empty: the cluster's default
  std::string time_limit = "00:30:00";      // per array task
  int cpus_per_task = 1;                    // also OMP_NUM_THREADS of each task
  int max_concurrent = 0;                   // the array's %limit; 0: no limit
  std::string job_name = "millkin-study";
  // Argument vectors, run without a shell (common/run_program.hpp). The script path is appended to the
  // submit command. Its output's last line must end in the job id ("Submitted batch job N" or
  // --parsable's "N[;cluster]"); a command that prints none is taken to have waited for the job itself.
  std::vector<std::string> submit_command = {"sbatch", "--parsable"};
  // Run with `-h -j ID -o '%i %T %r'` appended: no line left = array finished; a task pending for a reason
  // that never resolves (PartitionConfig, …) = the job is cancelled and the batch fails.
  std::vector<std::string> queue_command = {"squeue"};
  std::vector<std::string> cancel_command = {"scancel"};  // the job id appended, when the study is cancelled
  double poll_seconds = 1.0;                              // between two squeue calls
};

// The options of one study's array: the host's programs, the job's own work directory (made by the
// caller inside the host's work root), the spec's settings; the spec's partition, else the host's default.
SlurmOptions slurm_options(const SlurmHost& host, const SlurmJobSettings& job, const std::filesystem::path& work_dir);

// The job id at the end of sbatch's output ("Submitted batch job 42", "42", "42;cluster"); 0 if none.
unsigned long parse_job_id(const std::string& submit_output);

// Turns one task's --json output (the dem-impact summary) into its record.
using ResultDecoder = std::function<dem::ImpactRecord(const nlohmann::json& summary)>;
// The default decoder: the summary's "impact_record" member, in impact_record_json.hpp's format.
dem::ImpactRecord decode_impact_summary(const nlohmann::json& summary);

// What task_K.json holds: the study's scene with record.impact_record set, so that the task's summary
// carries the record back (what else is recorded is the study scene's choice: events only).
nlohmann::json array_task_scene(const nlohmann::json& scene);
// The sbatch script of an array of n tasks (pure: no files touched). Throws std::invalid_argument for a
// partition, time limit or job name outside their formats, or a path with a quote or newline: none of
// them may change the script's meaning.
std::string sbatch_script(const SlurmOptions& options, std::size_t n_tasks);
// The scene of a packing's settle task: its first impact's scene cut to one step (the bed is prepared,
// and cached, before the ball moves; the bed's hash does not depend on the end or record sections).
nlohmann::json settle_task_scene(const nlohmann::json& scene);
// The settle array's script: task P runs settle_P.json, P = 0 … n−1.
std::string settle_script(const SlurmOptions& options, std::size_t n_packings);
// The script of the impact array of rank `rank`: task_of_packing[P] is the task (K) its array task P runs,
// after task P of the settle job `settle_job` (aftercorr).
std::string rank_script(const SlurmOptions& options, std::size_t rank,
                        const std::vector<std::pair<std::size_t, std::size_t>>& packing_and_task, unsigned long settle_job);
// Writes task_K.json for every task and job.sbatch into options.work_dir; returns the script's path.
std::filesystem::path write_array_job(const SlurmOptions& options, const std::vector<ImpactTask>& tasks);
// Reads out_K.json, K = 0 … n−1, in order, handing each record to `take` as it is decoded (one held at a
// time). Missing or unreadable ones throw, after the others were handed over, one error that names every
// such task (index and id), its log and the log's last line.
void take_array_results(const SlurmOptions& options, const std::vector<ImpactTask>& tasks, const ResultDecoder& decode,
                        const RecordSink& take);
// The same, every record in a vector in task order.
std::vector<dem::ImpactRecord> collect_array_results(const SlurmOptions& options, const std::vector<ImpactTask>& tasks,
                                                     const ResultDecoder& decode);

class SlurmExecutor final : public ImpactExecutor {
 public:
  explicit SlurmExecutor(SlurmOptions options, ResultDecoder decode = decode_impact_summary);
  void run_each(const std::vector<ImpactTask>& tasks, const RecordSink& take, const JobContext& ctx) override;
  // A whole batch is one array job: as wide as the cluster lets it be.
  std::size_t parallelism() const override;

 private:
  // Settle array, then one aftercorr-dependent impact array per rank; returns the job ids.
  std::vector<unsigned long> submit_settle_then_impacts(const std::vector<ImpactTask>& tasks, const JobContext& ctx);

  SlurmOptions options_;
  ResultDecoder decode_;
};

}  // namespace millkin::study
