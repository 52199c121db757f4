// Issue 11, finding 9: protocol details. 405 with Allow for a known path asked with another method,
// /conformance, the OGC processID filter, the OGC {"inputs": ...} execute body beside the raw spec, and
// --read-token. The real server in-process, with the test processes.
#include <gtest/gtest.h>

#include "harness.hpp"

namespace millkin::server::testing {
namespace {

using nlohmann::json;

const json kEcho = {{"values", {1, 2, 3}}, {"scale", 2.0}};

TEST(Protocol, AKnownPathAskedWithAnotherMethodIs405WithAllow) {
  TempDir dir;
  InProcessServer server(test_config(dir.path()));
  auto c = server.client();
  const std::string id = post_job(c, "echo", kEcho).at("jobID");
  struct Case {
    httplib::Result r;
    std::string allow;
  };
  std::vector<Case> cases;
  cases.push_back({c.Put(("/jobs/" + id).c_str(), "{}", "application/json"), "GET, HEAD, DELETE"});
  cases.push_back({c.Post("/jobs", "{}", "application/json"), "GET, HEAD"});
  cases.push_back({c.Get("/processes/echo/execution"), "POST"});
  cases.push_back({c.Delete("/processes/echo"), "GET, HEAD"});
  for (const auto& k : cases) {
    ASSERT_TRUE(k.r);
    EXPECT_EQ(k.r->status, 405) << k.r->body;
    EXPECT_EQ(k.r->get_header_value("Allow"), k.allow);
    EXPECT_EQ(k.r->get_header_value("Content-Type"), "application/problem+json");
    EXPECT_EQ(json::parse(k.r->body).at("status"), 405);
  }
  EXPECT_EQ(c.Put("/nowhere", "{}", "application/json")->status, 404);  // an unknown path stays 404
  // Without a body too (httplib alone answers such a PUT or PATCH 400), and before the token is asked for.
  const std::string raw = raw_http(server.port(), "PATCH /jobs/" + id + " HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n");
  EXPECT_EQ(raw.rfind("HTTP/1.1 405", 0), 0u) << raw;
  EXPECT_NE(raw.find("Allow: GET, HEAD, DELETE"), std::string::npos) << raw;
}

TEST(Protocol, ConformanceIsListedAndLinkedFromTheLanding) {
  TempDir dir;
  InProcessServer server(test_config(dir.path()));
  auto c = server.client();
  const json conf = body_of(c.Get("/conformance"));
  const auto& classes = conf.at("conformsTo");
  const std::string base = "http://www.opengis.net/spec/ogcapi-processes-1/1.0/conf/";
  for (const char* k : {"core", "json", "job-list", "dismiss"})
    EXPECT_NE(std::find(classes.begin(), classes.end(), base + k), classes.end()) << k;
  bool linked = false;
  const json landing = body_of(c.Get("/"));
  for (const auto& l : landing.at("links")) linked |= l.at("href") == "/conformance";
  EXPECT_TRUE(linked);
}

TEST(Protocol, JobsFilterByTheOgcProcessIdParameter) {
  TempDir dir;
  InProcessServer server(test_config(dir.path()));
  auto c = server.client();
  post_job(c, "echo", kEcho);
  post_job(c, "steps", {{"steps", 1}});
  const json echo = body_of(c.Get("/jobs?processID=echo")).at("jobs");
  ASSERT_EQ(echo.size(), 1u);
  EXPECT_EQ(echo[0].at("processID"), "echo");
  EXPECT_EQ(body_of(c.Get("/jobs")).at("jobs").size(), 2u);
}

TEST(Protocol, AnOgcExecuteBodyWithInputsRunsTheSameSpec) {
  TempDir dir;
  InProcessServer server(test_config(dir.path()));
  auto c = server.client();
  const json raw = post_job(c, "echo", kEcho);
  const json wrapped = post_job(c, "echo", {{"inputs", kEcho}, {"response", "document"}});
  EXPECT_EQ(wrapped.at("inputHash"), raw.at("inputHash"));  // the same spec, so the same job input
  auto bad = c.Post("/processes/echo/execution", json{{"inputs", kEcho}, {"mode", "sync"}}.dump(), "application/json");
  ASSERT_EQ(bad->status, 400) << bad->body;
  EXPECT_EQ(json::parse(bad->body).at("errors")[0].at("pointer"), "/mode");
  // Inside the wrapper the spec is validated as usual, its pointers relative to the spec.
  auto invalid = c.Post("/processes/echo/execution", json{{"inputs", {{"values", {3, 1}}}}}.dump(), "application/json");
  ASSERT_EQ(invalid->status, 400) << invalid->body;
  EXPECT_EQ(json::parse(invalid->body).at("errors")[0].at("pointer"), "/values/1");
}

TEST(Protocol, AReadTokenGuardsReadsAndTheWriteTokenStillReads) {
  TempDir dir;
  auto cfg = test_config(dir.path());
  cfg.token = "write-secret";
  cfg.read_token = "read-secret";
  InProcessServer server(cfg);
  auto c = server.client();
  EXPECT_EQ(c.Get("/health")->status, 200);  // public, for load balancers
  EXPECT_EQ(c.Get("/jobs")->status, 401);
  EXPECT_EQ(c.Get("/processes")->status, 401);
  const httplib::Headers reader = {{"Authorization", "Bearer read-secret"}};
  const httplib::Headers writer = {{"Authorization", "Bearer write-secret"}};
  EXPECT_EQ(c.Get("/jobs", reader)->status, 200);
  EXPECT_EQ(c.Get("/jobs", writer)->status, 200);
  EXPECT_EQ(c.Post("/processes/echo/execution", reader, kEcho.dump(), "application/json")->status, 401);
  EXPECT_EQ(c.Post("/processes/echo/execution", writer, kEcho.dump(), "application/json")->status, 201);
}

}  // namespace
}  // namespace millkin::server::testing
