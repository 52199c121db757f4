#include "study/executor_kinds.hpp"

#include <stdlib.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <stdexcept>

#include "study/dem_runner.hpp"
#include "study/impact_cache.hpp"
#include "study/local_impact_executor.hpp"
#include "study/slurm_executor.hpp"
#include "study/study_runner.hpp"
#include "study/study_spec.hpp"

namespace millkin::study {

namespace fs = std::filesystem;

namespace {

// A directory of this study's own inside the host's work root ("study-XXXXXX", made atomically, so that two
// studies, even of the same spec, never share their task files).
fs::path new_work_dir(const fs::path& root) {
  fs::create_directories(root);
  std::string pattern = (fs::absolute(root) / "study-XXXXXX").string();
  if (!::mkdtemp(pattern.data()))
    throw std::runtime_error("cannot make a Slurm work directory in " + root.string() + ": " + std::strerror(errno));
  return pattern;
}

}  // namespace

std::string local_unavailable(const HostConfig&) { return ""; }

ProcessResult run_local(StudySpec spec, const HostConfig&, const JobContext& ctx) {
  if (!spec.dem.reuse_impacts) {
    LocalImpactExecutor executor(dem_impact_runner(), spec.executor.workers);
    return study_result(run_study(std::move(spec), executor, ctx));
  }
  const auto cache = std::make_shared<const ImpactCache>(impact_cache_dir(spec));
  LocalImpactExecutor executor(cached_impact_runner(dem_impact_runner(), cache), spec.executor.workers);
  StudyOutcome outcome = run_study(std::move(spec), executor, ctx);  // a stopped study keeps its records
  outcome.impacts_from_cache = cache->hits();
  cache->remove_used();
  return study_result(outcome);
}

std::string slurm_unavailable(const HostConfig& host) {
  if (host.slurm) return "";
  return "this host offers no Slurm executor (millkin-server runs studies with Slurm only when started with --slurm); "
         "use \"local\"";
}

ProcessResult run_slurm(StudySpec spec, const HostConfig& host, const JobContext& ctx) {
  const fs::path work_dir = new_work_dir(host.slurm->work_root);
  SlurmExecutor executor(slurm_options(*host.slurm, spec.executor.slurm_job, work_dir));
  ProcessResult result = study_result(run_study(std::move(spec), executor, ctx));
  fs::remove_all(work_dir);  // kept when the study fails: the task logs there say why
  return result;
}

}  // namespace millkin::study
