#pragma once
// Runs a sweep of independent DEM impacts. The study only says *what* to run (one dem-impact scene
// per task); an executor decides *where*: in this process (LocalImpactExecutor) or as a Slurm job array
// (SlurmExecutor). Every record is handed over with its task's index as soon as it is finished, so a
// caller can reduce it at once (a paper-scale impact's events are ~100 MB: a round of them held together
// took 7 GB) and still combine the reductions in task order: a study's result depends on its spec only,
// never on scheduling.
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

// Receives task k's record once it is finished: once per task, in any order, possibly from several
// threads at once (for different tasks), so it may touch only what belongs to task k.
using RecordSink = std::function<void(std::size_t task, dem::ImpactRecord&& record)>;

class ImpactExecutor {
 public:
  virtual ~ImpactExecutor() = default;
  // Hands each task's record to `take` as it finishes; the executor keeps none of them. Throws the first
  // (in task order) failure once the other tasks have run.
  virtual void run_each(const std::vector<ImpactTask>& tasks, const RecordSink& take, const JobContext& ctx) = 0;
  // Every record, records[k] belonging to tasks[k]: all held at once, for small sweeps and tests.
  std::vector<dem::ImpactRecord> run(const std::vector<ImpactTask>& tasks, const JobContext& ctx) {
    std::vector<dem::ImpactRecord> records(tasks.size());
    run_each(tasks, [&](std::size_t k, dem::ImpactRecord&& r) { records[k] = std::move(r); }, ctx);
    return records;
  }
  // How many tasks it runs at once: the study submits replicates in batches of this size.
  virtual std::size_t parallelism() const = 0;
};

// What actually simulates one scene in-process (the DEM engine; a stand-in in tests).
using ImpactRunner = std::function<dem::ImpactRecord(const nlohmann::json& scene, const JobContext& ctx)>;

}  // namespace millkin::study
