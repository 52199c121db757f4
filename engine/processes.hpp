#pragma once
// The registry of runnable processes: the one place a process is added.
// The offline runner, the server and the tests all go through it.
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/job_context.hpp"
#include "common/process_result.hpp"

namespace millkin {

struct ProcessInfo {
  std::string id;           // "pbm", "dem-impact", "study"
  std::string title;
  std::string description;
  std::string schema_file;  // JSON Schema of the input, relative to api/schemas/
  // Checks the whole spec without simulating anything; throws ValidationError naming each bad field.
  std::function<void(const nlohmann::json& spec)> validate;
  // Runs the job; reports progress and honours cancellation through the context.
  std::function<ProcessResult(const nlohmann::json& spec, const JobContext& ctx)> run;
  // A human-readable table of a result, for terminals.
  std::function<std::string(const ProcessResult& result)> text_report;
  // What a valid spec will cost (particles, steps, memory, CPU seconds), without running it; empty for
  // a process without a cost model. Called after validate.
  std::function<nlohmann::json(const nlohmann::json& spec)> estimate = {};
};

const std::vector<ProcessInfo>& processes();
const ProcessInfo* find_process(std::string_view id);

}  // namespace millkin
