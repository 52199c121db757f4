#include "server/server_paths.hpp"

#include <algorithm>
#include <cctype>

namespace millkin::server {

namespace {

// Replaces `from` where it is not the start of a longer name ("/srv/data" in "/srv/data2" stays).
void replace_all(std::string& text, const std::string& from, const std::string& to) {
  const auto name_char = [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.'; };
  for (std::size_t at = text.find(from); at != std::string::npos;) {
    const std::size_t end = at + from.size();
    if (from.back() != '/' && end < text.size() && name_char(text[end])) {
      at = text.find(from, end);
      continue;
    }
    text.replace(at, from.size(), to);
    at = text.find(from, at + to.size());
  }
}

}  // namespace

std::string without_server_paths(std::string text, const std::vector<ServerRoot>& roots) {
  // Each root as it may be written: absolute, and with its links resolved (/tmp may be /private/tmp).
  std::vector<std::pair<std::string, std::string>> spellings;
  for (const auto& r : roots) {
    if (r.path.empty()) continue;
    std::error_code ec;
    for (std::filesystem::path p : {std::filesystem::absolute(r.path, ec).lexically_normal(), std::filesystem::weakly_canonical(r.path, ec)}) {
      std::string s = p.string();
      while (s.size() > 1 && s.back() == '/') s.pop_back();
      if (s.size() > 1) spellings.emplace_back(s, r.name);
    }
  }
  // Longest first: a root inside another (DATA/slurm in DATA) is named by the inner one.
  std::sort(spellings.begin(), spellings.end(), [](const auto& a, const auto& b) { return a.first.size() > b.first.size(); });
  for (const auto& [path, name] : spellings) {
    replace_all(text, path + "/", "");
    replace_all(text, path, name);
  }
  return text;
}

}  // namespace millkin::server
