#pragma once
// In-process executor: `workers` threads take tasks in index order; with one worker the tasks run
// sequentially and the DEM engine's own OpenMP threads use the cores (the default: a DEM step
// parallelises better than two impacts competing for two cores' caches).
#include "study/impact_executor.hpp"

namespace millkin::study {

class LocalExecutor final : public ImpactExecutor {
 public:
  LocalExecutor(ImpactRunner runner, std::size_t workers = 1);
  std::vector<dem::ImpactRecord> run(const std::vector<ImpactTask>& tasks, const JobContext& ctx) override;
  std::size_t parallelism() const override { return workers_; }

 private:
  ImpactRunner runner_;
  std::size_t workers_;
};

}  // namespace millkin::study
