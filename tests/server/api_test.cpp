// The real server, in-process on a loopback port, driven over HTTP with the test processes.
#include <gtest/gtest.h>
#include <hdf5.h>

#include <fstream>
#include <thread>

#include "common/version.hpp"
#include "harness.hpp"
#include "server/checksum.hpp"
#include "server/sqlite_db.hpp"

namespace millkin::server::testing {
namespace {

using nlohmann::json;

class Api : public ::testing::Test {
 protected:
  TempDir dir;
  std::unique_ptr<InProcessServer> server;
  void start(ServerConfig c) { server = std::make_unique<InProcessServer>(std::move(c)); }
  void start() { start(test_config(dir.path())); }
  json problem_of(const httplib::Result& r, int status) {
    EXPECT_TRUE(r);
    EXPECT_EQ(r->status, status) << r->body;
    EXPECT_EQ(r->get_header_value("Content-Type"), "application/problem+json");
    json p = json::parse(r->body);
    EXPECT_EQ(p.at("status"), status);
    EXPECT_TRUE(p.at("type").is_string());
    EXPECT_TRUE(p.at("title").is_string());
    EXPECT_TRUE(p.at("detail").is_string());
    return p;
  }
};

TEST_F(Api, ListsAndDescribesProcessesWithTheirSchema) {
  start();
  auto c = server->client();
  const json list = body_of(c.Get("/processes"));
  std::vector<std::string> ids;
  for (const auto& p : list.at("processes")) ids.push_back(p.at("id"));
  EXPECT_EQ(ids, (std::vector<std::string>{"echo", "steps", "bad-shape", "gate"}));
  const json echo = body_of(c.Get("/processes/echo"));
  EXPECT_EQ(echo.at("inputs").at("required"), json::array({"values"}));
  problem_of(c.Get("/processes/nope"), 404);
}

TEST_F(Api, RunsAJobToItsResultsAndHdf5File) {
  start();
  auto c = server->client();
  auto r = c.Post("/processes/echo/execution", R"({"values": [1, 2, 4], "scale": 0.5})", "application/json");
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 201) << r->body;
  const json accepted = json::parse(r->body);
  const std::string id = accepted.at("jobID");
  EXPECT_EQ(r->get_header_value("Location"), "/jobs/" + id);
  EXPECT_EQ(accepted.at("status"), "accepted");  // queued by the handler, never run in it
  EXPECT_EQ(accepted.at("engineVersion"), kEngineVersion);
  EXPECT_EQ(accepted.at("inputHash").get<std::string>().rfind("fnv1a64:", 0), 0u);

  const json done = wait_job(c, id, is_finished);
  ASSERT_EQ(done.at("status"), "successful") << done.dump();
  EXPECT_EQ(done.at("progress"), 100);
  EXPECT_TRUE(done.contains("started") && done.contains("finished"));

  const json results = body_of(c.Get(("/jobs/" + id + "/results").c_str()));
  EXPECT_EQ(results.at("summary").at("scaled"), json::array({0.5, 1.0, 2.0}));
  EXPECT_DOUBLE_EQ(results.at("summary").at("sum").get<double>(), 3.5);
  EXPECT_EQ(results.at("arrays").at(1).at("shape"), json::array({3, 2}));

  auto text = c.Get(("/jobs/" + id + "/results?f=text").c_str());
  ASSERT_EQ(text->status, 200);
  EXPECT_EQ(text->body, json::parse(text->body).dump(2) + "\n");  // the echo process's report is its summary
  EXPECT_EQ(json::parse(text->body).at("sum"), 3.5);
  problem_of(c.Get(("/jobs/" + id + "/results?f=xml").c_str()), 400);

  auto h5 = c.Get(("/jobs/" + id + "/results.h5").c_str());
  ASSERT_TRUE(h5);
  ASSERT_EQ(h5->status, 200);
  EXPECT_EQ(h5->get_header_value("Content-Type"), "application/x-hdf5");
  EXPECT_EQ(h5->body.substr(1, 3), "HDF");  // HDF5 signature \x89HDF
  EXPECT_EQ("fnv1a64:" + fnv1a64_hex(h5->body), results.at("resultChecksum"));
  EXPECT_EQ(h5->get_header_value("Millkin-Checksum"), results.at("resultChecksum"));

