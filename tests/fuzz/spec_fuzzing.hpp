#pragma once
// What a spec fuzz target checks, for any byte string: read as JSON the way the server reads a body
// (nesting capped like http_api.cpp's), it goes through the process's validate() -- the server's and
// millkin-run's entry point to the spec readers -- without a memory error, undefined behaviour or an
// exception that is not a std::exception. A spec the input schema accepts (what the server hands the
// engine) may only be refused with ValidationError: anything else would be a 500.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include <nlohmann/json.hpp>

#include "common/validation.hpp"
#include "processes.hpp"
#include "server/schema_validator.hpp"

namespace millkin::fuzzing {

inline constexpr int kMaxJsonDepth = 64;  // the server refuses deeper bodies before parsing them

inline int check_spec(const char* process_id, const std::uint8_t* data, std::size_t size) {
  static const ProcessInfo& process = *find_process(process_id);
  static const server::SchemaValidator schema =
      server::SchemaValidator::from_file(std::string(MILLKIN_API_DIR) + "/schemas/" + process.schema_file);

  bool too_deep = false;
  const nlohmann::json::parser_callback_t cap_depth = [&](int depth, nlohmann::json::parse_event_t, nlohmann::json&) {
    if (depth > kMaxJsonDepth) too_deep = true;
    return !too_deep;
  };
  const nlohmann::json spec =
      nlohmann::json::parse(data, data + size, cap_depth, /*allow_exceptions=*/false);
  if (spec.is_discarded() || too_deep) return 0;

  try {
    process.validate(spec);  // any JSON at all: only a std::exception may come out
  } catch (const std::exception&) {
  }
  if (!schema.validate(spec).empty()) return 0;
  try {
    process.validate(spec);
  } catch (const ValidationError&) {
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: a spec the schema accepts made validate() throw %s\n", process_id, e.what());
    std::abort();
  }
  return 0;
}

}  // namespace millkin::fuzzing
