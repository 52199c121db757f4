#pragma once
// Runs a sweep of independent DEM impacts. The study only says *what* to run (one dem-impact scene
// per task); an executor decides *where*: in this process (LocalImpactExecutor) or as a Slurm job array
// (SlurmExecutor). Every executor returns the records in task order, whatever order they finished in,
// so a study's result depends on its spec only, never on scheduling.
#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/job_context.hpp"
#include "dem/contact_event.hpp"

namespace millkin::study {

struct ImpactTask {
  std::string id;       // readable, unique within a sweep, e.g. "binary-0.25/rep-3"
  nlohmann::json scene;  // a complete dem-impact spec
};

class ImpactExecutor {
 public:
  virtual ~ImpactExecutor() = default;
  // One record per task, records[k] belonging to tasks[k]. Throws the first (in task order) failure.
  virtual std::vector<dem::ImpactRecord> run(const std::vector<ImpactTask>& tasks, const JobContext& ctx) = 0;
  // How many tasks it runs at once: the study submits replicates in batches of this size.
  virtual std::size_t parallelism() const = 0;
};

// What actually simulates one scene in-process (the DEM engine; a stand-in in tests).
using ImpactRunner = std::function<dem::ImpactRecord(const nlohmann::json& scene, const JobContext& ctx)>;

}  // namespace millkin::study
