#pragma once
// Entry points of the "dem" process, as registered in engine/processes.cpp.
#include <string>

#include <nlohmann/json.hpp>

#include "common/job_context.hpp"
#include "common/process_result.hpp"

namespace millkin::dem {

// Throws ValidationError naming every bad field of the spec; simulates nothing.
void validate_spec(const nlohmann::json& spec);
ProcessResult run_process(const nlohmann::json& spec, const JobContext& ctx);
std::string text_report(const ProcessResult& result);
// dem/cost_estimate.hpp's estimate of a valid spec, as JSON.
nlohmann::json estimate_cost(const nlohmann::json& spec);

}  // namespace millkin::dem
