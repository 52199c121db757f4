#pragma once
// Server-side caps on how big a job may be (particles, steps, classes, replicates, ...), configured per
// process as a JSON pointer into the spec and a maximum. A number above the maximum, or an array or
// object with more entries, is refused with the field's pointer and the limit. "*" in a pointer matches
// every element, so "/beds/*/particles" caps each bed of a study.
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/validation.hpp"

namespace millkin::server {

struct ResourceLimit {
  std::string process;  // process id the limit applies to
  std::string pointer;  // e.g. "/bed/particles"
  double max = 0;
};

// "PROCESS:/POINTER=MAX", the form of the --limit flag; throws std::invalid_argument naming the problem.
ResourceLimit parse_resource_limit(const std::string& text);

void check_resource_limits(const std::vector<ResourceLimit>& limits, const std::string& process,
                           const nlohmann::json& spec, FieldErrors& errors);

}  // namespace millkin::server
