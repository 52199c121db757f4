#pragma once
// One job as the store keeps it and the API shows it.
#include <cstdint>
#include <optional>
#include <string>

namespace millkin::server {

// The job states of OGC API - Processes.
namespace status {
inline constexpr const char* kAccepted = "accepted";
inline constexpr const char* kRunning = "running";
inline constexpr const char* kSuccessful = "successful";
inline constexpr const char* kFailed = "failed";
inline constexpr const char* kDismissed = "dismissed";
bool is_known(const std::string& s);
}  // namespace status

struct JobRecord {
  std::int64_t seq = 0;          // insertion order; the pagination cursor
  std::string id;
  std::string process;
  std::string status;
  int progress = 0;              // percent, 0-100
  std::string message;
  std::string spec;              // canonical JSON text of the submitted spec
  std::string input_hash;        // FNV-1a 64 of process, canonical spec and engine version
  std::string engine_version;
  std::string created;
  std::optional<std::string> started, finished;
  std::string updated;
  int attempts = 0;              // how many times a worker started it
  std::optional<std::string> summary;          // JSON text of the result summary
  std::optional<std::string> arrays;           // JSON text: [{name, shape, units, description}]
  std::optional<std::string> result_path;      // relative to the data directory
  std::optional<std::string> result_checksum;  // "fnv1a64:<hex>" of the HDF5 file
  std::optional<std::string> reused_from;      // job whose stored results this one reuses
  std::optional<std::string> slurm_job_id;     // set once the Slurm executor has submitted it (sbatch's id)
};

}  // namespace millkin::server
