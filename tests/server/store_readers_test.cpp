// The job store's read-only connections: a read sees every write committed before it began, whichever
// thread wrote and whichever connection reads; cached statements are reset between uses.
#include <gtest/gtest.h>

#include <atomic>
#include <thread>
#include <vector>

#include "harness.hpp"
#include "server/clock.hpp"
#include "server/job_store.hpp"

namespace millkin::server::testing {
namespace {

// A writer thread submits jobs and moves one job's progress forward; after each write returns it
// publishes what it wrote. Reader threads, each read starting after they saw the publication, must find
// the job and at least the published progress (a reader left on an old snapshot would not).
TEST(JobStoreReaders, AReadSeesEveryWriteCommittedBeforeItFromAnyThread) {
  TempDir dir;
  JobStore s(dir.path() / "jobs.sqlite");
  s.insert(accepted_job("p"));
  ASSERT_TRUE(s.start("p"));
  constexpr int kJobs = 300;
  std::atomic<int> submitted{-1}, progress{0};
  std::atomic<bool> done{false};
  std::atomic<long> reads{0}, missing{0}, stale{0};
  auto reader = [&] {
    while (!done.load()) {
      const int n = submitted.load(), p = progress.load();
      if (n >= 0 && !s.get("j" + std::to_string(n))) ++missing;
      const auto pj = s.get("p");
      if (!pj || pj->progress < p) ++stale;
      ++reads;
    }
  };
  std::vector<std::thread> readers;
  for (int i = 0; i < 3; ++i) readers.emplace_back(reader);
  std::thread writer([&] {
    for (int i = 0; i < kJobs; ++i) {
      s.insert(accepted_job("j" + std::to_string(i)));
      submitted.store(i);
      const int percent = i * 100 / kJobs;  // never decreases, so a lower one read is an old snapshot
      s.set_progress("p", percent, "step " + std::to_string(i));
      progress.store(percent);
    }
    done.store(true);
  });
  writer.join();
  for (auto& t : readers) t.join();
  EXPECT_EQ(missing.load(), 0) << "of " << reads.load() << " reads";
  EXPECT_EQ(stale.load(), 0) << "of " << reads.load() << " reads";
  EXPECT_GT(reads.load(), kJobs / 10);  // the readers really ran alongside the writer
}

// Submit on one thread, then GET at once from another: the job is there with what was submitted.
TEST(JobStoreReaders, ASubmittedJobIsAtOnceVisibleToAnotherThread) {
  TempDir dir;
  JobStore s(dir.path() / "jobs.sqlite");
  for (int i = 0; i < 50; ++i) {
    const std::string id = "k" + std::to_string(i);
    s.insert(accepted_job(id));
    std::optional<JobRecord> seen;
    std::thread([&] { seen = s.get(id); }).join();
    ASSERT_TRUE(seen) << id;
    EXPECT_EQ(seen->status, "accepted");
    EXPECT_EQ(seen->input_hash, "h-" + id);
  }
}

// A cached statement is reset after each use: reads repeated on the same connections keep working,
// see deletions, and a failed read (no row) does not leave a stale one behind.
TEST(JobStoreReaders, RepeatedReadsFollowEveryChange) {
  TempDir dir;
  JobStore s(dir.path() / "jobs.sqlite");
  EXPECT_FALSE(s.get("a"));
  s.insert(accepted_job("a"));
  for (int i = 0; i < 20; ++i) {  // more reads than read connections
    ASSERT_TRUE(s.get("a"));
    EXPECT_EQ(s.get("a")->status, "accepted");
  }
  ASSERT_TRUE(s.start("a"));
  EXPECT_EQ(s.get("a")->status, "running");
  EXPECT_EQ(s.list({}).size(), 1u);
  EXPECT_EQ(s.count_by_status().at("running"), 1);
  EXPECT_EQ(s.dismiss("a"), std::optional<std::string>("running"));
  for (int i = 0; i < 8; ++i) EXPECT_EQ(s.get("a")->status, "dismissed");
  EXPECT_EQ(s.list({.status = "running", .process = std::nullopt}).size(), 0u);
}

// The same SQL used again inside its own use (a nested read on one connection) gets its own statement.
TEST(Database, NestedUseOfTheSameStatementIsIndependent) {
  TempDir dir;
  Database db(dir.path() / "t.sqlite");
  db.exec("CREATE TABLE t (x INTEGER); INSERT INTO t VALUES (1), (2), (3)");
  const std::string sql = "SELECT x FROM t WHERE x >= ? ORDER BY x";
  auto outer = db.prepare(sql);
  outer.bind(1, std::int64_t{1});
  std::vector<std::int64_t> pairs;
  while (outer.step()) {
    auto inner = db.prepare(sql);
    inner.bind(1, outer.integer(0));
    while (inner.step()) pairs.push_back(outer.integer(0) * 10 + inner.integer(0));
  }
  EXPECT_EQ(pairs, (std::vector<std::int64_t>{11, 12, 13, 22, 23, 33}));
  auto again = db.prepare(sql);  // the cached one, reset: starts from the first row
  again.bind(1, std::int64_t{2});
  ASSERT_TRUE(again.step());
  EXPECT_EQ(again.integer(0), 2);
}

}  // namespace
}  // namespace millkin::server::testing
