#pragma once
// The HTTP routes (OGC API - Processes style). One wrapper does auth, timing and serialisation; one
// exception mapper turns every error into an RFC 9457 problem response. Handlers stay short: a
// simulation never runs in one.
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <httplib.h>

#include "processes.hpp"
#include "server/executor.hpp"
#include "server/job_store.hpp"
#include "server/metrics.hpp"
#include "server/result_storage.hpp"
#include "server/schema_validator.hpp"
#include "server/server_config.hpp"

namespace millkin::server {

class HttpApi {
 public:
  HttpApi(const ServerConfig& config, const std::vector<ProcessInfo>& registry,
          std::map<std::string, SchemaValidator>& schemas, JobStore& store, ResultStorage& storage,
          Executor& executor, Metrics& metrics);
  void install(httplib::Server& http);

  struct Reply {
    int status = 200;
    std::string body;
    std::string content_type = "application/json";
    std::vector<std::pair<std::string, std::string>> headers;
    std::filesystem::path file;  // when set, streamed as the body
  };

 private:
  // kPublic: never a token; kRead: the read token when one is set; kWrite: the token.
  enum class Access { kPublic, kRead, kWrite };
  using Handler = Reply (HttpApi::*)(const httplib::Request&);
  struct Route {
    const char* method;
    const char* pattern;
    Access access;
    Handler handler;
  };
  static const std::vector<Route>& routes();
  // "GET, HEAD, DELETE" for a path some route matches, "" for none.
  static std::string allowed_methods(const std::string& path);
  void check_read_token(const httplib::Request& req) const;
  httplib::Server::Handler route(Access access, Handler handler);
  void check_token(const httplib::Request& req) const;

  Reply landing(const httplib::Request&);
  Reply health(const httplib::Request&);
  Reply conformance(const httplib::Request&);
  Reply metrics(const httplib::Request&);
  Reply openapi(const httplib::Request&);
  Reply list_processes(const httplib::Request&);
  Reply describe_process(const httplib::Request&);
  Reply execute(const httplib::Request&);
  Reply estimate(const httplib::Request&);
  Reply list_jobs(const httplib::Request&);
  Reply job_status(const httplib::Request&);
  Reply job_results(const httplib::Request&);
  Reply job_result_file(const httplib::Request&);
  Reply dismiss_job(const httplib::Request&);

  const ProcessInfo& process_or_404(const std::string& id) const;
  JobRecord job_or_404(const std::string& id);
  JobRecord finished_job_or_problem(const std::string& id);
  // Every check of a submission; returns the spec the engine sees (a bed from a job resolved).
  nlohmann::json validate_spec(const ProcessInfo& process, const nlohmann::json& spec) const;
  static nlohmann::json read_spec_body(const httplib::Request& req);
  JobRecord enqueue(const ProcessInfo& process, const nlohmann::json& spec, bool allow_reuse,
                    const std::string& idempotency_key);

  const ServerConfig& config_;
  const std::vector<ProcessInfo>& registry_;
  std::map<std::string, SchemaValidator>& schemas_;
  JobStore& store_;
  ResultStorage& storage_;
  Executor& executor_;
  Metrics& metrics_;
};

}  // namespace millkin::server
