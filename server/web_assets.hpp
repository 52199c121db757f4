#pragma once
// The browser page (web/, docs/web.md): static files under /ui/ from one folder of the build tree, on the
// API's own port. Only GET; no listing; a path that leaves the folder, hides a dot segment or has a type
// outside the short list below is not found. The files are public, like every read of the API: the token
// guards writes (POST, DELETE), and the page sends it from the browser's session storage.
#include <filesystem>
#include <optional>
#include <string>

#include <httplib.h>

namespace millkin::server {

// The page's folder: MILLKIN_WEB_DIR from the environment, else the build tree's ui/ (set by CMake).
std::filesystem::path default_web_dir();

// The file under `root` that the URL path below /ui/ names, or nothing when it is not a servable file.
// `relative` is the decoded path ("js/main.js"); "" means index.html.
std::optional<std::filesystem::path> resolve_web_file(const std::filesystem::path& root, const std::string& relative);

// Adds GET /ui (redirect to /ui/) and GET /ui/... to `http`. The folder may be missing: then /ui/ answers
// 404 with a problem saying how to build the page.
void install_web_assets(httplib::Server& http, const std::filesystem::path& root);

}  // namespace millkin::server
