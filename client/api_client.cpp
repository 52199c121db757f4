#include "api_client.hpp"

#include <fstream>

namespace millkin::client {

namespace {

ExitCode code_for_status(int status) {
  switch (status) {
    case 400: case 413: case 415: case 422: return kInvalidInput;
    case 401: return kUnauthorized;
    case 404: case 410: return kNotFound;
    default: return kServerError;
  }
}

}  // namespace

ApiClient::ApiClient(std::string server_url, std::string token)
    : url_(std::move(server_url)), token_(std::move(token)), http_(url_) {
  http_.set_connection_timeout(5, 0);
  http_.set_read_timeout(60, 0);
  http_.set_write_timeout(60, 0);
}

httplib::Headers ApiClient::auth() const {
  if (token_.empty()) return {};
  return {{"Authorization", "Bearer " + token_}};
}

void ApiClient::fail(const httplib::Result& r, const std::string& what) const {
  if (!r)
    throw ClientError(kUnreachable, "cannot reach the millkin server at " + url_ + " (" + httplib::to_string(r.error()) +
                                        "); is millkin-server running there?");
  std::string msg = what + ": the server answered " + std::to_string(r->status);
  try {
    const auto p = nlohmann::json::parse(r->body);
    msg = what + ": " + p.value("title", "error") + ": " + p.value("detail", "");
    if (p.contains("errors"))
      for (const auto& e : p.at("errors"))
        msg += "\n  " + (e.value("pointer", "").empty() ? std::string("(spec)") : e.value("pointer", "")) + ": " +
               e.value("reason", "");
    if (r->status == 503 && r->has_header("Retry-After"))
      msg += " (retry in " + r->get_header_value("Retry-After") + " s)";
  } catch (const nlohmann::json::exception&) {
  }
  throw ClientError(code_for_status(r->status), msg);
}

nlohmann::json ApiClient::get_json(const std::string& path) {
  auto r = http_.Get(path.c_str());
  if (!r || r->status != 200) fail(r, "GET " + path);
  return nlohmann::json::parse(r->body);
}

std::string ApiClient::get_text(const std::string& path) {
  auto r = http_.Get(path.c_str());
  if (!r || r->status != 200) fail(r, "GET " + path);
  return r->body;
}

nlohmann::json ApiClient::submit(const std::string& process, const std::string& body, const std::string& key,
                                 bool allow_reuse) {
  httplib::Headers h = auth();
  if (!key.empty()) h.emplace("Idempotency-Key", key);
  const std::string path = "/processes/" + process + "/execution" + (allow_reuse ? "" : "?reuse=false");
  auto r = http_.Post(path.c_str(), h, body, "application/json");
  if (!r || r->status != 201) fail(r, "submit to " + process);
  return nlohmann::json::parse(r->body);
}

nlohmann::json ApiClient::estimate(const std::string& process, const std::string& body) {
  auto r = http_.Post(("/processes/" + process + "/estimate").c_str(), auth(), body, "application/json");
  if (!r || r->status != 200) fail(r, "estimate for " + process);
  return nlohmann::json::parse(r->body);
}

nlohmann::json ApiClient::cancel(const std::string& job_id) {
  auto r = http_.Delete(("/jobs/" + job_id).c_str(), auth());
  if (!r || r->status != 200) fail(r, "cancel " + job_id);
  return nlohmann::json::parse(r->body);
}

std::string ApiClient::download(const std::string& job_id, const std::string& out_path) {
  const std::string tmp = out_path + ".part";
  std::ofstream out(tmp, std::ios::binary);
  if (!out) throw ClientError(kLocalFile, "cannot write " + tmp);
  int status = 0;
  std::string error_body;
  auto r = http_.Get(
      ("/jobs/" + job_id + "/results.h5").c_str(),
      [&](const httplib::Response& res) {
        status = res.status;
        return true;
      },
      [&](const char* data, std::size_t n) {
        if (status == 200) out.write(data, static_cast<std::streamsize>(n));
        else error_body.append(data, n);
        return true;
      });
  out.close();
  if (!r || r->status != 200) {
    std::remove(tmp.c_str());
    if (r) r->body = error_body;
    fail(r, "download " + job_id);
  }
  if (!out) throw ClientError(kLocalFile, "cannot write " + tmp);
  if (std::rename(tmp.c_str(), out_path.c_str()) != 0) throw ClientError(kLocalFile, "cannot write " + out_path);
  return r->get_header_value("Millkin-Checksum");
}

}  // namespace millkin::client
