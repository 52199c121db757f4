// SIGKILL the real server binary while a job runs, start it again on the same data directory: every
// accepted job is run again or marked failed with its reason, none is dropped.
#include <gtest/gtest.h>

#include "harness.hpp"

namespace millkin::server::testing {
namespace {

using nlohmann::json;

std::vector<std::string> server_args(const TempDir& dir, int max_attempts) {
  return {"--port", "0", "--data-dir", dir.path().string(), "--schema-dir", MILLKIN_TEST_SCHEMA_DIR,
          "--api-dir", MILLKIN_API_DIR, "--workers", "1", "--max-attempts", std::to_string(max_attempts)};
}

TEST(CrashRecovery, KilledMidJobRunsItAndTheQueuedOnesAgain) {
  TempDir dir;
  std::string running_id, queued_id;
  {
    ChildServer first(server_args(dir, 2));
    auto c = first.client();
    running_id = post_job(c, "steps", {{"steps", 40}, {"step_ms", 10}}).at("jobID");
    queued_id = post_job(c, "echo", {{"values", {1, 2}}}).at("jobID");
    wait_job(c, running_id, [](const json& j) { return j.at("status") == "running" && j.at("progress") >= 10; });
    first.kill_now();
  }
  ChildServer second(server_args(dir, 2));
  auto c = second.client();
  const json rerun = wait_job(c, running_id, is_finished);
  EXPECT_EQ(rerun.at("status"), "successful") << rerun.dump();
  EXPECT_EQ(rerun.at("attempts"), 2);
  const json queued = wait_job(c, queued_id, is_finished);
  EXPECT_EQ(queued.at("status"), "successful");
  EXPECT_EQ(queued.at("attempts"), 1);
  EXPECT_EQ(body_of(c.Get(("/jobs/" + running_id + "/results").c_str())).at("summary").at("steps_done"), 40);
}

// Killed after the job is stored and before the client hears back: the client retries with its key and
// must get the same job, not a second one (the key used to be bound in a second transaction, and a
// restart freed a claimed-but-unbound key).
TEST(CrashRecovery, KilledBeforeAnsweringARetryWithTheSameKeyGetsTheSameJob) {
  TempDir dir;
  const std::string body = R"({"values": [1, 2, 3]})";
  const httplib::Headers key = {{"Idempotency-Key", "retry-after-crash"}};
  {
    setenv("MILLKIN_TEST_KILL_AFTER_STORE", "1", 1);
    ChildServer first(server_args(dir, 2));
    unsetenv("MILLKIN_TEST_KILL_AFTER_STORE");
    auto c = first.client();
    const auto r = c.Post("/processes/echo/execution", key, body, "application/json");
    EXPECT_FALSE(r && r->status == 201) << "the server was to die before answering";
  }
  ChildServer second(server_args(dir, 2));
  auto c = second.client();
  const json before = body_of(c.Get("/jobs"));
  ASSERT_EQ(before.at("jobs").size(), 1u) << "the job was stored before the crash";
  const auto retry = c.Post("/processes/echo/execution", key, body, "application/json");
  ASSERT_TRUE(retry);
  ASSERT_EQ(retry->status, 201) << retry->body;
  EXPECT_EQ(retry->get_header_value("Idempotent-Replayed"), "true");
  EXPECT_EQ(json::parse(retry->body).at("jobID"), before.at("jobs").at(0).at("jobID"));
  EXPECT_EQ(body_of(c.Get("/jobs")).at("jobs").size(), 1u) << "a second job was made for a retried key";
}

TEST(CrashRecovery, OutOfAttemptsTheJobFailsWithTheReason) {
  TempDir dir;
  std::string id;
  {
    ChildServer first(server_args(dir, 1));
    auto c = first.client();
    id = post_job(c, "steps", {{"steps", 1000}, {"step_ms", 10}}).at("jobID");
    wait_job(c, id, [](const json& j) { return j.at("status") == "running"; });
    first.kill_now();
  }
  ChildServer second(server_args(dir, 1));
  auto c = second.client();
  const json j = body_of(c.Get(("/jobs/" + id).c_str()));
  EXPECT_EQ(j.at("status"), "failed");
  EXPECT_EQ(j.at("message"),
            "the server stopped while this job was running, 1 attempt(s) of 1 used; not retried");
  EXPECT_TRUE(j.contains("finished"));
}

TEST(CrashRecovery, GracefulStopRequeuesTheRunningJob) {
  TempDir dir;
  std::string id;
  {
    ChildServer first(server_args(dir, 1));
    auto c = first.client();
    id = post_job(c, "steps", {{"steps", 1000}, {"step_ms", 10}}).at("jobID");
    wait_job(c, id, [](const json& j) { return j.at("status") == "running"; });
  }  // SIGTERM: the engine is cancelled at a safe point and the job goes back to the queue
  ChildServer second(server_args(dir, 1));
  auto c = second.client();
  const json j = wait_job(c, id, [](const json& j) { return j.at("status") == "running"; });
  EXPECT_EQ(j.at("attempts"), 2);
  c.Delete(("/jobs/" + id).c_str());
}

}  // namespace
}  // namespace millkin::server::testing
