#include "server/web_assets.hpp"

#include <cstdlib>
#include <fstream>
#include <iterator>
#include <map>

#include "server/json_text.hpp"

#ifndef MILLKIN_DEFAULT_WEB_DIR
#define MILLKIN_DEFAULT_WEB_DIR "web"
#endif

namespace millkin::server {

namespace fs = std::filesystem;

namespace {

// Every type the page is made of; anything else in the folder is not served.
const std::map<std::string, std::string>& content_types() {
  static const std::map<std::string, std::string> types = {
      {".html", "text/html; charset=utf-8"},  {".js", "text/javascript; charset=utf-8"},
      {".mjs", "text/javascript; charset=utf-8"}, {".css", "text/css; charset=utf-8"},
      {".json", "application/json"},          {".svg", "image/svg+xml"},
      {".png", "image/png"}};
  return types;
}

// A segment is a plain file or folder name: not empty, not "." or "..", no leading dot (hidden files),
// no backslash or NUL (never part of a name we ship).
bool plain_segment(const std::string& s) {
  return !s.empty() && s[0] != '.' && s.find('\\') == std::string::npos && s.find('\0') == std::string::npos;
}

void not_found(httplib::Response& res, const std::string& path, const std::string& detail) {
  res.status = 404;
  const nlohmann::json body = {{"type", "urn:millkin:problem:not-found"}, {"title", "Not found"},
                               {"status", 404}, {"detail", detail}, {"instance", path}};
  res.set_content(to_json_text(body), "application/problem+json");
}

}  // namespace

fs::path default_web_dir() {
  if (const char* dir = std::getenv("MILLKIN_WEB_DIR"); dir && *dir) return dir;
  return MILLKIN_DEFAULT_WEB_DIR;
}

std::optional<fs::path> resolve_web_file(const fs::path& root, const std::string& relative) {
  const std::string rel = relative.empty() ? "index.html" : relative;
  fs::path joined = root;
  std::size_t start = 0;
  while (start <= rel.size()) {
    const std::size_t slash = rel.find('/', start);
    const std::string segment = rel.substr(start, slash == std::string::npos ? std::string::npos : slash - start);
    if (!plain_segment(segment)) return std::nullopt;
    joined /= segment;
    if (slash == std::string::npos) break;
    start = slash + 1;
  }
  if (!content_types().count(joined.extension().string())) return std::nullopt;
  // The segments are plain names, but a link inside the folder could still point out of it.
  std::error_code ec;
  const fs::path real_root = fs::canonical(root, ec);
  if (ec) return std::nullopt;
  const fs::path real = fs::canonical(joined, ec);
  if (ec || !fs::is_regular_file(real, ec)) return std::nullopt;
  const fs::path inside = real.lexically_relative(real_root);
  if (inside.empty() || *inside.begin() == "..") return std::nullopt;
  return real;
}

void install_web_assets(httplib::Server& http, const fs::path& root) {
  http.Get("/ui", [](const httplib::Request&, httplib::Response& res) { res.set_redirect("/ui/"); });
  http.Get(R"(/ui/(.*))", [root](const httplib::Request& req, httplib::Response& res) {
    std::error_code ec;
    if (!fs::is_directory(root, ec))
      return not_found(res, req.path, "this server has no web page: build it (the millkin-web target, npm ci in web/ "
                                      "by scripts/install-web-deps.sh) or set MILLKIN_WEB_DIR");
    const auto file = resolve_web_file(root, req.matches[1]);
    if (!file) return not_found(res, req.path, "no page file at " + req.path);
    std::ifstream in(*file, std::ios::binary);
    if (!in) return not_found(res, req.path, "no page file at " + req.path);
    std::string body(std::istreambuf_iterator<char>(in), {});
    res.set_header("Cache-Control", "no-cache");  // the page changes with the build; revalidate
    res.set_header("X-Content-Type-Options", "nosniff");
    res.set_content(std::move(body), content_types().at(file->extension().string()).c_str());
  });
}

}  // namespace millkin::server
