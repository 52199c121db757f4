#include <gtest/gtest.h>

#include "harness.hpp"
#include "server/clock.hpp"
#include "server/job_store.hpp"

namespace millkin::server::testing {
namespace {

TEST(JobStore, StateChangesOnlyFromTheExpectedState) {
  TempDir dir;
  JobStore s(dir.path() / "jobs.sqlite");
  s.insert(accepted_job("a"));
  EXPECT_TRUE(s.start("a"));
  EXPECT_FALSE(s.start("a"));  // already running
  s.set_progress("a", 40, "half");
  EXPECT_EQ(s.get("a")->progress, 40);
  EXPECT_TRUE(s.finish_successful("a", "{}", "[]", "results/a.h5", "fnv1a64:0"));
  EXPECT_FALSE(s.finish_failed("a", "late"));  // a finished job keeps its end state
  const auto a = s.get("a");
  EXPECT_EQ(a->status, "successful");
  EXPECT_EQ(a->progress, 100);
  EXPECT_EQ(a->attempts, 1);
  EXPECT_FALSE(s.get("nope"));
}

TEST(JobStore, DismissCancelsOrDismissesByState) {
  TempDir dir;
  JobStore s(dir.path() / "jobs.sqlite");
  s.insert(accepted_job("q"));
  s.insert(accepted_job("r"));
  ASSERT_TRUE(s.start("r"));
  EXPECT_EQ(s.dismiss("q"), std::optional<std::string>("accepted"));
  EXPECT_FALSE(s.start("q"));  // a worker finds it dismissed and skips it
  EXPECT_EQ(s.dismiss("r"), std::optional<std::string>("running"));
  EXPECT_FALSE(s.get("r")->finished);  // set once the engine stops
  EXPECT_FALSE(s.finish_successful("r", "{}", "[]", "x", "y"));
  s.finish_cancelled("r");
  EXPECT_TRUE(s.get("r")->finished);
  EXPECT_EQ(s.dismiss("r"), std::optional<std::string>("dismissed"));
  EXPECT_FALSE(s.dismiss("none"));
}

TEST(JobStore, RecoveryRequeuesRunningJobsUntilTheirAttemptsAreUsed) {
  TempDir dir;
  {
    JobStore s(dir.path() / "jobs.sqlite");
    for (const char* id : {"r1", "r2", "q"}) s.insert(accepted_job(id));
    ASSERT_TRUE(s.start("r1"));
    ASSERT_TRUE(s.start("r2"));
    s.requeue("r2", "x");
    ASSERT_TRUE(s.start("r2"));  // r2 has had two starts
    EXPECT_EQ(s.claim_key("k", "h").outcome, KeyOutcome::kClaimed);  // never bound: the "crash" came first
  }
  JobStore s(dir.path() / "jobs.sqlite");
  const RecoveryReport r = s.recover(2);
  EXPECT_EQ(r.requeued, std::vector<std::string>{"r1"});
  EXPECT_EQ(r.failed, std::vector<std::string>{"r2"});
  EXPECT_EQ(r.queued, (std::vector<std::string>{"r1", "q"}));
  EXPECT_EQ(s.get("r2")->status, "failed");
  EXPECT_NE(s.get("r2")->message.find("2 attempt(s) of 2"), std::string::npos);
  EXPECT_EQ(s.claim_key("k", "h").outcome, KeyOutcome::kClaimed);  // the stale claim was freed
}

TEST(JobStore, IdempotencyKeys) {
  TempDir dir;
  JobStore s(dir.path() / "jobs.sqlite");
  EXPECT_EQ(s.claim_key("k", "h1").outcome, KeyOutcome::kClaimed);
  EXPECT_EQ(s.claim_key("k", "h1").outcome, KeyOutcome::kInProgress);
  EXPECT_EQ(s.claim_key("k", "h2").outcome, KeyOutcome::kDifferentBody);
  s.insert(accepted_job("job-1"), "k");  // the job and its key in one transaction
  const KeyClaim replay = s.claim_key("k", "h1");
  EXPECT_EQ(replay.outcome, KeyOutcome::kReplay);
  EXPECT_EQ(replay.job_id, "job-1");
  EXPECT_EQ(s.claim_key("free", "h").outcome, KeyOutcome::kClaimed);
  s.release_key("free");
  EXPECT_EQ(s.claim_key("free", "other").outcome, KeyOutcome::kClaimed);
}

TEST(JobStore, ListFiltersAndPagesInInsertionOrder) {
  TempDir dir;
  JobStore s(dir.path() / "jobs.sqlite");
  for (const char* id : {"j0", "j1", "j2", "j3", "j4"}) s.insert(accepted_job(id, "{}", id[1] % 2 ? "steps" : "echo"));
  const auto echo = s.list({std::nullopt, "echo", 0, 10});
  ASSERT_EQ(echo.size(), 3u);
  EXPECT_EQ(echo[1].id, "j2");
  const auto page2 = s.list({std::nullopt, std::nullopt, echo[0].seq, 2});
  ASSERT_EQ(page2.size(), 2u);
  EXPECT_EQ(page2[0].id, "j1");
  EXPECT_EQ(s.count_by_status().at("accepted"), 5);
}

}  // namespace
}  // namespace millkin::server::testing
