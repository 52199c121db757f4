// libFuzzer target: raw bytes as HTTP requests into the server's request handling -- httplib's request
// parser, the pre-routing check (token, chunked bodies), the router and every HttpApi handler -- over an
// in-memory stream instead of a socket (httplib::Server::process_request is the seam httplib's own fuzzer
// uses). The API runs on the real process registry, schemas and an SQLite job store holding one job in
// each state; jobs it accepts are stored but never run.
//
// Checked for every input, beyond what ASan/UBSan see: no exception leaves the server; every answer is a
// complete HTTP response; a JSON answer (problem+json included) parses as JSON, so as valid UTF-8; only a
// 206 carries part of a body; and no
// answer is a 5xx other than "result file missing" (the one the fixtures can reach honestly) -- a 500
// means an exception nobody mapped, and no request may cause one.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <unistd.h>

#include <httplib.h>
#include <nlohmann/json.hpp>

#include "common/version.hpp"
#include "processes.hpp"
#include "server/executor.hpp"
#include "server/http_api.hpp"
#include "server/job_store.hpp"
#include "server/metrics.hpp"
#include "server/problem_json.hpp"
#include "server/result_storage.hpp"
#include "server/schema_validator.hpp"

namespace {

using namespace millkin::server;

// The request bytes in, the response bytes out.
class MemoryStream : public httplib::Stream {
 public:
  MemoryStream(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}
  bool is_readable() const override { return true; }
  bool is_writable() const override { return true; }
  ssize_t read(char* ptr, std::size_t size) override {
    const std::size_t n = std::min(size, size_ - pos_);
    std::copy(data_ + pos_, data_ + pos_ + n, ptr);
    pos_ += n;
    return static_cast<ssize_t>(n);
  }
  ssize_t write(const char* ptr, std::size_t size) override {
    out.append(ptr, size);
    return static_cast<ssize_t>(size);
  }
  void get_remote_ip_and_port(std::string& ip, int& port) const override { ip = "127.0.0.1", port = 40000; }
  void get_local_ip_and_port(std::string& ip, int& port) const override { ip = "127.0.0.1", port = 8080; }
  socket_t socket() const override { return INVALID_SOCKET; }
  bool exhausted() const { return pos_ >= size_; }
  std::string out;

 private:
  const std::uint8_t* data_;
  std::size_t size_, pos_ = 0;
};

// Takes every job and runs none: the fuzzer exercises the API, not the engine.
class ParkingExecutor : public Executor {
 public:
  bool try_reserve() override { return true; }
  void release_reservation() override {}
  void submit(const std::string&) override { ++submitted; }
  void resume(const std::string&) override {}
  void cancel(const std::string&) override {}
  std::size_t queued() const override { return 0; }
  std::size_t running() const override { return 0; }
  std::size_t capacity() const override { return 1000; }
  std::size_t workers() const override { return 1; }
  void stop() override {}
  std::size_t submitted = 0;
};

class FuzzedServer : public httplib::Server {
 public:
  // One request off the stream; false when the connection would close.
  bool serve_one(MemoryStream& stream) {
    bool closed = false;
    const bool ok = process_request(stream, /*close_connection=*/false, closed, nullptr);
    return ok && !closed;
  }
};

JobRecord fixture_job(const std::string& id, const char* state) {
  JobRecord j;
  j.id = id;
  j.process = "pbm";
  j.status = state;
  j.message = std::string("fixture ") + state;
  j.spec = "{}";
  j.engine_version = millkin::kEngineVersion;
  j.input_hash = "fnv1a64:0";
  j.created = j.updated = "2026-01-01T00:00:00Z";
  return j;
}

// Everything the API needs, built once per process. The job ids are fixed so the seed corpus can name them.
// The store starts afresh after kJobsPerStore accepted jobs: every list and count would otherwise slow
// down as it grows (the first 1e6-run campaign fell from 760 to 110 exec/s).
class Fixture {
 public:
  static constexpr std::size_t kJobsPerStore = 200;
  const bool verbose = std::getenv("MILLKIN_FUZZ_VERBOSE") != nullptr;  // prints each response's status line

  const std::string& data_dir() const { return dir_string_; }

  Fixture() {
    const std::filesystem::path shm = "/dev/shm";
    const auto base = std::filesystem::is_directory(shm) ? shm : std::filesystem::temp_directory_path();
    remove_stale_dirs(base);
    dir_ = base / ("millkin-fuzz-http-" + std::to_string(::getpid()));
    config_.data_dir = dir_;
    dir_string_ = dir_.string();
    config_.api_dir = MILLKIN_API_DIR;
    config_.schema_dir = config_.api_dir / "schemas";
    config_.token = "fuzz-token";
    for (const auto& p : millkin::processes())
      schemas_.emplace(p.id, SchemaValidator::from_file(config_.schema_dir / p.schema_file));
    // A real summary for the successful job: the engine's own, from the linear PBM example.
    std::ifstream example(std::string(MILLKIN_EXAMPLES_DIR) + "/pbm-linear.json");
    summary_ = millkin::find_process("pbm")->run(nlohmann::json::parse(example), {}).summary.dump();
    fresh_store();
  }
  ~Fixture() { remove_dir(); }

  FuzzedServer& http() {
    if (executor_.submitted >= kJobsPerStore) fresh_store();
    return *http_;
  }