  // The downloaded file holds the values.
  const auto copy = dir.path() / "download.h5";
  std::ofstream(copy, std::ios::binary) << h5->body;
  const hid_t f = H5Fopen(copy.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  const hid_t d = H5Dopen2(f, "/echo/scaled", H5P_DEFAULT);
  ASSERT_GE(d, 0);
  std::vector<double> values(3);
  ASSERT_GE(H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()), 0);
  EXPECT_EQ(values, (std::vector<double>{0.5, 1.0, 2.0}));
  H5Dclose(d);
  H5Fclose(f);
}

TEST_F(Api, IdenticalSpecReusesStoredResultsUnlessToldNotTo) {
  start();
  auto c = server->client();
  const int runs_before = echo_runs();
  const json first = post_job(c, "echo", {{"values", {3, 5}}, {"scale", 2}});
  wait_job(c, first.at("jobID"), is_finished);
  // Same spec, keys in another order: the canonical form is the same.
  auto r = c.Post("/processes/echo/execution", R"({"scale": 2, "values": [3, 5]})", "application/json");
  ASSERT_EQ(r->status, 201);
  const json second = json::parse(r->body);
  EXPECT_EQ(second.at("status"), "successful");
  EXPECT_EQ(second.at("reusedFrom"), first.at("jobID"));
  EXPECT_EQ(second.at("inputHash"), first.at("inputHash"));
  EXPECT_EQ(echo_runs() - runs_before, 1);
  EXPECT_EQ(body_of(c.Get(("/jobs/" + second.at("jobID").get<std::string>() + "/results").c_str())).at("summary").at("sum"), 16);

  r = c.Post("/processes/echo/execution?reuse=false", R"({"scale": 2, "values": [3, 5]})", "application/json");
  const json third = json::parse(r->body);
  EXPECT_EQ(third.at("status"), "accepted");
  wait_job(c, third.at("jobID"), is_finished);
  EXPECT_EQ(echo_runs() - runs_before, 2);
}

TEST_F(Api, ResultsBeforeTheEndAnswerResultNotReady) {
  start();
  auto c = server->client();
  const json job = post_job(c, "steps", {{"steps", 200}, {"step_ms", 10}});
  const std::string id = job.at("jobID");
  const json p = problem_of(c.Get(("/jobs/" + id + "/results").c_str()), 404);
  EXPECT_EQ(p.at("type"), "http://www.opengis.net/def/exceptions/ogcapi-processes-1/1.0/result-not-ready");
  problem_of(c.Get(("/jobs/" + id + "/results.h5").c_str()), 404);
  c.Delete(("/jobs/" + id).c_str());
}

TEST_F(Api, RunningJobReportsProgressAndStopsOnCancel) {
  start();
  auto c = server->client();
  const json job = post_job(c, "steps", {{"steps", 1000}, {"step_ms", 5}});
  const std::string id = job.at("jobID");
  const json mid = wait_job(c, id, [](const json& j) { return j.at("status") == "running" && j.at("progress") >= 1; });
  EXPECT_LT(mid.at("progress"), 100);
  EXPECT_NE(mid.at("message").get<std::string>().find("step"), std::string::npos);

  auto del = c.Delete(("/jobs/" + id).c_str());
  ASSERT_TRUE(del);
  ASSERT_EQ(del->status, 200) << del->body;
  EXPECT_EQ(json::parse(del->body).at("status"), "dismissed");
  const json end = wait_job(c, id, is_finished);
  EXPECT_EQ(end.at("status"), "dismissed");
  EXPECT_LT(end.at("progress"), 100);  // stopped by the engine's cancel check, long before its end
  EXPECT_EQ(end.at("message"), "cancelled while running");
  problem_of(c.Get(("/jobs/" + id + "/results").c_str()), 404);
}

TEST_F(Api, QueuedJobIsCancelledBeforeItStartsAndFinishedJobIsDismissed) {
  auto cfg = test_config(dir.path());
  cfg.workers = 1;
  start(cfg);
  auto c = server->client();
  const json blocker = post_job(c, "steps", {{"steps", 1000}, {"step_ms", 5}});
  wait_job(c, blocker.at("jobID"), [](const json& j) { return j.at("status") == "running"; });
  const json queued = post_job(c, "steps", {{"steps", 1}, {"label", "queued"}});
  const std::string qid = queued.at("jobID");
  const json cancelled = body_of(c.Delete(("/jobs/" + qid).c_str()));
  EXPECT_EQ(cancelled.at("status"), "dismissed");
  EXPECT_EQ(cancelled.at("message"), "cancelled before it started");
  c.Delete(("/jobs/" + blocker.at("jobID").get<std::string>()).c_str());
  wait_job(c, blocker.at("jobID"), is_finished);
  const json after = body_of(c.Get(("/jobs/" + qid).c_str()));
  EXPECT_EQ(after.at("status"), "dismissed");
  EXPECT_FALSE(after.contains("started"));  // never ran

  const json done = post_job(c, "echo", {{"values", {1}}, {"note", "dismiss me"}});
  wait_job(c, done.at("jobID"), is_finished);
  const json dismissed = body_of(c.Delete(("/jobs/" + done.at("jobID").get<std::string>()).c_str()));
  EXPECT_EQ(dismissed.at("status"), "dismissed");
  problem_of(c.Delete("/jobs/0123456789abcdef"), 404);
}

TEST_F(Api, EngineFailureAndBadArraysFailTheJobWithTheReason) {
  start();
  auto c = server->client();
  const json job = post_job(c, "steps", {{"steps", 5}, {"fail_at", 2}});
  const json end = wait_job(c, job.at("jobID"), is_finished);
  EXPECT_EQ(end.at("status"), "failed");
  EXPECT_EQ(end.at("message"), "engine error: deliberate failure at step 2");
  const json p = problem_of(c.Get(("/jobs/" + job.at("jobID").get<std::string>() + "/results").c_str()), 404);
  EXPECT_NE(p.at("detail").get<std::string>().find("deliberate failure"), std::string::npos);

  const json bad = post_job(c, "bad-shape", json::object());
  const json bad_end = wait_job(c, bad.at("jobID"), is_finished);
  EXPECT_EQ(bad_end.at("status"), "failed");
  EXPECT_NE(bad_end.at("message").get<std::string>().find("shape holds 6 values but the array has 3"), std::string::npos);
}

TEST_F(Api, JobTimeLimitStopsAndFailsAJob) {
  auto cfg = test_config(dir.path());
  cfg.job_timeout = std::chrono::seconds(1);
  start(cfg);
  auto c = server->client();
  const json job = post_job(c, "steps", {{"steps", 100000}, {"step_ms", 1}});
  const json end = wait_job(c, job.at("jobID"), is_finished);
  EXPECT_EQ(end.at("status"), "failed");
  EXPECT_EQ(end.at("message"), "stopped: exceeded the server's job time limit of 1 s");
}

TEST_F(Api, ListsJobsWithFiltersAndPagination) {
  start();
  auto c = server->client();
  std::vector<std::string> ids;
  for (int i = 0; i < 5; ++i) ids.push_back(post_job(c, "echo", {{"values", {i}}}).at("jobID"));
  const json failing = post_job(c, "steps", {{"steps", 1}, {"fail_at", 0}});
  for (const auto& id : ids) wait_job(c, id, is_finished);
  wait_job(c, failing.at("jobID"), is_finished);

  std::vector<std::string> seen;
  std::string next = "/jobs?limit=2&process=echo";
  int pages = 0;
  while (!next.empty()) {
    const json page = body_of(c.Get(next.c_str()));
    ++pages;
    EXPECT_LE(page.at("jobs").size(), 2u);
    for (const auto& j : page.at("jobs")) seen.push_back(j.at("jobID"));
    next.clear();
    for (const auto& l : page.at("links"))
      if (l.at("rel") == "next") next = l.at("href");
  }
  EXPECT_EQ(seen, ids);
  EXPECT_EQ(pages, 3);
  const json failed = body_of(c.Get("/jobs?status=failed"));
  ASSERT_EQ(failed.at("jobs").size(), 1u);
  EXPECT_EQ(failed.at("jobs").at(0).at("jobID"), failing.at("jobID"));
  problem_of(c.Get("/jobs?status=finished"), 400);
  problem_of(c.Get("/jobs?limit=0"), 400);
  problem_of(c.Get("/jobs?limit=abc"), 400);
}

TEST_F(Api, FullQueueAnswers503WithRetryAfter) {
  auto cfg = test_config(dir.path());
  cfg.workers = 1;
  cfg.queue_limit = 2;
  start(cfg);
  auto c = server->client();
  const json running = post_job(c, "steps", {{"steps", 1000}, {"step_ms", 5}});
  wait_job(c, running.at("jobID"), [](const json& j) { return j.at("status") == "running"; });
  const json q1 = post_job(c, "steps", {{"steps", 1}, {"label", "a"}});
  const json q2 = post_job(c, "steps", {{"steps", 1}, {"label", "b"}});
  auto r = c.Post("/processes/steps/execution", R"({"steps": 1, "label": "c"})", "application/json");
  const json p = problem_of(r, 503);
  EXPECT_EQ(r->get_header_value("Retry-After"), "5");
  EXPECT_EQ(p.at("type"), "urn:millkin:problem:queue-full");
  // Nothing was stored for the refused submission.
  EXPECT_EQ(body_of(c.Get("/jobs")).at("jobs").size(), 3u);
  c.Delete(("/jobs/" + running.at("jobID").get<std::string>()).c_str());
  wait_job(c, q2.at("jobID"), is_finished);
  EXPECT_EQ(body_of(c.Get(("/jobs/" + q1.at("jobID").get<std::string>()).c_str())).at("status"), "successful");
}

TEST_F(Api, IdempotencyKeyReplaysConflictsAndRefusesADifferentBody) {
  start();
  auto c = server->client();
  const httplib::Headers key = {{"Idempotency-Key", "k-1"}};
  auto a = c.Post("/processes/echo/execution", key, R"({"values": [7]})", "application/json");
  auto b = c.Post("/processes/echo/execution", key, R"({"values": [7]})", "application/json");
  ASSERT_EQ(a->status, 201);
  ASSERT_EQ(b->status, 201);
  EXPECT_EQ(json::parse(a->body).at("jobID"), json::parse(b->body).at("jobID"));
  EXPECT_EQ(b->get_header_value("Idempotent-Replayed"), "true");
  const json p = problem_of(c.Post("/processes/echo/execution", key, R"({"values": [8]})", "application/json"), 422);
  EXPECT_EQ(p.at("type"), "urn:millkin:problem:idempotency-key-reused");

  // A second request while the first with the same key is still inside its handler: 409.
  reset_gate();
  const httplib::Headers gate_key = {{"Idempotency-Key", "k-gate"}};
  int first_status = 0;
  std::thread t([&] {
    auto c1 = server->client();
    auto r = c1.Post("/processes/gate/execution", gate_key, R"({"n": 1})", "application/json");
    first_status = r ? r->status : -1;
  });
  ASSERT_TRUE(wait_gate_entered());
  auto c2 = server->client();
  problem_of(c2.Post("/processes/gate/execution", gate_key, R"({"n": 1})", "application/json"), 409);
  open_gate();
  t.join();
  EXPECT_EQ(first_status, 201);

  // A refused request does not use up its key.
  const httplib::Headers k3 = {{"Idempotency-Key", "k-3"}};
  problem_of(c.Post("/processes/echo/execution", k3, R"({"values": "x"})", "application/json"), 400);
  EXPECT_EQ(c.Post("/processes/echo/execution", k3, R"({"values": [1, 2]})", "application/json")->status, 201);
}

TEST_F(Api, BadInputNamesEachFieldByItsPointer) {
  auto cfg = test_config(dir.path());
  cfg.limits = {parse_resource_limit("steps:/steps=50")};
  start(cfg);
  auto c = server->client();
  auto post = [&](const std::string& process, const std::string& body) {
    return c.Post(("/processes/" + process + "/execution").c_str(), body, "application/json");
  };
  EXPECT_EQ(problem_of(post("echo", R"({"values": [1, 2)"), 400).at("type"), "urn:millkin:problem:malformed-json");

  const json p = problem_of(post("echo", R"({"values": [1, "two"], "scale": 11, "colour": "red"})"), 400);
  EXPECT_EQ(p.at("type"), "urn:millkin:problem:invalid-input");
  std::map<std::string, std::string> by_pointer;
  for (const auto& e : p.at("errors")) by_pointer[e.at("pointer")] = e.at("reason");
  EXPECT_TRUE(by_pointer.count("/values/1")) << p.dump();  // wrong type
  EXPECT_TRUE(by_pointer.count("/scale")) << p.dump();     // out of range
  EXPECT_TRUE(by_pointer.count("/colour")) << p.dump();    // unknown field
  EXPECT_NE(by_pointer["/colour"].find("unknown field"), std::string::npos);

  const json missing = problem_of(post("echo", "{}"), 400);
  EXPECT_EQ(missing.at("errors").size(), 1u);

  // The engine's own check (values ascend) runs once the schema passes.
  const json engine = problem_of(post("echo", R"({"values": [1, 3, 2]})"), 400);
  EXPECT_EQ(engine.at("errors").at(0).at("pointer"), "/values/2");

  const json limit = problem_of(post("steps", R"({"steps": 51})"), 400);
  EXPECT_EQ(limit.at("errors").at(0).at("pointer"), "/steps");
  EXPECT_EQ(limit.at("errors").at(0).at("reason"), "must be at most 50 on this server, got 51");

  EXPECT_EQ(problem_of(post("echo", std::string(200, '[') + std::string(200, ']')), 400).at("type"),
            "urn:millkin:problem:malformed-json");
  problem_of(c.Post("/processes/echo/execution", "values=1", "application/x-www-form-urlencoded"), 415);
  problem_of(post("nope", "{}"), 404);
  problem_of(c.Get("/no/such/route"), 404);
  EXPECT_EQ(body_of(c.Get("/jobs")).at("jobs").size(), 0u);  // none of these queued anything
}

TEST_F(Api, OversizeBodyAnswers413) {
  auto cfg = test_config(dir.path());
  cfg.max_body_bytes = 4096;
  start(cfg);
  auto c = server->client();
  std::string big = R"({"values": [)";
  for (int i = 0; i < 2000; ++i) big += std::to_string(i) + ",";
  big += "0]}";
  const json p = problem_of(c.Post("/processes/echo/execution", big, "application/json"), 413);
  EXPECT_EQ(p.at("type"), "urn:millkin:problem:payload-too-large");
}

TEST_F(Api, TokenGuardsPostAndDeleteButNotReads) {
  auto cfg = test_config(dir.path());
  cfg.token = "s3cret";
  start(cfg);
  auto c = server->client();
  auto r = c.Post("/processes/echo/execution", R"({"values": [1]})", "application/json");
  problem_of(r, 401);
  EXPECT_EQ(r->get_header_value("WWW-Authenticate"), "Bearer realm=\"millkin\"");
  c.set_bearer_token_auth("wrong");
  problem_of(c.Post("/processes/echo/execution", R"({"values": [1]})", "application/json"), 401);
  problem_of(c.Delete("/jobs/0123"), 401);
  c.set_bearer_token_auth("s3cret");
  const json job = post_job(c, "echo", {{"values", {1}}});
  auto anonymous = server->client();
  EXPECT_EQ(anonymous.Get(("/jobs/" + job.at("jobID").get<std::string>()).c_str())->status, 200);
  problem_of(anonymous.Delete(("/jobs/" + job.at("jobID").get<std::string>()).c_str()), 401);
}

TEST_F(Api, DownloadRefusesAStoredPathOutsideTheDataDirectory) {
  start();
  auto c = server->client();
  const json job = post_job(c, "echo", {{"values", {1}}});
  const std::string id = job.at("jobID");
  wait_job(c, id, is_finished);
  {
    Database db(dir.path() / "jobs.sqlite");
    db.prepare("UPDATE jobs SET result_path = '../jobs.sqlite' WHERE id = ?").bind(1, id).run();
  }
  const json p = problem_of(c.Get(("/jobs/" + id + "/results.h5").c_str()), 500);
  EXPECT_NE(p.at("detail").get<std::string>().find("outside the data directory"), std::string::npos);
  problem_of(c.Get("/jobs/..%2F..%2Fetc%2Fpasswd/results.h5"), 404);
}

TEST_F(Api, HealthMetricsAndOpenApiAreServed) {
  start();
  auto c = server->client();
  const json job = post_job(c, "echo", {{"values", {2}}});
  wait_job(c, job.at("jobID"), is_finished);
  const json h = body_of(c.Get("/health"));
  EXPECT_EQ(h.at("status"), "ok");
  EXPECT_EQ(h.at("jobs"), 1);
  // The runner counts a run's end just after it stores the job's final state, so a client that has seen
  // "successful" may read /metrics a moment before the counter moves (seen once under load): poll briefly.
  auto m = c.Get("/metrics");
  for (int k = 0; k < 100 && m && m->body.find("millkin_jobs_finished_total{state=\"successful\"} 1\n") == std::string::npos; ++k) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    m = c.Get("/metrics");
  }
  ASSERT_TRUE(m);
  ASSERT_EQ(m->status, 200);
  EXPECT_NE(m->body.find("millkin_jobs_submitted_total 1\n"), std::string::npos) << m->body;
  EXPECT_NE(m->body.find("millkin_jobs{status=\"successful\"} 1\n"), std::string::npos);
  EXPECT_NE(m->body.find("millkin_jobs_finished_total{state=\"successful\"} 1\n"), std::string::npos);
  auto o = c.Get("/openapi.yaml");
  ASSERT_EQ(o->status, 200);
  EXPECT_EQ(o->body.rfind("openapi: 3.0", 0), 0u);
}

