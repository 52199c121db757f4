#include "server/problem_json.hpp"

namespace millkin::server {

nlohmann::json HttpError::body(const std::string& instance) const {
  nlohmann::json b = {{"type", type_}, {"title", title_}, {"status", status_}, {"detail", what()}};
  if (!instance.empty()) b["instance"] = instance;
  if (!errors_.empty()) {
    b["errors"] = nlohmann::json::array();
    for (const auto& e : errors_) b["errors"].push_back({{"pointer", e.pointer}, {"reason", e.reason}});
  }
  return b;
}

}  // namespace millkin::server
