#pragma once
// The result files under DATA/results and the server's bounds on them: a maximum size per job's file and a
// quota on all of them together. Usage is counted once per file (a reused job's file is a hard link to the
// first job's, so it costs no space and each job owns a name it may delete).
#include <cstdint>
#include <filesystem>
#include <mutex>
#include <stdexcept>
#include <string>

namespace millkin::server {

// A result the server will not keep; the message names the limit and the flag that sets it.
class StorageRefused : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct StorageLimits {
  std::uint64_t max_file_bytes = 0;  // 0: no limit
  std::uint64_t quota_bytes = 0;     // 0: no limit
  // Free space the file system must keep after a result is stored: room for the job store to record job
  // ends and to recover at the next start (SQLite cannot commit on a full disk). 0: none.
  std::uint64_t min_free_bytes = 0;
};

class ResultStorage {
 public:
  ResultStorage(std::filesystem::path data_dir, StorageLimits limits);

  static std::string relative_path(const std::string& job_id) { return "results/" + job_id + ".h5"; }
  std::filesystem::path absolute(const std::string& relative) const { return data_dir_ / relative; }
  const std::filesystem::path& data_dir() const { return data_dir_; }

  // A freshly written file: kept and counted, or removed and refused (StorageRefused) when it is over
  // the per-file limit or would take the results past the quota.
  void admit(const std::string& relative);
  // job_id's own name for the file another job stored; false when the link cannot be made (the caller
  // then shares the other job's name).
  bool link(const std::string& from_relative, const std::string& to_relative);
  // Removes the name; the space is freed when it was the file's last one.
  void remove(const std::string& relative);
  // At or over the quota, or below the free-space reserve: why new jobs are refused ("" when they are not).
  std::string full_reason() const;
  std::uint64_t used_bytes() const;
  std::uint64_t free_bytes() const;  // on the data directory's file system
  // Recounts from the directory (at start and after each retention sweep).
  void recount();
  const StorageLimits& limits() const { return limits_; }

 private:
  std::filesystem::path data_dir_;
  StorageLimits limits_;
  mutable std::mutex mutex_;
  std::uint64_t used_ = 0;
};

}  // namespace millkin::server
