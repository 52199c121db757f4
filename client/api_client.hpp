#pragma once
// The client's view of the job API: one call per endpoint; any error becomes a ClientError that
// carries the exit code and a message in plain words (the server's problem detail and bad fields).
#include <stdexcept>
#include <string>

#include <httplib.h>
#include <nlohmann/json.hpp>

#include "exit_codes.hpp"

namespace millkin::client {

class ClientError : public std::runtime_error {
 public:
  ClientError(ExitCode code, const std::string& message) : std::runtime_error(message), code_(code) {}
  ExitCode code() const { return code_; }

 private:
  ExitCode code_;
};

class ApiClient {
 public:
  ApiClient(std::string server_url, std::string token);

  nlohmann::json get_json(const std::string& path);
  std::string get_text(const std::string& path);
  nlohmann::json submit(const std::string& process, const std::string& body, const std::string& idempotency_key,
                        bool allow_reuse);
  // Validate-only: the server's checks and cost estimate of a spec; no job is made.
  nlohmann::json estimate(const std::string& process, const std::string& body);
  nlohmann::json cancel(const std::string& job_id);
  // Streams the result file to `out_path`; returns the server's checksum header.
  std::string download(const std::string& job_id, const std::string& out_path);
  const std::string& url() const { return url_; }

 private:
  [[noreturn]] void fail(const httplib::Result& r, const std::string& what) const;
  httplib::Headers auth() const;
  std::string url_, token_;
  httplib::Client http_;
};

}  // namespace millkin::client
