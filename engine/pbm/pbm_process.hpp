#pragma once
// Entry points of the "pbm" process, as registered in engine/processes.cpp.
#include <string>

#include <nlohmann/json.hpp>

#include "common/job_context.hpp"
#include "common/process_result.hpp"

namespace millkin::pbm {

// Throws ValidationError naming every bad field of the spec; simulates nothing.
void validate_spec(const nlohmann::json& spec);
ProcessResult run_process(const nlohmann::json& spec, const JobContext& ctx);
std::string text_report(const ProcessResult& result);

}  // namespace millkin::pbm
