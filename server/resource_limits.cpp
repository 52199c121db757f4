#include "server/resource_limits.hpp"

#include <sstream>
#include <stdexcept>

namespace millkin::server {

namespace {

std::vector<std::string> split_pointer(const std::string& pointer) {
  std::vector<std::string> tokens;
  std::size_t at = 1;
  while (at <= pointer.size()) {
    std::size_t next = pointer.find('/', at);
    if (next == std::string::npos) next = pointer.size();
    std::string t;  // RFC 6901 unescaping: ~1 is '/', ~0 is '~'
    for (std::size_t i = at; i < next; ++i) {
      if (pointer[i] == '~' && i + 1 < next && (pointer[i + 1] == '0' || pointer[i + 1] == '1')) {
        t += pointer[i + 1] == '1' ? '/' : '~';
        ++i;
      } else {
        t += pointer[i];
      }
    }
    tokens.push_back(t);
    at = next + 1;
  }
  return tokens;
}

// Appends one pointer token; built in place (GCC 12 warns falsely on the `a + "/" + b` form).
std::string child_path(const std::string& path, const std::string& token) {
  std::string out = path;
  out += '/';
  out += token;
  return out;
}

std::string format_number(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

void check_at(const nlohmann::json& value, const std::vector<std::string>& tokens, std::size_t depth,
              const std::string& path, const ResourceLimit& limit, FieldErrors& errors) {
  if (depth == tokens.size()) {
    if (value.is_number() && value.get<double>() > limit.max)
      errors.add(path, "must be at most " + format_number(limit.max) + " on this server, got " + value.dump());
    else if ((value.is_array() || value.is_object()) && static_cast<double>(value.size()) > limit.max)
      errors.add(path, "may hold at most " + format_number(limit.max) + " entries on this server, got " +
                           std::to_string(value.size()));
    return;
  }
  const std::string& t = tokens[depth];
  if (t == "*") {
    if (value.is_array())
      for (std::size_t i = 0; i < value.size(); ++i)
        check_at(value[i], tokens, depth + 1, child_path(path, std::to_string(i)), limit, errors);
    else if (value.is_object())
      for (const auto& [k, v] : value.items()) check_at(v, tokens, depth + 1, child_path(path, k), limit, errors);
    return;
  }
  if (value.is_object() && value.contains(t)) {
    check_at(value.at(t), tokens, depth + 1, child_path(path, t), limit, errors);
  } else if (value.is_array() && !t.empty() && t.find_first_not_of("0123456789") == std::string::npos) {
    const std::size_t i = std::stoul(t);
    if (i < value.size()) check_at(value[i], tokens, depth + 1, child_path(path, t), limit, errors);
  }
}

}  // namespace

ResourceLimit parse_resource_limit(const std::string& text) {
  const auto colon = text.find(':');
  const auto equals = text.rfind('=');
  if (colon == std::string::npos || equals == std::string::npos || equals < colon || colon == 0 ||
      text.compare(colon + 1, 1, "/") != 0)
    throw std::invalid_argument("limit '" + text + "' is not of the form PROCESS:/POINTER=MAX");
  ResourceLimit l{text.substr(0, colon), text.substr(colon + 1, equals - colon - 1), 0};
  try {
    std::size_t used = 0;
    l.max = std::stod(text.substr(equals + 1), &used);
    if (used != text.size() - equals - 1) throw std::invalid_argument("trailing characters");
  } catch (const std::exception&) {
    throw std::invalid_argument("limit '" + text + "': MAX is not a number");
  }
  return l;
}

void check_resource_limits(const std::vector<ResourceLimit>& limits, const std::string& process,
                           const nlohmann::json& spec, FieldErrors& errors) {
  for (const auto& l : limits)
    if (l.process == process) check_at(spec, split_pointer(l.pointer), 0, "", l, errors);
}

}  // namespace millkin::server
