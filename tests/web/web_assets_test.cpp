// Static serving of the page (server/web_assets.cpp): files of the folder are served with their type;
// nothing outside it is, however the path is spelled (dot segments, encoded, a link out), nor hidden
// files or types outside the list.
#include <gtest/gtest.h>

#include <fstream>
#include <thread>

#include "harness.hpp"
#include "server/web_assets.hpp"

namespace millkin::server::testing {
namespace {

namespace fs = std::filesystem;

void write(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p) << text;
}

class WebAssets : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = tmp_.path() / "web";
    write(root_ / "index.html", "<!doctype html><title>page</title>");
    write(root_ / "js" / "main.js", "export const x = 1;");
    write(root_ / ".hidden.js", "hidden");
    write(root_ / "notes.txt", "not a page type");
    write(tmp_.path() / "secret.json", "{\"s\": \"SECRET-CONTENT\"}");
    write(tmp_.path() / "web-sibling" / "x.js", "SIBLING-CONTENT");
    fs::create_symlink(tmp_.path() / "secret.json", root_ / "link.json");
    install_web_assets(http_, root_);
    port_ = http_.bind_to_any_port("127.0.0.1");
    thread_ = std::thread([this] { http_.listen_after_bind(); });
    while (!http_.is_running()) std::this_thread::yield();
  }
  void TearDown() override {
    http_.stop();
    thread_.join();
  }
  // The raw request line, so that no client library normalises the path first.
  std::string get(const std::string& target) {
    return raw_http(port_, "GET " + target + " HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n");
  }

  TempDir tmp_;
  fs::path root_;
  httplib::Server http_;
  std::thread thread_;
  int port_ = 0;
};

TEST_F(WebAssets, ServesThePageFilesWithTheirTypes) {
  const auto index = get("/ui/");
  EXPECT_NE(index.find("HTTP/1.1 200"), std::string::npos) << index;
  EXPECT_NE(index.find("Content-Type: text/html; charset=utf-8"), std::string::npos) << index;
  EXPECT_NE(index.find("<title>page</title>"), std::string::npos);
  const auto js = get("/ui/js/main.js");
  EXPECT_NE(js.find("Content-Type: text/javascript"), std::string::npos) << js;
  EXPECT_NE(js.find("export const x = 1;"), std::string::npos);
  EXPECT_NE(get("/ui").find("Location: /ui/"), std::string::npos);
}

TEST_F(WebAssets, NothingOutsideTheFolderIsServedHoweverThePathIsSpelled) {
  for (const std::string target :
       {"/ui/../secret.json", "/ui/js/../../secret.json", "/ui/%2e%2e/secret.json", "/ui/%2E%2E%2Fsecret.json",
        "/ui/..%2fsecret.json", "/ui/js/%2e%2e/%2e%2e/secret.json", "/ui/..\\secret.json", "/ui/%5c..%5csecret.json",
        "/ui//etc/passwd", "/ui/%2fetc%2fpasswd", "/ui/../web-sibling/x.js", "/ui/link.json", "/ui/./index.html",
        "/ui/js/./main.js", "/ui/js//main.js", "/ui/index.html%00.js"}) {
    const auto r = get(target);
    EXPECT_EQ(r.find("SECRET-CONTENT"), std::string::npos) << target << "\n" << r;
    EXPECT_EQ(r.find("SIBLING-CONTENT"), std::string::npos) << target << "\n" << r;
    EXPECT_EQ(r.find("root:"), std::string::npos) << target << "\n" << r;
    EXPECT_EQ(r.find("HTTP/1.1 200"), std::string::npos) << target << "\n" << r;
  }
}

TEST_F(WebAssets, HiddenFilesAndOtherTypesAreNotServed) {
  EXPECT_NE(get("/ui/.hidden.js").find("HTTP/1.1 404"), std::string::npos);
  EXPECT_NE(get("/ui/notes.txt").find("HTTP/1.1 404"), std::string::npos);
  EXPECT_NE(get("/ui/js").find("HTTP/1.1 404"), std::string::npos);  // a folder, no listing
  EXPECT_NE(get("/ui/missing.js").find("application/problem+json"), std::string::npos);
}

TEST(WebAssetsResolve, OnlyPlainSegmentsInsideTheRoot) {
  TempDir tmp;
  write(tmp.path() / "w" / "a.js", "a");
  EXPECT_TRUE(resolve_web_file(tmp.path() / "w", "a.js"));
  for (const std::string rel : {"../w/a.js", "./a.js", "/a.js", "a.js/", "x/../a.js", "a.js\\"})
    EXPECT_FALSE(resolve_web_file(tmp.path() / "w", rel)) << rel;
}

TEST(WebAssetsMissing, AServerWithoutTheBuiltPageSaysHowToBuildIt) {
  TempDir tmp;
  httplib::Server http;
  install_web_assets(http, tmp.path() / "no-such-folder");
  const int port = http.bind_to_any_port("127.0.0.1");
  std::thread t([&] { http.listen_after_bind(); });
  while (!http.is_running()) std::this_thread::yield();
  const auto r = raw_http(port, "GET /ui/ HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n");
  http.stop();
  t.join();
  EXPECT_NE(r.find("HTTP/1.1 404"), std::string::npos) << r;
  EXPECT_NE(r.find("install-web-deps.sh"), std::string::npos) << r;
}

}  // namespace
}  // namespace millkin::server::testing
