#pragma once
// JSON text for the wire and the store. Request bytes (paths, queries, headers, ids) reach problem
// details and job messages unchecked; nlohmann::json::dump() throws type_error.316 on invalid UTF-8,
// which inside an httplib handler took the whole server down. Here invalid bytes become U+FFFD instead.
#include <string>

#include <nlohmann/json.hpp>

namespace millkin::server {

inline std::string to_json_text(const nlohmann::json& j, int indent = -1) {
  return j.dump(indent, ' ', /*ensure_ascii=*/false, nlohmann::json::error_handler_t::replace);
}

}  // namespace millkin::server
