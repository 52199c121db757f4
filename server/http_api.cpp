#include "server/http_api.hpp"

#include <algorithm>
#include <chrono>
#include <fstream>
#include <iostream>
#include <memory>
#include <random>
#include <regex>

#include "common/version.hpp"
#include "server/checksum.hpp"
#include "server/clock.hpp"
#include "server/bed_from_job.hpp"
#include "server/job_runner.hpp"
#include "server/json_text.hpp"
#include "server/problem_json.hpp"
#include "server/sqlite_db.hpp"

namespace millkin::server {

namespace {

constexpr int kMaxJsonDepth = 64;  // deeper input is refused before any recursive code sees it
constexpr int kMaxPageSize = 1000;

HttpApi::Reply json_reply(int status, const nlohmann::json& body) {
  HttpApi::Reply r;
  r.status = status;
  r.body = to_json_text(body);
  return r;
}

std::string new_job_id() {
  thread_local std::mt19937_64 rng{std::random_device{}()};
  char buf[33];
  std::snprintf(buf, sizeof buf, "%016llx%016llx", static_cast<unsigned long long>(rng()),
                static_cast<unsigned long long>(rng()));
  return buf;
}

// Counts bracket nesting outside strings, so a pathological body is refused before the parser,
// validators and serialisers (some recursive) touch it.
int json_depth(const std::string& text) {
  int depth = 0, deepest = 0;
  bool in_string = false, escaped = false;
  for (char c : text) {
    if (in_string) {
      if (escaped) escaped = false;
      else if (c == '\\') escaped = true;
      else if (c == '"') in_string = false;
    } else if (c == '"') {
      in_string = true;
    } else if (c == '{' || c == '[') {
      deepest = std::max(deepest, ++depth);
    } else if (c == '}' || c == ']') {
      --depth;
    }
  }
  return deepest;
}

bool constant_time_equal(const std::string& a, const std::string& b) {
  if (a.size() != b.size()) return false;
  unsigned char diff = 0;
  for (std::size_t i = 0; i < a.size(); ++i) diff |= static_cast<unsigned char>(a[i] ^ b[i]);
  return diff == 0;
}

nlohmann::json link(const std::string& href, const std::string& rel, const std::string& type,
                    const std::string& title = {}) {
  nlohmann::json l = {{"href", href}, {"rel", rel}, {"type", type}};
  if (!title.empty()) l["title"] = title;
  return l;
}

nlohmann::json job_json(const JobRecord& j) {
  nlohmann::json b = {{"jobID", j.id},
                      {"processID", j.process},
                      {"type", "process"},
                      {"status", j.status},
                      {"message", j.message},
                      {"progress", j.progress},
                      {"created", j.created},
                      {"updated", j.updated},
                      {"engineVersion", j.engine_version},
                      {"inputHash", j.input_hash},
                      {"attempts", j.attempts}};
  if (j.started) b["started"] = *j.started;
  if (j.finished) b["finished"] = *j.finished;
  if (j.reused_from) b["reusedFrom"] = *j.reused_from;
  b["links"] = nlohmann::json::array({link("/jobs/" + j.id, "self", "application/json")});
  if (j.status == status::kSuccessful) {
    b["links"].push_back(link("/jobs/" + j.id + "/results", "http://www.opengis.net/def/rel/ogc/1.0/results",
                              "application/json", "results"));
    b["links"].push_back(link("/jobs/" + j.id + "/results.h5", "enclosure", "application/x-hdf5", "result arrays"));
  }
  return b;
}

nlohmann::json process_summary(const ProcessInfo& p) {
  return {{"id", p.id},
          {"title", p.title},
          {"description", p.description},
          {"version", kEngineVersion},
          {"jobControlOptions", {"async-execute", "dismiss"}},
          {"links", {link("/processes/" + p.id, "self", "application/json"),
                     link("/processes/" + p.id + "/execution", "http://www.opengis.net/def/rel/ogc/1.0/execute",
                          "application/json")}}};
}

HttpError to_http_error(std::exception_ptr ep) {
  try {
    std::rethrow_exception(ep);
  } catch (const HttpError& e) {
    return e;
  } catch (const ValidationError& e) {
    return HttpError(400, problem::kInvalidInput, "Invalid input",
                     "the spec has " + std::to_string(e.errors().size()) + " invalid field(s)", e.errors());
  } catch (const nlohmann::json::parse_error& e) {
    return HttpError(400, problem::kMalformedJson, "Malformed JSON", std::string("the body is not JSON: ") + e.what());
  } catch (const DatabaseError& e) {
    std::cerr << "millkin-server: job store error: " << e.what() << "\n";
    return HttpError(503, problem::kInternal, "Job store unavailable", "the job store could not be reached; retry",
                     {}, {{"Retry-After", "1"}});
  } catch (const std::exception& e) {
    std::cerr << "millkin-server: internal error: " << e.what() << "\n";
    return HttpError(500, problem::kInternal, "Internal server error", "the server failed to answer this request");
  } catch (...) {
    return HttpError(500, problem::kInternal, "Internal server error", "the server failed to answer this request");
  }
}

// Never throws: it is the last thing a handler does, and an exception escaping it would reach httplib.
void write_problem(httplib::Response& res, const HttpError& e, const std::string& instance) noexcept {
  try {
    res.status = e.status();
    for (const auto& [k, v] : e.headers()) res.set_header(k, v);
    res.set_content(to_json_text(e.body(instance)), "application/problem+json");
  } catch (...) {
    res.status = 500;
    res.set_content(R"({"type":"urn:millkin:problem:internal-error","title":"Internal server error","status":500,)"
                    R"("detail":"the server failed to describe its error"})",
                    "application/problem+json");
  }
}

std::optional<std::string> query(const httplib::Request& req, const char* name) {
  if (!req.has_param(name)) return std::nullopt;
  return req.get_param_value(name);
}

long long integer_param(const httplib::Request& req, const char* name, long long fallback, long long lo,
                        long long hi) {
  const auto v = query(req, name);
  if (!v) return fallback;
  try {
    std::size_t used = 0;
    const long long n = std::stoll(*v, &used);
    if (used == v->size() && n >= lo && n <= hi) return n;
  } catch (const std::exception&) {
  }
  throw HttpError(400, problem::kInvalidParameter, "Invalid query parameter",
                  std::string("query parameter '") + name + "' must be an integer in [" + std::to_string(lo) + ", " +
                      std::to_string(hi) + "], got '" + *v + "'",
                  {{std::string("/query/") + name, "must be an integer in [" + std::to_string(lo) + ", " +
                                                       std::to_string(hi) + "]"}});
}

// httplib cuts whatever body it sends to the request's Range and keeps the status it was given: a 404
// problem or a 200 job came back as an 8-byte fragment with Content-Range (found by the HTTP fuzzer).
// Only the result file is served in parts (206); every other answer ignores Range, as RFC 9110 14.2
// allows. The Request is httplib's own mutable object, handed to handlers as const.
void ignore_range(const httplib::Request& req) { const_cast<httplib::Request&>(req).ranges.clear(); }

}  // namespace

HttpApi::HttpApi(const ServerConfig& config, const std::vector<ProcessInfo>& registry,
                 std::map<std::string, SchemaValidator>& schemas, JobStore& store, ResultStorage& storage,
                 Executor& executor, Metrics& metrics)
    : config_(config), registry_(registry), schemas_(schemas), store_(store), storage_(storage),
      executor_(executor), metrics_(metrics) {}

// With --read-token, reads need it (or the write token); /, /health and /openapi.yaml stay public.
void HttpApi::check_read_token(const httplib::Request& req) const {
  if (config_.read_token.empty()) return;
  const std::string got = req.get_header_value("Authorization");
  if (constant_time_equal(got, "Bearer " + config_.read_token)) return;
  if (!config_.token.empty() && constant_time_equal(got, "Bearer " + config_.token)) return;
  throw HttpError(401, problem::kUnauthorized, "Unauthorized",
                  got.empty() ? "this server needs 'Authorization: Bearer <token>' to read jobs and processes"
                              : "the bearer token is neither this server's read token nor its write token",
                  {}, {{"WWW-Authenticate", "Bearer realm=\"millkin\""}});
}

void HttpApi::check_token(const httplib::Request& req) const {
  if (config_.token.empty()) return;
  const std::string expected = "Bearer " + config_.token;
  const std::string got = req.get_header_value("Authorization");
  if (!constant_time_equal(got, expected))
    throw HttpError(401, problem::kUnauthorized, "Unauthorized",
                    got.empty() ? "this server needs 'Authorization: Bearer <token>' to submit or cancel jobs"
                                : "the bearer token is not the one this server was started with",
                    {}, {{"WWW-Authenticate", "Bearer realm=\"millkin\""}});
}

httplib::Server::Handler HttpApi::route(Access access, Handler handler) {
  return [this, access, handler](const httplib::Request& req, httplib::Response& res) {
    const auto t0 = std::chrono::steady_clock::now();
    try {
      if (access == Access::kWrite) check_token(req);
      if (access == Access::kRead) check_read_token(req);
      Reply r = (this->*handler)(req);
      res.status = r.status;
      for (const auto& [k, v] : r.headers) res.set_header(k, v);
      if (!r.file.empty()) {
        if (r.status == 200 && !req.ranges.empty()) res.status = 206;
        auto in = std::make_shared<std::ifstream>(r.file, std::ios::binary);
        if (!*in) throw HttpError(500, problem::kResultMissing, "Result file unreadable", "the result file cannot be read");
        const auto size = std::filesystem::file_size(r.file);
        res.set_content_provider(size, r.content_type, [in](std::size_t offset, std::size_t length, httplib::DataSink& sink) {
          std::vector<char> buf(std::min<std::size_t>(length, 1 << 16));
          in->seekg(static_cast<std::streamoff>(offset));
          in->read(buf.data(), static_cast<std::streamsize>(buf.size()));
          const auto got = in->gcount();
          if (got <= 0) return false;
          sink.write(buf.data(), static_cast<std::size_t>(got));
          return true;
        });
      } else {
        ignore_range(req);
        res.set_content(r.body, r.content_type.c_str());
      }
    } catch (...) {
      ignore_range(req);
      write_problem(res, to_http_error(std::current_exception()), req.path);
    }
    metrics_.request(res.status, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  };
}

// Every route: method, path pattern, access, handler. The same table registers the handlers and answers
// a known path asked with another method (405 with Allow).
const std::vector<HttpApi::Route>& HttpApi::routes() {
  static const std::vector<Route> table = {
      {"GET", "/", Access::kPublic, &HttpApi::landing},
      {"GET", "/health", Access::kPublic, &HttpApi::health},
      {"GET", "/conformance", Access::kRead, &HttpApi::conformance},
      {"GET", "/metrics", Access::kRead, &HttpApi::metrics},
      {"GET", "/openapi.yaml", Access::kPublic, &HttpApi::openapi},
      {"GET", "/processes", Access::kRead, &HttpApi::list_processes},
      {"GET", R"(/processes/([^/]+))", Access::kRead, &HttpApi::describe_process},
      {"POST", R"(/processes/([^/]+)/execution)", Access::kWrite, &HttpApi::execute},
      {"POST", R"(/processes/([^/]+)/estimate)", Access::kWrite, &HttpApi::estimate},
      {"GET", "/jobs", Access::kRead, &HttpApi::list_jobs},
      {"GET", R"(/jobs/([^/]+))", Access::kRead, &HttpApi::job_status},
      {"DELETE", R"(/jobs/([^/]+))", Access::kWrite, &HttpApi::dismiss_job},
      {"GET", R"(/jobs/([^/]+)/results)", Access::kRead, &HttpApi::job_results},
      {"GET", R"(/jobs/([^/]+)/results\.h5)", Access::kRead, &HttpApi::job_result_file},
  };
  return table;
}

namespace {

HttpError method_not_allowed(const httplib::Request& req, const std::string& allow) {
  return HttpError(405, problem::kMethodNotAllowed, "Method not allowed",
                   req.method + " is not allowed on " + req.path + "; allowed: " + allow, {}, {{"Allow", allow}});
}

}  // namespace

std::string HttpApi::allowed_methods(const std::string& path) {
  static const std::vector<std::pair<std::regex, std::string>> patterns = [] {
    std::vector<std::pair<std::regex, std::string>> out;
    for (const auto& r : routes()) out.emplace_back(std::regex(r.pattern), r.method);
    return out;
  }();
  std::string allow;
  for (const auto& [re, method] : patterns)
    if (std::regex_match(path, re)) allow += (allow.empty() ? "" : ", ") + method + (method == "GET" ? ", HEAD" : "");
  return allow;
}

void HttpApi::install(httplib::Server& http) {
  for (const auto& r : routes()) {
    auto h = route(r.access, r.handler);
    if (std::string(r.method) == "GET") http.Get(r.pattern, h);
    else if (std::string(r.method) == "POST") http.Post(r.pattern, h);
    else http.Delete(r.pattern, h);
  }

  // Runs once the headers are read and before httplib reads any body: a write without the token, or a
  // chunked body (which httplib reads whole, past set_payload_max_length), is refused unread.
  http.set_pre_routing_handler([this](const httplib::Request& req, httplib::Response& res) {
    try {
      if (req.method != "GET" && req.method != "HEAD") {
        // A known path with another method: 405 on the headers alone (httplib would first want a body).
        const std::string allow = allowed_methods(req.path);
        if (!allow.empty() && (", " + allow + ",").find(", " + req.method + ",") == std::string::npos)
          throw method_not_allowed(req, allow);
      }
      if (req.method != "GET" && req.method != "HEAD" && req.method != "OPTIONS") check_token(req);
      if (req.get_header_value("Transfer-Encoding").find("chunked") != std::string::npos)
        throw HttpError(411, problem::kLengthRequired, "Length required",
                        "send the body with a Content-Length (at most " + std::to_string(config_.max_body_bytes) +
                            " bytes); chunked request bodies are not accepted");
      return httplib::Server::HandlerResponse::Unhandled;
    } catch (...) {
      ignore_range(req);
      write_problem(res, to_http_error(std::current_exception()), req.path);
      res.set_header("Connection", "close");  // the unread body must not be taken for the next request
      metrics_.request(res.status, 0.0);
      return httplib::Server::HandlerResponse::Handled;
    }
  });

  // What the router or the HTTP layer refused before any handler (unknown path, oversize body, bad request).
  http.set_error_handler([this](const httplib::Request& req, httplib::Response& res) {
    ignore_range(req);
    if (!res.body.empty()) return;
    const std::string allow = res.status == 404 ? allowed_methods(req.path) : std::string();
    HttpError e = res.status == 413
                      ? HttpError(413, problem::kPayloadTooLarge, "Payload too large",
                                  "the request body exceeds this server's limit of " +
                                      std::to_string(config_.max_body_bytes) + " bytes")
                  : !allow.empty() ? method_not_allowed(req, allow)
                  : res.status == 404 ? HttpError(404, problem::kNotFound, "Not found", "no resource at " + req.path)
                                      : HttpError(res.status, problem::kInternal, "HTTP " + std::to_string(res.status),
                                                  "the request could not be handled");
    write_problem(res, e, req.path);
    metrics_.request(res.status, 0.0);
  });
  http.set_exception_handler([](const httplib::Request& req, httplib::Response& res, std::exception_ptr ep) {
    ignore_range(req);
    write_problem(res, to_http_error(ep), req.path);
  });
}

HttpApi::Reply HttpApi::landing(const httplib::Request&) {
  return json_reply(200, {{"title", "millkin: dry-milling breakage kinetics"},
                          {"description", "PBM, DEM-impact and effectiveness-factor studies as jobs"},
                          {"links", {link("/openapi.yaml", "service-desc", "application/yaml"),
                                     link("/conformance", "http://www.opengis.net/def/rel/ogc/1.0/conformance", "application/json"),
                                     link("/processes", "http://www.opengis.net/def/rel/ogc/1.0/processes", "application/json"),
                                     link("/jobs", "http://www.opengis.net/def/rel/ogc/1.0/job-list", "application/json")}}});
}

// The OGC API - Processes Part 1 classes this server implements (asynchronous execution only).
HttpApi::Reply HttpApi::conformance(const httplib::Request&) {
  const std::string base = "http://www.opengis.net/spec/ogcapi-processes-1/1.0/conf/";
  return json_reply(200, {{"conformsTo",
                           {base + "core", base + "ogc-process-description", base + "json", base + "oas30",
                            base + "job-list", base + "dismiss"}}});
}

HttpApi::Reply HttpApi::health(const httplib::Request&) {
  const auto counts = store_.count_by_status();  // proves the store answers
  long total = 0;
  for (const auto& [s, n] : counts) total += n;
  return json_reply(200, {{"status", "ok"},
                          {"engineVersion", kEngineVersion},
                          {"workers", executor_.workers()},
                          {"queued", executor_.queued()},
                          {"running", executor_.running()},
                          {"queueLimit", executor_.capacity()},
                          {"jobs", total}});
}

HttpApi::Reply HttpApi::metrics(const httplib::Request&) {
  QueueGauges g{store_.count_by_status(), executor_.queued(), executor_.running(), executor_.capacity(),
                executor_.workers()};
  Reply r;
  r.body = metrics_.render(g);
  r.content_type = "text/plain; version=0.0.4; charset=utf-8";
  return r;
}

HttpApi::Reply HttpApi::openapi(const httplib::Request&) {
  const auto file = config_.api_dir / "openapi.yaml";
  std::ifstream in(file);
  if (!in) throw HttpError(404, problem::kNotFound, "Not found", "this server was started without its OpenAPI document");
  Reply r;
  r.body.assign(std::istreambuf_iterator<char>(in), {});
  r.content_type = "application/yaml";
  return r;
}

HttpApi::Reply HttpApi::list_processes(const httplib::Request&) {
  nlohmann::json list = nlohmann::json::array();
  for (const auto& p : registry_) list.push_back(process_summary(p));
  return json_reply(200, {{"processes", list}, {"links", {link("/processes", "self", "application/json")}}});
}

const ProcessInfo& HttpApi::process_or_404(const std::string& id) const {
  for (const auto& p : registry_)
    if (p.id == id) return p;
  throw HttpError(404, problem::kNoSuchProcess, "No such process", "there is no process '" + id + "'");
}

HttpApi::Reply HttpApi::describe_process(const httplib::Request& req) {
  const ProcessInfo& p = process_or_404(req.matches[1]);
  nlohmann::json body = process_summary(p);
  const auto it = schemas_.find(p.id);
  body["inputs"] = it == schemas_.end() ? nlohmann::json::object() : it->second.document();
  body["outputs"] = {{"summary", {{"title", "JSON summary"}, {"schema", {{"type", "object"}}}}},
                     {"arrays", {{"title", "named arrays"}, {"schema", {{"type", "string"}, {"contentMediaType", "application/x-hdf5"}}}}}};
  return json_reply(200, body);
}

namespace {

// Where the engine refuses a field the schema refused too, its reason says more ("is server configuration"
// rather than "unknown field"); which fields are refused is still the schema's decision.
bool under(const std::string& pointer, const std::string& prefix) {
  return pointer == prefix || pointer.rfind(prefix + "/", 0) == 0;
}

// The schema's errors made as clear as the engine's. A failed oneOf (an Austin or a tabulated breakage
// rate, say) gives one error per branch tried plus a summary; the engine's reader knows the branch the spec
// chose (its "form"), so where the engine names errors inside a failed oneOf they replace all of the
// schema's there. Elsewhere the engine's reason replaces the schema's at the same pointer. Repeats go.
void clarify_with_engine(const ProcessInfo& process, const nlohmann::json& spec, std::vector<FieldError>& errors) {
  std::vector<FieldError> engine;
  try {
    process.validate(spec);
  } catch (const ValidationError& e) {
    engine = e.errors();
  } catch (const std::exception&) {
    // An ill-typed spec may trip the engine's reader: the schema's reasons stand.
  }
  std::vector<std::string> failed_one_of;
  for (const auto& e : errors)
    if (e.reason.rfind("Failed to validate against any child schemas allowed by oneOf", 0) == 0)
      failed_one_of.push_back(e.pointer);
  std::vector<FieldError> out;
  for (const auto& p : failed_one_of) {
    bool engine_knows = false;
    for (const auto& e : engine) engine_knows |= under(e.pointer, p);
    if (!engine_knows) continue;
    std::erase_if(errors, [&](const FieldError& e) { return under(e.pointer, p); });
    for (const auto& e : engine)
      if (under(e.pointer, p)) out.push_back(e);
  }
  for (auto schema_error : errors) {
    for (const auto& e : engine)
      if (e.pointer == schema_error.pointer) {
        schema_error.reason = e.reason;
        break;
      }
    out.push_back(schema_error);
  }
  errors.clear();
  for (auto& e : out) {
    const bool repeat = std::any_of(errors.begin(), errors.end(), [&](const FieldError& x) {
      return x.pointer == e.pointer && x.reason == e.reason;
    });
    if (!repeat) errors.push_back(std::move(e));
  }
}

}  // namespace

nlohmann::json HttpApi::validate_spec(const ProcessInfo& process, const nlohmann::json& submitted) const {
  if (const auto it = schemas_.find(process.id); it != schemas_.end()) {
    auto errors = it->second.validate(submitted);
    if (!errors.empty()) {  // the engine only runs well-typed specs
      // The engine does not know bed.from_job (the server resolves it): it must not call it an unknown field.
      nlohmann::json for_engine = submitted;
      if (for_engine.is_object() && for_engine.contains("bed") && for_engine["bed"].is_object()) for_engine["bed"].erase("from_job");
      clarify_with_engine(process, for_engine, errors);
      throw ValidationError(std::move(errors));
    }
  }
  // The engine, and the limits, see the bed an earlier job settled as inline particles.
  nlohmann::json spec;
  try {
    spec = resolve_bed_from_job(process.id, submitted, store_, config_.data_dir);
  } catch (const BedNotAvailable& e) {
    throw HttpError(422, problem::kInvalidInput, "Bed not available", "the bed named by /bed/from_job cannot be used",
                    e.errors());
  }
  FieldErrors limits;
  check_resource_limits(config_.limits, process.id, spec, limits);
  limits.throw_if_any();
  process.validate(spec);
  return spec;
}

JobRecord HttpApi::enqueue(const ProcessInfo& process, const nlohmann::json& spec, bool allow_reuse,
                           const std::string& idempotency_key) {
  JobRecord j;
  j.id = new_job_id();
  j.process = process.id;
  j.spec = spec.dump();  // nlohmann orders object keys, so this text is canonical
  j.engine_version = kEngineVersion;
  j.input_hash = "fnv1a64:" + fnv1a64_hex(process.id + "\n" + j.spec + "\n" + j.engine_version);
  j.created = j.updated = now_rfc3339();

  if (allow_reuse) {
    if (auto prior = store_.find_reusable(j.input_hash, j.spec, j.engine_version);
        prior && prior->result_path && std::filesystem::exists(config_.data_dir / *prior->result_path)) {
      j.status = status::kSuccessful;
      j.progress = 100;
      j.message = "reused the stored results of job " + prior->id + " (identical spec and engine version)";
      j.started = j.finished = j.created;
      j.summary = prior->summary;
      j.arrays = prior->arrays;
      // The job gets its own name for the same file (a hard link): dismissing either leaves the other's.
      const std::string own = ResultStorage::relative_path(j.id);
      j.result_path = storage_.link(*prior->result_path, own) ? own : *prior->result_path;
      j.result_checksum = prior->result_checksum;
      j.reused_from = prior->id;
      store_.insert(j, idempotency_key);
      metrics_.job_reused();
      return j;
    }
  }
  if (const std::string full = storage_.full_reason(); !full.empty())
    throw HttpError(507, problem::kStorageFull, "Result storage full", full);
  if (!executor_.try_reserve()) {
    metrics_.queue_rejected();
    throw HttpError(503, problem::kQueueFull, "Queue full",
                    "the queue holds its limit of " + std::to_string(executor_.capacity()) +
                        " waiting jobs; retry later",
                    {}, {{"Retry-After", std::to_string(config_.retry_after_s)}});
  }
  j.status = status::kAccepted;
  j.message = "queued";
  try {
    store_.insert(j, idempotency_key);
  } catch (...) {
    executor_.release_reservation();
    throw;
  }
  executor_.submit(j.id);
  metrics_.job_submitted();
  return j;
}

// The spec a POST carries: media type, nesting depth, JSON, and the OGC {"inputs": ...} wrapper taken off.
nlohmann::json HttpApi::read_spec_body(const httplib::Request& req) {
  if (req.has_header("Content-Type")) {
    const std::string type = req.get_header_value("Content-Type");
    // The media type exactly, parameters allowed ("application/json; charset=utf-8"), nothing else.
    const std::string media = type.substr(0, type.find(';'));
    if (media.substr(0, media.find_last_not_of(' ') + 1) != "application/json")
      throw HttpError(415, problem::kUnsupportedMediaType, "Unsupported media type",
                      "the body must be application/json, got '" + type + "'");
  }
  if (json_depth(req.body) > kMaxJsonDepth)
    throw HttpError(400, problem::kMalformedJson, "Malformed JSON",
                    "the body nests deeper than " + std::to_string(kMaxJsonDepth) + " levels");
  nlohmann::json spec;
  try {
    spec = nlohmann::json::parse(req.body);
  } catch (const nlohmann::json::out_of_range& e) {  // a number beyond a double (1e999): not a parse_error
    throw HttpError(400, problem::kMalformedJson, "Malformed JSON", std::string("the body is not JSON this server can read: ") + e.what());
  }
  // The OGC execute request wraps the inputs: {"inputs": {...spec...}} is taken as the spec itself (no
  // process's spec has a top-level "inputs"). "outputs" and "response" may come with it; the answer is
  // always an asynchronous job.
  if (spec.is_object() && spec.contains("inputs")) {
    for (const auto& [k, v] : spec.items())
      if (k != "inputs" && k != "outputs" && k != "response")
        throw HttpError(400, problem::kInvalidInput, "Invalid input",
                        "an execute request with \"inputs\" may also have only \"outputs\" and \"response\"; got \"" + k + "\"",
                        {{"/" + k, "not allowed beside /inputs"}});
    if (spec.contains("response") && spec["response"] != "document")
      throw HttpError(400, problem::kInvalidInput, "Invalid input", "only \"response\": \"document\" is offered",
                      {{"/response", "must be \"document\""}});
    spec = nlohmann::json(spec["inputs"]);
  }
  return spec;
}

// Validate-only: the same checks as an execution, then the process's cost model; nothing is stored.
HttpApi::Reply HttpApi::estimate(const httplib::Request& req) {
  const ProcessInfo& process = process_or_404(req.matches[1]);
  const nlohmann::json spec = validate_spec(process, read_spec_body(req));
  nlohmann::json out = {{"processID", process.id}, {"valid", true}};
  out["estimate"] = process.estimate ? process.estimate(spec) : nlohmann::json(nullptr);
  if (!process.estimate) out["note"] = "the spec is valid; this process has no cost model";
  return json_reply(200, out);
}

HttpApi::Reply HttpApi::execute(const httplib::Request& req) {
  const ProcessInfo& process = process_or_404(req.matches[1]);
  const nlohmann::json spec = read_spec_body(req);
  const bool allow_reuse = query(req, "reuse").value_or("true") != "false";

  const std::string key = req.get_header_value("Idempotency-Key");
  if (key.size() > 255)
    throw HttpError(400, problem::kInvalidParameter, "Invalid Idempotency-Key", "the Idempotency-Key may have at most 255 characters");
  if (!key.empty()) {
    const std::string body_hash = fnv1a64_hex(process.id + "\n" + spec.dump());
    const KeyClaim claim = store_.claim_key(key, body_hash);
    if (claim.outcome == KeyOutcome::kDifferentBody)
      throw HttpError(422, problem::kIdempotencyKeyReused, "Idempotency-Key reused",
                      "this Idempotency-Key was used with a different request body");
    if (claim.outcome == KeyOutcome::kInProgress)
      throw HttpError(409, problem::kIdempotencyInProgress, "Request in progress",
                      "the first request with this Idempotency-Key is still being processed; retry");
    if (claim.outcome == KeyOutcome::kReplay) {
      const JobRecord j = job_or_404(claim.job_id);
      Reply r = json_reply(201, job_json(j));
      r.headers = {{"Location", "/jobs/" + j.id}, {"Idempotent-Replayed", "true"}};
      return r;
    }
  }
  JobRecord j;
  try {
    validate_spec(process, spec);
    j = enqueue(process, spec, allow_reuse, key);
  } catch (...) {
    if (!key.empty()) store_.release_key(key);  // a refused request does not use up its key
    throw;
  }
  if (config_.after_job_stored) config_.after_job_stored(j.id);
  Reply r = json_reply(201, job_json(j));
  r.headers = {{"Location", "/jobs/" + j.id}};
  return r;
}

HttpApi::Reply HttpApi::list_jobs(const httplib::Request& req) {
  JobFilter f;
  f.status = query(req, "status");
  f.process = query(req, "process");
  if (!f.process) f.process = query(req, "processID");  // the OGC name of the same filter
  if (f.status && !status::is_known(*f.status))
    throw HttpError(400, problem::kInvalidParameter, "Invalid query parameter",
                    "status must be one of accepted, running, successful, failed, dismissed; got '" + *f.status + "'",
                    {{"/query/status", "must be one of accepted, running, successful, failed, dismissed"}});
  const int limit = static_cast<int>(integer_param(req, "limit", 100, 1, kMaxPageSize));
  f.after_seq = integer_param(req, "after", 0, 0, std::numeric_limits<long long>::max());
  f.limit = limit + 1;  // one more tells whether a next page exists
  auto rows = store_.list(f);
  const bool more = static_cast<int>(rows.size()) > limit;
  if (more) rows.resize(static_cast<std::size_t>(limit));
  nlohmann::json jobs = nlohmann::json::array();
  for (const auto& j : rows) jobs.push_back(job_json(j));

  auto href = [&](std::int64_t after) {
    std::string h = "/jobs?limit=" + std::to_string(limit);
    if (f.status) h += "&status=" + *f.status;
    if (f.process) h += "&process=" + httplib::detail::encode_query_param(*f.process);
    if (after > 0) h += "&after=" + std::to_string(after);
    return h;
  };
  nlohmann::json links = nlohmann::json::array({link(href(f.after_seq), "self", "application/json")});
  if (more) links.push_back(link(href(rows.back().seq), "next", "application/json"));
  return json_reply(200, {{"jobs", jobs}, {"links", links}});
}

JobRecord HttpApi::job_or_404(const std::string& id) {
  auto j = store_.get(id);
  if (!j) throw HttpError(404, problem::kNoSuchJob, "No such job", "there is no job '" + id + "'");
  return *j;
}

HttpApi::Reply HttpApi::job_status(const httplib::Request& req) { return json_reply(200, job_json(job_or_404(req.matches[1]))); }

JobRecord HttpApi::finished_job_or_problem(const std::string& id) {
  JobRecord j = job_or_404(id);
  if (j.status == status::kAccepted || j.status == status::kRunning)
    throw HttpError(404, problem::kResultNotReady, "Result not ready",
                    "job " + id + " is " + j.status + " (" + std::to_string(j.progress) + "%); results come when it is successful");
  if (j.status == status::kFailed)
    throw HttpError(404, problem::kJobFailed, "Job failed", "job " + id + " failed: " + j.message);
  if (j.status == status::kDismissed)
    throw HttpError(404, problem::kNoSuchJob, "Job dismissed", "job " + id + " was dismissed: " + j.message);
  return j;
}

HttpApi::Reply HttpApi::job_results(const httplib::Request& req) {
  const JobRecord j = finished_job_or_problem(req.matches[1]);
  const std::string format = query(req, "f").value_or("json");
  if (format != "json" && format != "text")
    throw HttpError(400, problem::kInvalidParameter, "Invalid query parameter", "f must be json or text, got '" + format + "'",
                    {{"/query/f", "must be json or text"}});
  if (format == "text") {  // the process's own readable table, as millkin-run prints it
    Reply r;
    r.body = process_or_404(j.process).text_report(ProcessResult{nlohmann::json::parse(j.summary.value_or("{}")), {}});
    r.content_type = "text/plain; charset=utf-8";
    return r;
  }
  nlohmann::json body = {{"jobID", j.id},
                         {"processID", j.process},
                         {"engineVersion", j.engine_version},
                         {"inputHash", j.input_hash},
                         {"summary", nlohmann::json::parse(j.summary.value_or("{}"))},
                         {"arrays", nlohmann::json::parse(j.arrays.value_or("[]"))},
                         {"resultChecksum", j.result_checksum.value_or("")},
                         {"links", {link("/jobs/" + j.id + "/results.h5", "enclosure", "application/x-hdf5", "result arrays"),
                                    link("/jobs/" + j.id, "up", "application/json")}}};
  return json_reply(200, body);
}

HttpApi::Reply HttpApi::job_result_file(const httplib::Request& req) {
  const JobRecord j = finished_job_or_problem(req.matches[1]);
  // The stored path is trusted only once it resolves inside the data directory's results folder.
  const auto root = std::filesystem::weakly_canonical(config_.data_dir / "results");
  const auto file = std::filesystem::weakly_canonical(config_.data_dir / j.result_path.value_or(""));
  const auto rel = file.lexically_relative(root);
  if (!j.result_path || rel.empty() || *rel.begin() == ".." || rel.is_absolute())
    throw HttpError(500, problem::kResultMissing, "Result file refused", "the stored result path is outside the data directory");
  if (!std::filesystem::is_regular_file(file))
    throw HttpError(500, problem::kResultMissing, "Result file missing", "the result file of job " + j.id + " is gone from the data directory");
  Reply r;
  r.file = file;
  r.content_type = "application/x-hdf5";
  r.headers = {{"Content-Disposition", "attachment; filename=\"" + j.id + ".h5\""},
               {"Millkin-Checksum", j.result_checksum.value_or("")}};
  return r;
}

HttpApi::Reply HttpApi::dismiss_job(const httplib::Request& req) {
  const std::string id = req.matches[1];
  const auto was = store_.dismiss(id);
  if (!was) throw HttpError(404, problem::kNoSuchJob, "No such job", "there is no job '" + id + "'");
  if (*was == status::kAccepted || *was == status::kRunning) executor_.cancel(id);
  const JobRecord j = job_or_404(id);
  // A finished job's file goes with it, unless an older reused job still serves it under the same name.
  if ((*was == status::kSuccessful || *was == status::kFailed) && j.result_path &&
      !store_.result_path_in_use(*j.result_path, id))
    storage_.remove(*j.result_path);
  return json_reply(200, job_json(j));
}

}  // namespace millkin::server
