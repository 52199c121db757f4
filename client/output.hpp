#pragma once
// What the client prints: job tables, flattened CSV of a JSON summary, and a progress bar.
#include <ostream>
#include <string>

#include <nlohmann/json.hpp>

namespace millkin::client {

void print_job_line(std::ostream& out, const nlohmann::json& job);
void print_job_table(std::ostream& out, const nlohmann::json& jobs);
void print_job_detail(std::ostream& out, const nlohmann::json& job);
// Every scalar leaf of `value` as a "pointer,value" CSV row (RFC 4180 quoting), under a header.
void write_flat_csv(std::ostream& out, const nlohmann::json& value);
// One terminal line: [#####.....]  42% running  step 12 of 40
std::string progress_line(const nlohmann::json& job, int width = 30);

}  // namespace millkin::client
