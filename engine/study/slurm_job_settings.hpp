#pragma once
// What a study spec may say about its Slurm array: numbers and names that end up in the sbatch script's
// #SBATCH lines, each checked against a strict format so that no newline, quote or option can reach the
// script. Which programs run and where the job's files live are the host's (common/host_config.hpp).
#include <string>
#include <string_view>

namespace millkin::study {

struct SlurmJobSettings {
  std::string partition;                // "": the host's default partition, else the cluster's
  std::string time_limit = "00:30:00";  // per array task
  int cpus_per_task = 1;                // also OMP_NUM_THREADS of each task
  int max_concurrent = 0;               // the array's %limit; 0: no limit
};

// Slurm's --time as the spec may give it: minutes ("90"), HH:MM:SS or D-HH:MM:SS, minutes and seconds
// below 60, and not zero (Slurm reads 0 as no limit at all).
bool is_slurm_time_limit(std::string_view s);
// A partition name: 1 to 64 of [A-Za-z0-9_.-].
bool is_slurm_partition(std::string_view s);

}  // namespace millkin::study
