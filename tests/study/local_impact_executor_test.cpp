#include "study/local_impact_executor.hpp"

#include <atomic>
#include <chrono>
#include <stdexcept>
#include <string>
#include <tuple>
#include <thread>

#include <gtest/gtest.h>

namespace millkin::study {
namespace {

// A runner whose k-th task finishes after a delay that *decreases* with k, so with several workers
// the tasks complete in roughly reverse order; the record carries k so the order can be checked.
dem::ImpactRecord slow_first(const nlohmann::json& scene, const JobContext&) {
  const int k = scene.at("k").get<int>();
  std::this_thread::sleep_for(std::chrono::milliseconds(2 * (8 - k % 8)));
  if (scene.value("fail", false)) throw std::runtime_error("task " + std::to_string(k) + " failed");
  dem::ImpactRecord r;
  r.ball_impact_speed = k;
  return r;
}

std::vector<ImpactTask> tasks(int n) {
  std::vector<ImpactTask> t;
  for (int k = 0; k < n; ++k) t.push_back({std::to_string(k), {{"k", k}, {"bed", {{"seed", k}}}}});  // a packing each
  return t;
}

TEST(LocalImpactExecutor, ReturnsRecordsInTaskOrderWhateverTheWorkerCount) {
  for (std::size_t workers : {1u, 2u, 5u}) {
    LocalImpactExecutor exec(slow_first, workers);
    EXPECT_EQ(exec.parallelism(), workers);
    const auto records = exec.run(tasks(16), JobContext());
    ASSERT_EQ(records.size(), 16u);
    for (int k = 0; k < 16; ++k) EXPECT_EQ(records[k].ball_impact_speed, k) << "workers " << workers;
  }
}

// Every record leaves the executor as soon as its task is done: a task never starts while more records are
// simulated-but-not-handed-over than there are workers (an executor that gathered the round's records first
// has all 16 waiting when the last starts), and each is handed over once, with its own index.
TEST(LocalImpactExecutor, HandsEachRecordOverAsSoonAsItIsFinished) {
  for (std::size_t workers : {1u, 2u, 5u}) {
    std::atomic<int> started{0}, taken{0}, most_waiting{0};
    auto runner = [&](const nlohmann::json& scene, const JobContext& ctx) {
      const int waiting = ++started - taken;  // this one included
      for (int seen = most_waiting; waiting > seen && !most_waiting.compare_exchange_weak(seen, waiting);) {
      }
      return slow_first(scene, ctx);
    };
    LocalImpactExecutor exec(runner, workers);
    std::vector<int> times_taken(16, 0);
    exec.run_each(tasks(16), [&](std::size_t k, dem::ImpactRecord&& r) {
      EXPECT_EQ(r.ball_impact_speed, double(k));
      ++times_taken[k];  // one slot per task: the sink's contract, so no lock
      ++taken;
    }, JobContext());
    EXPECT_EQ(times_taken, std::vector<int>(16, 1)) << "workers " << workers;
    EXPECT_LE(most_waiting.load(), int(workers)) << "workers " << workers;
  }
}

TEST(LocalImpactExecutor, OrdersTheFirstImpactOfEveryPackingBeforeAnySecond) {
  // Tasks a0 a1 a2 on packing A, b0 b1 on packing B, c0 on C (same bed section and classes = same packing).
  std::vector<ImpactTask> t;
  for (const auto& [id, seed, klass] : std::vector<std::tuple<std::string, int, int>>{
           {"a0", 1, 0}, {"a1", 1, 0}, {"a2", 1, 0}, {"b0", 2, 0}, {"b1", 2, 0}, {"c0", 1, 1}})
    t.push_back({id, {{"bed", {{"seed", seed}}}, {"classes", {klass}}}});
  const auto schedule = packing_schedule(t);
  std::vector<std::string> ids;
  for (std::size_t k : schedule.order) ids.push_back(t[k].id);
  EXPECT_EQ(ids, (std::vector<std::string>{"a0", "b0", "c0", "a1", "b1", "a2"}));
  EXPECT_EQ(schedule.packings, 3u);
}

TEST(LocalImpactExecutor, RunsTasksOfASinglePackingInOneWorker) {
  // Four impacts on one packing: a second worker would only wait for the settle, so one runs them all.
  std::atomic<int> running{0}, most{0};
  auto runner = [&](const nlohmann::json& scene, const JobContext& ctx) {
    const int now = ++running;
    for (int seen = most; now > seen && !most.compare_exchange_weak(seen, now);) {
    }
    auto r = slow_first(scene, ctx);
    --running;
    return r;
  };
  auto t = tasks(4);
  for (auto& task : t) task.scene["bed"] = {{"seed", 7}};
  LocalImpactExecutor exec(runner, 2);
  const auto records = exec.run(t, JobContext());
  for (int k = 0; k < 4; ++k) EXPECT_EQ(records[k].ball_impact_speed, k);
  EXPECT_EQ(most.load(), 1);
}

TEST(LocalImpactExecutor, RethrowsTheFirstFailureInTaskOrderAfterAllTasksRan) {
  auto t = tasks(6);
  t[4].scene["fail"] = true;
  t[2].scene["fail"] = true;
  LocalImpactExecutor exec(slow_first, 3);
  try {
    exec.run(t, JobContext());
    FAIL() << "expected the failure to surface";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "task 2 failed");
  }
}

TEST(LocalImpactExecutor, ReportsProgressAndHonoursCancel) {
  std::vector<double> seen;
  std::atomic<bool> cancel{false};
  JobContext ctx([&](double f, std::string_view) { seen.push_back(f); }, &cancel);
  LocalImpactExecutor exec(slow_first, 1);
  exec.run(tasks(4), ctx);
  ASSERT_FALSE(seen.empty());
  EXPECT_DOUBLE_EQ(seen.back(), 1.0);
  cancel = true;
  EXPECT_THROW(exec.run(tasks(4), ctx), Cancelled);
}

}  // namespace
}  // namespace millkin::study