TEST_F(Api, ConcurrentBurstOfSubmissionsIsAllAccountedFor) {
  auto cfg = test_config(dir.path());
  cfg.http_threads = 16;
  cfg.queue_limit = 1000;
  start(cfg);
  constexpr int kClients = 300;  // far more simultaneous connections than HTTP threads or httplib's backlog of 5
  std::vector<int> status(kClients, 0);
  std::vector<std::string> ids(kClients);
  std::atomic<int> ready{0};
  std::vector<std::thread> clients;
  for (int i = 0; i < kClients; ++i)
    clients.emplace_back([&, i] {
      httplib::Client c("127.0.0.1", server->port());
      c.set_read_timeout(30, 0);
      ++ready;
      while (ready < kClients) std::this_thread::yield();
      auto r = c.Post("/processes/echo/execution", json{{"values", {i}}}.dump(), "application/json");
      status[i] = r ? r->status : -1;
      if (r && r->status == 201) ids[i] = json::parse(r->body).at("jobID");
    });
  for (auto& t : clients) t.join();
  EXPECT_EQ(std::count(status.begin(), status.end(), 201), kClients) << "first status " << status[0];
  auto c = server->client();
  for (const auto& id : ids)
    if (!id.empty()) wait_job(c, id, is_finished);
  const json all = body_of(c.Get("/jobs?limit=1000&status=successful"));
  EXPECT_EQ(all.at("jobs").size(), static_cast<std::size_t>(kClients));
}

TEST_F(Api, SecondServerOnTheSameDataDirectoryOrPortIsRefused) {
  start();
  EXPECT_THROW(Server(test_config(dir.path()), test_processes()), std::runtime_error);
  TempDir other;
  auto cfg = test_config(other.path());
  cfg.port = server->port();
  Server second(cfg, test_processes());
  EXPECT_THROW(second.start(), std::runtime_error);  // no silent port sharing between two job stores
}

}  // namespace
}  // namespace millkin::server::testing
