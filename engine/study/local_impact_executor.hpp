#pragma once
// In-process executor: with one worker the tasks run sequentially in index order and the DEM engine's
// own OpenMP threads use the cores (the default: a DEM step parallelises better than two impacts
// competing for two cores' caches). With several, up to `workers` threads (no more than the batch has
// packings) share the OpenMP threads and take the first impact of every packing before any second.
#include "study/impact_executor.hpp"

namespace millkin::study {

// order: a permutation of task indices, tasks ranked by how many earlier tasks share their packing
// (study/packing_groups.hpp), stably, so [a0, a1, b0, b1] runs as [a0, b0, a1, b1]; packings: how many.
struct PackingSchedule {
  std::vector<std::size_t> order;
  std::size_t packings;
};
PackingSchedule packing_schedule(const std::vector<ImpactTask>& tasks);

class LocalImpactExecutor final : public ImpactExecutor {
 public:
  LocalImpactExecutor(ImpactRunner runner, std::size_t workers = 1);
  void run_each(const std::vector<ImpactTask>& tasks, const RecordSink& take, const JobContext& ctx) override;
  std::size_t parallelism() const override { return workers_; }

 private:
  ImpactRunner runner_;
  std::size_t workers_;
};

}  // namespace millkin::study
