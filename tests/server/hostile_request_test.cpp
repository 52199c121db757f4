// Requests no client library would send: invalid UTF-8 in the path, query, headers and body. Each must
// get a 4xx problem+json whose text is valid UTF-8, and the server must keep answering (issue 11,
// finding 2: `GET /jobs/%FF` used to abort the process from inside httplib's handler).
#include <gtest/gtest.h>

#include "harness.hpp"

namespace millkin::server::testing {
namespace {

using nlohmann::json;

struct Hostile {
  const char* name;
  std::string request;
  int status;
};

std::string get(const std::string& target, const std::string& extra_headers = "") {
  return "GET " + target + " HTTP/1.1\r\nHost: 127.0.0.1\r\n" + extra_headers + "Connection: close\r\n\r\n";
}

std::string post(const std::string& target, const std::string& content_type, const std::string& body) {
  return "POST " + target + " HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: " + content_type +
         "\r\nContent-Length: " + std::to_string(body.size()) + "\r\nConnection: close\r\n\r\n" + body;
}

int status_of(const std::string& response) {
  if (response.rfind("HTTP/1.1 ", 0) != 0) return -1;
  return std::stoi(response.substr(9, 3));
}

std::string body_text(const std::string& response) {
  const auto at = response.find("\r\n\r\n");
  return at == std::string::npos ? "" : response.substr(at + 4);
}

TEST(HostileRequests, InvalidUtf8AnywhereGetsAProblemAndTheServerStaysUp) {
  TempDir dir;
  InProcessServer server(test_config(dir.path()));
  const std::vector<Hostile> cases = {
      {"job id %FF", get("/jobs/%FF"), 404},
      {"raw 0xFF in the job id", get("/jobs/\xFF"), 404},
      {"path %FF", get("/%FF"), 404},
      {"results of job %FF", get("/jobs/%FF/results"), 404},
      {"process %FF", post("/processes/%FF/execution", "application/json", "{}"), 404},
      {"status query %C3%28", get("/jobs?status=%C3%28"), 400},
      {"limit query %FF", get("/jobs?limit=%FF"), 400},
      {"0xFF inside a JSON string", post("/processes/echo/execution", "application/json", "{\"values\": \"\xFF\"}"), 400},
      {"0xFF in Content-Type", post("/processes/echo/execution", "application/\xFFjson", "{}"), 415},
      {"a look-alike media type", post("/processes/echo/execution", "application/jsonp-evil", "{\"values\": [1]}"), 415},
      {"0xFF in the Idempotency-Key", "POST /processes/echo/execution HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\n"
                                      "Idempotency-Key: \xFF\xFE\r\nContent-Length: 2\r\nConnection: close\r\n\r\n{}", 400},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.name);
    const std::string response = raw_http(server.port(), c.request);
    ASSERT_EQ(status_of(response), c.status) << response;
    EXPECT_NE(response.find("Content-Type: application/problem+json"), std::string::npos) << response;
    json problem;
    ASSERT_NO_THROW(problem = json::parse(body_text(response))) << response;  // parse() refuses invalid UTF-8
    EXPECT_EQ(problem.at("status"), c.status);
    // And the server is still there for the next client.
    ASSERT_EQ(status_of(raw_http(server.port(), get("/health"))), 200) << "after " << c.name;
  }
}

TEST(HostileRequests, JsonWithParametersIsStillJson) {
  TempDir dir;
  InProcessServer server(test_config(dir.path()));
  const std::string response = raw_http(
      server.port(), post("/processes/echo/execution", "application/json; charset=utf-8", "{\"values\": [1, 2]}"));
  EXPECT_EQ(status_of(response), 201) << response;
}

// A chunked body used to bypass --max-body-bytes and be read whole before the token check (512 MiB
// without a token: 655 MB of RSS, then 401). Now the token is checked and chunked bodies refused on the
// headers alone.
TEST(HostileRequests, ChunkedOrUnauthorisedBodiesAreRefusedUnread) {
  TempDir dir;
  auto cfg = test_config(dir.path());
  cfg.token = "s3cret";
  cfg.max_body_bytes = 4096;
  InProcessServer server(cfg);
  std::string chunks;
  for (int k = 0; k < 64; ++k) chunks += "4000\r\n" + std::string(0x4000, ' ') + "\r\n";  // 1 MiB of spaces
  chunks += "0\r\n\r\n";
  const auto chunked = [&](const std::string& auth) {
    return "POST /processes/echo/execution HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\n" + auth +
           "Transfer-Encoding: chunked\r\n\r\n" + chunks;
  };
  const std::string no_token = raw_http(server.port(), chunked(""));
  EXPECT_EQ(status_of(no_token), 401) << no_token.substr(0, 200);
  const std::string with_token = raw_http(server.port(), chunked("Authorization: Bearer s3cret\r\n"));
  EXPECT_EQ(status_of(with_token), 411) << with_token.substr(0, 200);
  EXPECT_NE(body_text(with_token).find("4096 bytes"), std::string::npos);
  // A plain oversize body without the token: 401 before its size matters; DELETE without it: 401 too.
  const std::string big = R"({"values": [)" + std::string(8000, ' ') + "1]}";
  EXPECT_EQ(status_of(raw_http(server.port(), post("/processes/echo/execution", "application/json", big))), 401);
  EXPECT_EQ(status_of(raw_http(server.port(), "DELETE /jobs/x HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n")), 401);
  EXPECT_EQ(status_of(raw_http(server.port(), get("/health"))), 200);
}

}  // namespace
}  // namespace millkin::server::testing
