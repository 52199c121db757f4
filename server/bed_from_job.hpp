#pragma once
// A dem-impact bed from an earlier job's result: {"bed": {"from_job": "ID", "size": ..., ...}}. Through the
// service a bed comes inline or from a job, never from a server path (issue 11 §3). The server replaces
// from_job by that job's settled bed as inline particles (bed.particles) before the engine sees the spec:
// at submission, to validate and estimate it, and again when the job runs (the store keeps the short spec).
//
// The bed is the one the earlier job settled before its ball fell: the settled-bed cache file it names
// (DATA/beds/bed-HASH.h5, checked against its hash), or the inline particles of its own spec. It must have
// succeeded, and the new spec must describe the same box: bed.size, bed.boundaries and the classes'
// diameters as that job's (a packing is settled in its own box).
#include <filesystem>

#include <nlohmann/json.hpp>

#include "common/validation.hpp"
#include "server/job_store.hpp"

namespace millkin::server {

// The job named cannot give its bed (unknown, not a successful dem-impact, no stored bed, another box):
// the spec is well formed but cannot be run (the API answers 422; a job failed at its start says why).
class BedNotAvailable : public ValidationError {
 public:
  using ValidationError::ValidationError;
};

// The spec with bed.from_job resolved (unchanged when the process is not dem-impact or the bed has no
// from_job). Throws BedNotAvailable at /bed/from_job (or the field that disagrees with that job's bed), and
// ValidationError when from_job comes with particles, from_file, mass or height.
nlohmann::json resolve_bed_from_job(const std::string& process, const nlohmann::json& spec, JobStore& store,
                                    const std::filesystem::path& data_dir);

}  // namespace millkin::server
