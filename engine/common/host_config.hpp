#pragma once
// What the program hosting the engine offers its jobs. A job spec may choose among what is offered (an
// executor by name) but never names a program or a path on the host: which programs run and where they
// write is the host's own configuration (millkin-server's and millkin-run's command-line flags).
// Set once at start-up by server_main() / millkin-run's main(), before the first job; the engines read it
// when they validate and run a spec. A process-wide setting rather than a parameter because the process
// registry's validate/run signatures are shared by every engine and stay free of host concerns.
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace millkin {

// A Slurm the host submits study arrays to. Each command is an argument vector run without a shell
// (common/run_program.hpp); the executor appends its own words: the script path to `submit`,
// `-h -j ID -o FORMAT` to `queue`, the job id to `cancel`.
struct SlurmHost {
  std::vector<std::string> submit = {"sbatch", "--parsable"};
  std::vector<std::string> queue = {"squeue"};
  std::vector<std::string> cancel = {"scancel"};
  std::string millkin_run = "millkin-run";  // the runner as the compute nodes find it
  std::filesystem::path work_root;          // shared with the nodes; every study gets its own directory in it
  std::string default_partition;            // "": the cluster's default; a spec may name another
};

struct HostConfig {
  std::optional<SlurmHost> slurm;  // none: the host offers the local executor only
  // Whether a spec may name files and directories of this host (bed.from_file, bed.cache_dir,
  // dem.bed_cache_dir). Only the offline runner allows it: its user writes the spec and owns the machine.
  // The server never does: its beds are generated, its caches live in its data directory.
  bool spec_paths = false;
};

// Replaces the host configuration (thread-safe; jobs already running keep the one they read).
void set_host_config(HostConfig config);
// The current host configuration; before any set_host_config(): no Slurm.
std::shared_ptr<const HostConfig> host_config();

}  // namespace millkin
