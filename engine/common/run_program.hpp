#pragma once
// Runs a program from an argument vector with posix_spawnp, never through a shell: every word reaches the
// program as it is (a ';', '$(…)', quote or newline in it means nothing), and only the host's own
// configuration decides which program runs (issue 11: a spec once reached popen()).
#include <cstddef>
#include <string>
#include <vector>

namespace millkin {

struct ProgramResult {
  int status = -1;     // exit status; 128 + N when killed by signal N
  std::string output;  // stdout and stderr together, the first kMaxProgramOutput bytes
};

inline constexpr std::size_t kMaxProgramOutput = 1 << 20;  // sbatch/squeue say a few lines; more is drained unread

// argv[0] is looked up in PATH unless it holds a '/'; stdin is /dev/null; the environment is this process's.
// Throws std::runtime_error when the program cannot be started (empty argv, not found, not executable).
ProgramResult run_program(const std::vector<std::string>& argv);

// The command as one line for messages: the words joined by spaces, each quoted when it holds anything
// but letters, digits and -_./:=%@+, (for reading, not for a shell).
std::string describe_command(const std::vector<std::string>& argv);

}  // namespace millkin
