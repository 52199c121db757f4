#pragma once
// A whole ProcessResult (summary and bulk arrays) as one JSON document, so that a job run elsewhere
// (millkin-run --result, inside a Slurm job) hands the server everything its HDF5 result file holds.
// Values round-trip exactly (nlohmann prints the shortest text that reads back as the same double);
// JSON has no NaN or infinity, so those travel as the strings "NaN", "Infinity" and "-Infinity".
#include <filesystem>

#include <nlohmann/json.hpp>

#include "common/process_result.hpp"

namespace millkin {

nlohmann::json process_result_to_json(const ProcessResult& result);
// Throws std::invalid_argument naming the member that is missing or ill-typed.
ProcessResult process_result_from_json(const nlohmann::json& document);

// Writes the document through `path`.part renamed into place: a reader never sees half a result.
void write_process_result_file(const std::filesystem::path& path, const ProcessResult& result);

}  // namespace millkin
