#pragma once
// How the server runs its jobs on Slurm (--executor slurm and the --slurm-* flags): which programs it
// runs and where the jobs' files go. The server's configuration alone; a job spec never chooses any of it.
#include <chrono>
#include <filesystem>
#include <string>
#include <vector>

namespace millkin::server {

struct SlurmJobConfig {
  // Argument vectors run without a shell (common/run_program.hpp); the executor appends its own words:
  // the script to `submit`, `-h -j IDS -o FORMAT` to `queue`, the Slurm job id to `cancel` and, after the
  // job has left squeue, `-n -X -P -j ID -o State` to `accounting` (empty: not asked).
  std::vector<std::string> submit = {"sbatch", "--parsable"};
  std::vector<std::string> queue = {"squeue"};
  std::vector<std::string> cancel = {"scancel"};
  std::vector<std::string> accounting = {"sacct"};
  std::string millkin_run = "millkin-run";  // as the compute nodes find it
  std::filesystem::path work_root;          // shared with the nodes; job J's files are in work_root/J
  std::string partition;                    // "": the cluster's default
  int cpus_per_job = 1;
  std::chrono::milliseconds poll_interval{2000};  // how often squeue is asked
};

}  // namespace millkin::server
