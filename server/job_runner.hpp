#pragma once
// Runs one accepted job from the store to its end state: engine run with progress and cancel, HDF5
// result file, checksum, and the final status with its reason.
#include <chrono>
#include <filesystem>
#include <string>
#include <vector>

#include "processes.hpp"
#include "server/job_store.hpp"
#include "server/metrics.hpp"
#include "server/result_storage.hpp"
#include "server/run_control.hpp"

namespace millkin::server {

class JobRunner {
 public:
  JobRunner(JobStore& store, const std::vector<ProcessInfo>& registry, ResultStorage& storage, Metrics& metrics,
            std::chrono::seconds job_timeout);
  void run(const std::string& job_id, RunControl& control);
  std::chrono::seconds job_timeout() const { return job_timeout_; }

 private:
  const ProcessInfo* find(const std::string& id) const;
  void run_unguarded(const std::string& job_id, RunControl& control);
  std::string for_users(const std::string& message) const;
  JobStore& store_;
  const std::vector<ProcessInfo>& registry_;
  ResultStorage& storage_;
  Metrics& metrics_;
  std::chrono::seconds job_timeout_;
};

}  // namespace millkin::server
