#pragma once
// One HDF5 file per job: every ResultArray as a dataset (units and description as attributes), the
// summary JSON as a string dataset, and the job's provenance as root attributes.
#include <filesystem>
#include <string>

#include "common/process_result.hpp"

namespace millkin::server {

struct ResultProvenance {
  std::string job_id;
  std::string process;
  std::string engine_version;
  std::string input_hash;
  std::string spec;  // canonical JSON text
};

// Writes `path` through a temporary file renamed into place, so a reader (or a crash) never sees a
// partial file. Throws std::runtime_error naming the HDF5 call that failed, or an array whose shape
// does not match its values.
void write_result_file(const std::filesystem::path& path, const ProcessResult& result,
                       const ResultProvenance& provenance);

// The arrays' metadata (name, shape, units, description) as JSON, for the results document.
nlohmann::json describe_arrays(const ProcessResult& result);

}  // namespace millkin::server
