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
