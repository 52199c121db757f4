#pragma once
// Test helpers: temporary data directories, the real server started in-process on an ephemeral
// loopback port (stopped by scope), the real binary started as a child process (for SIGKILL), and
// polling of job status with a deadline.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <functional>
#include <memory>
#include <random>
#include <regex>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <httplib.h>
#include <nlohmann/json.hpp>

#include "server/clock.hpp"
#include "server/job_store.hpp"
#include "server/server.hpp"
#include "test_processes.hpp"

namespace millkin::server::testing {

class TempDir {
 public:
  TempDir() {
    std::random_device rd;
    path_ = std::filesystem::temp_directory_path() / ("millkin-test-" + std::to_string(rd()) + std::to_string(rd()));
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

// A job as a submission stores it (accepted, an echo job unless told), for tests that drive the store.
inline JobRecord accepted_job(const std::string& id, const std::string& spec = "{}", const std::string& process = "echo") {
  JobRecord j;
  j.id = id;
  j.process = process;
  j.status = status::kAccepted;
  j.spec = spec;
  j.input_hash = "h-" + id;
  j.engine_version = "0";
  j.created = j.updated = now_rfc3339();
  return j;
}

inline ServerConfig test_config(const std::filesystem::path& data_dir) {
  ServerConfig c;
  c.port = 0;
  c.data_dir = data_dir;
  c.api_dir = MILLKIN_API_DIR;
  c.schema_dir = MILLKIN_TEST_SCHEMA_DIR;
  c.workers = 2;
  c.queue_limit = 100;
  c.http_threads = 8;
  return c;
}

// The real server, in this process, on a free 127.0.0.1 port.
class InProcessServer {
 public:
  explicit InProcessServer(ServerConfig config, const std::vector<ProcessInfo>& registry = test_processes_with_gate())
      : server_(std::make_unique<Server>(std::move(config), registry)) {
    port_ = server_->start();
  }
  ~InProcessServer() { server_->stop(); }
  int port() const { return port_; }
  httplib::Client client() const {
    httplib::Client c("127.0.0.1", port_);
    c.set_read_timeout(10, 0);
    return c;
  }

 private:
  std::unique_ptr<Server> server_;
  int port_ = 0;
};

// The real millkin-test-server binary as a child process; reads its port from the start-up line.
class ChildServer {
 public:
  explicit ChildServer(std::vector<std::string> args) {
    int out[2];
    if (pipe(out) != 0) throw std::runtime_error("pipe failed");
    pid_ = fork();
    if (pid_ == 0) {
      dup2(out[1], STDOUT_FILENO);
      close(out[0]);
      close(out[1]);
      std::vector<char*> argv;
      std::string bin = MILLKIN_TEST_SERVER_BIN;
      argv.push_back(bin.data());
      for (auto& a : args) argv.push_back(a.data());
      argv.push_back(nullptr);
      execv(bin.c_str(), argv.data());
      _exit(127);
    }
    close(out[1]);
    // Blocks until the server prints its start-up line (it does so once it accepts connections).
    std::string line;
    char c;
    while (read(out[0], &c, 1) == 1 && c != '\n') line += c;
    close(out[0]);
    const auto at = line.find("http://127.0.0.1:");
    if (at == std::string::npos) {
      kill_now();
      throw std::runtime_error("millkin-test-server did not start: '" + line + "'");
    }
    port_ = std::stoi(line.substr(at + 17));
  }
  ~ChildServer() {
    if (pid_ > 0) {
      ::kill(pid_, SIGTERM);
      waitpid(pid_, nullptr, 0);
    }
  }
  void kill_now() {
    if (pid_ <= 0) return;
    ::kill(pid_, SIGKILL);
    waitpid(pid_, nullptr, 0);
    pid_ = -1;
  }
  int port() const { return port_; }
  httplib::Client client() const {
    httplib::Client c("127.0.0.1", port_);
    c.set_read_timeout(10, 0);
    return c;
  }

 private:
  pid_t pid_ = -1;
  int port_ = 0;
};

// Sends `request` byte for byte (no client library to escape or refuse it) and returns the whole
// response text, or "" if the connection closed without one (what a crashed server gives).
inline std::string raw_http(int port, const std::string& request) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) throw std::runtime_error("socket failed");
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<std::uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  timeval tv{10, 0};
  ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    ::close(fd);
    return "";
  }
  for (std::size_t sent = 0; sent < request.size();) {
    const auto n = ::send(fd, request.data() + sent, request.size() - sent, MSG_NOSIGNAL);
    if (n <= 0) break;
    sent += static_cast<std::size_t>(n);
  }
  std::string response;
  char buf[4096];
  for (ssize_t n; (n = ::recv(fd, buf, sizeof buf, 0)) > 0;) response.append(buf, static_cast<std::size_t>(n));
  ::close(fd);
  return response;
}

inline nlohmann::json body_of(const httplib::Result& r) {
  if (!r) throw std::runtime_error("no HTTP response: " + httplib::to_string(r.error()));
  return nlohmann::json::parse(r->body);
}

inline nlohmann::json post_job(httplib::Client& c, const std::string& process, const nlohmann::json& spec,
                               int expect = 201) {
  auto r = c.Post(("/processes/" + process + "/execution").c_str(), spec.dump(), "application/json");
  if (!r || r->status != expect)
    throw std::runtime_error("POST " + process + ": expected " + std::to_string(expect) + ", got " +
                             (r ? std::to_string(r->status) + " " + r->body : httplib::to_string(r.error())));
  return nlohmann::json::parse(r->body);
}

// Polls GET /jobs/{id} until `done` holds (or 20 s pass, which fails the test through the exception).
inline nlohmann::json wait_job(httplib::Client& c, const std::string& id,
                               const std::function<bool(const nlohmann::json&)>& done,
                               std::chrono::milliseconds timeout = std::chrono::seconds(20)) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  nlohmann::json last;
  while (std::chrono::steady_clock::now() < deadline) {
    auto r = c.Get(("/jobs/" + id).c_str());
    if (r && r->status == 200) {
      last = nlohmann::json::parse(r->body);
      if (done(last)) return last;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  throw std::runtime_error("job " + id + " did not reach the expected state; last: " + last.dump());
}

// Whether a response text names an absolute path: a '/' that starts a word and is followed by a name
// ("/tmp/x", "[/srv/data]", "file=/x"). Issue 11 §3: no response says where the server keeps its files.
inline bool has_absolute_path(const std::string& text) {
  static const std::regex path(R"((^|[\s'"(\[{<=:,;])/[A-Za-z0-9_.~-])");
  return std::regex_search(text, path);
}

inline bool is_finished(const nlohmann::json& j) {
  const std::string s = j.at("status");
  return s == "successful" || s == "failed" || (s == "dismissed" && j.contains("finished"));
}

}  // namespace millkin::server::testing