 private:
  void fresh_store() {
    http_.reset();
    api_.reset();
    storage_.reset();
    store_.reset();
    remove_dir();
    executor_.submitted = 0;
    std::filesystem::create_directories(dir_ / "results");
    store_ = std::make_unique<JobStore>(dir_ / "jobs.sqlite");
    store_->insert(fixture_job("00000000000000000000000000000001", status::kAccepted));
    store_->insert(fixture_job("00000000000000000000000000000002", status::kRunning));
    store_->insert(fixture_job("00000000000000000000000000000004", status::kFailed));
    store_->insert(fixture_job("00000000000000000000000000000005", status::kDismissed));
    JobRecord done = fixture_job("00000000000000000000000000000003", status::kSuccessful);
    done.summary = summary_;
    done.arrays = "[]";
    done.result_path = "results/" + done.id + ".h5";
    done.result_checksum = "fnv1a64:0";
    std::ofstream(dir_ / *done.result_path) << "not really HDF5, but bytes to stream";
    store_->insert(done);
    // One the store says succeeded but whose file is gone: the honest 500 the checks allow.
    JobRecord lost = done;
    lost.id = "00000000000000000000000000000006";
    lost.result_path = "results/" + lost.id + ".h5";
    store_->insert(lost);

    storage_ = std::make_unique<ResultStorage>(dir_, StorageLimits{config_.max_result_bytes, config_.result_quota_bytes});
    api_ = std::make_unique<HttpApi>(config_, millkin::processes(), schemas_, *store_, *storage_, executor_, metrics_);
    http_ = std::make_unique<FuzzedServer>();
    http_->set_payload_max_length(config_.max_body_bytes);
    api_->install(*http_);
  }
  void remove_dir() {
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }
  // libFuzzer ends a process without running static destructors: folders of processes gone are removed here.
  static void remove_stale_dirs(const std::filesystem::path& base) {
    std::error_code ec;
    for (const auto& e : std::filesystem::directory_iterator(base, ec)) {
      const std::string name = e.path().filename().string();
      const std::string prefix = "millkin-fuzz-http-";
      if (name.rfind(prefix, 0) == 0 && !std::filesystem::exists("/proc/" + name.substr(prefix.size())))
        std::filesystem::remove_all(e.path(), ec);
    }
  }

  std::filesystem::path dir_;
  std::string dir_string_;
  ServerConfig config_;
  std::map<std::string, SchemaValidator> schemas_;
  std::string summary_;
  Metrics metrics_;
  ParkingExecutor executor_;
  std::unique_ptr<JobStore> store_;
  std::unique_ptr<ResultStorage> storage_;
  std::unique_ptr<HttpApi> api_;
  std::unique_ptr<FuzzedServer> http_;
};

[[noreturn]] void fail(const char* what, const std::string& response) {
  std::fprintf(stderr, "http fuzzer: %s\n--- response ---\n%s\n", what, response.substr(0, 4000).c_str());
  std::abort();
}

// The checks on one response (the bytes one process_request call wrote). data_dir: the server's data
// directory, which no answer may name (issue 11 §3: no server path in any response) unless the request
// itself held it: a 404 names the path it was asked for, and the fuzzer learns the directory's name from
// the server's own comparisons (seen: GET /dev/shm/millkin-fuzz-http-N/processes/... echoed back).
void check_response(const std::string& out, const std::string& data_dir, std::string_view request) {
  std::string rest = out;
  while (rest.rfind("HTTP/1.1 100 Continue\r\n\r\n", 0) == 0) rest.erase(0, 25);
  if (rest.rfind("HTTP/1.1 ", 0) != 0 || rest.size() < 12) fail("not an HTTP response", out);
  const int status = std::atoi(rest.c_str() + 9);
  const auto header_end = rest.find("\r\n\r\n");
  if (header_end == std::string::npos) fail("response headers not terminated", out);
  const std::string head = rest.substr(0, header_end);
  const std::string body = rest.substr(header_end + 4);
  const bool json = head.find("Content-Type: application/json") != std::string::npos ||
                    head.find("Content-Type: application/problem+json") != std::string::npos;
  const bool has_body = head.find("Content-Length: 0\r") == std::string::npos && !body.empty();
  // Part of a body goes with 206 only (RFC 9110 15.3.7): a 200 or a problem cut to a Range is a broken answer.
  const bool partial = head.find("\r\nContent-Range: ") != std::string::npos;
  if (partial && status != 206) fail("a Content-Range on an answer that is not 206", out);
  const bool compressed = head.find("\r\nContent-Encoding: ") != std::string::npos;  // gzip/brotli if asked
  if (json && has_body && !partial && !compressed && nlohmann::json::parse(body, nullptr, /*allow_exceptions=*/false).is_discarded())
    fail("a JSON response that does not parse (invalid UTF-8 or truncated)", out);
  if (status >= 500 && body.find(millkin::server::problem::kResultMissing) == std::string::npos)
    fail("a 5xx answer", out);
  if (out.find(data_dir) != std::string::npos && request.find(data_dir) == std::string_view::npos)
    fail("an answer that names the server's data directory", out);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static Fixture fixture;
  MemoryStream stream(data, size);
  // Pipelined requests on one connection, as a keep-alive client sends them; a few at most.
  for (int i = 0; i < 4 && !stream.exhausted(); ++i) {
    stream.out.clear();
    bool more = false;
    try {
      more = fixture.http().serve_one(stream);
    } catch (const std::exception& e) {
      fail(e.what(), stream.out);
    }
    if (!stream.out.empty())
      check_response(stream.out, fixture.data_dir(), {reinterpret_cast<const char*>(data), size});
    if (fixture.verbose) std::fprintf(stderr, "  -> %s\n", stream.out.substr(0, stream.out.find('\r')).c_str());
    // httplib closes the connection after an answer that says so (a refused body is never read).
    if (!more || stream.out.find("\r\nConnection: close\r\n") != std::string::npos) break;
  }
  return 0;
}
