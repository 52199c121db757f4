#pragma once
// Where a study's impacts run, by the name a spec gives in /executor/kind. The spec only chooses among the
// executors the host offers; which programs run and where their files go is the host's
// (common/host_config.hpp):
//   local  in this process (local_impact_executor.hpp): a thread pool of /executor/workers
//   slurm  one Slurm array job per batch (slurm_executor.hpp), in a work directory of the study's own
// A new executor: one entry here plus its ImpactExecutor.
#include <array>
#include <string>

#include "common/host_config.hpp"
#include "common/job_context.hpp"
#include "common/process_result.hpp"
#include "common/registry.hpp"

namespace millkin::study {

struct StudySpec;

enum class ExecutorKind { Local, Slurm };

struct ExecutorKindEntry {
  std::string_view name;
  ExecutorKind key;
  // Empty when the host offers this executor; else why not, for the error at /executor/kind.
  std::string (*unavailable)(const HostConfig& host);
  // The study run on an executor of this kind: made from the spec and the host, used, and its files removed
  // once the study has succeeded (kept when it fails: the task logs say why).
  ProcessResult (*run)(StudySpec spec, const HostConfig& host, const JobContext& ctx);
};

std::string local_unavailable(const HostConfig& host);
ProcessResult run_local(StudySpec spec, const HostConfig& host, const JobContext& ctx);
std::string slurm_unavailable(const HostConfig& host);
ProcessResult run_slurm(StudySpec spec, const HostConfig& host, const JobContext& ctx);

inline constexpr std::array<ExecutorKindEntry, 2> kExecutorKindEntries{{
    {"local", ExecutorKind::Local, local_unavailable, run_local},
    {"slurm", ExecutorKind::Slurm, slurm_unavailable, run_slurm},
}};

inline constexpr Registry<ExecutorKindEntry> kExecutorKinds{kExecutorKindEntries};

inline constexpr std::array<SchemaEnum, 1> kExecutorKindSchemaEnums{{
    {"study.schema.json", "/properties/executor/properties/kind/enum", ""},
}};

}  // namespace millkin::study
