#include "breakage/stopping_rule.hpp"

#include <cmath>
#include <limits>
#include <random>

#include <gtest/gtest.h>

namespace millkin::breakage {
namespace {

// Draw replicates of a noisy F until the rule says stop; return the statistics at that point.
struct ReplicateRun {
  RunningStats stats;
  StopReason reason = StopReason::NotYet;
};
ReplicateRun run_until(const StoppingRule& rule, double mean, double sigma, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> draw(mean, sigma);
  ReplicateRun run;
  while (run.reason == StopReason::NotYet) {
    run.stats.add(draw(rng));
    run.reason = rule.check(run.stats.estimate(), run.stats.count(), run.stats.count());  // one impact per packing
  }
  return run;
}

TEST(StoppingRule, StopsAtTheFirstReplicateWhoseRelativeSeMeetsTheTarget) {
  StoppingRule rule;
  rule.target_se_relative = 0.02;
  rule.min_replicates = 3;
  rule.max_replicates = 10000;
  const ReplicateRun run = run_until(rule, 0.8, 0.1, 42);
  ASSERT_EQ(run.reason, StopReason::TargetReached);
  EXPECT_LE(run.stats.standard_error(), 0.02 * std::fabs(run.stats.mean()));
  // About (sigma / (target mean))² = 39 replicates; and not one more than needed: replay one short.
  EXPECT_GT(run.stats.count(), 15u);
  EXPECT_LT(run.stats.count(), 120u);
  std::mt19937_64 rng(42);
  std::normal_distribution<double> draw(0.8, 0.1);
  RunningStats shorter;
  for (std::size_t k = 0; k + 1 < run.stats.count(); ++k) shorter.add(draw(rng));
  EXPECT_EQ(rule.check(shorter.estimate(), shorter.count(), shorter.count()), StopReason::NotYet);
}

TEST(StoppingRule, AbsoluteTargetAndMaxCount) {
  StoppingRule rule;
  rule.target_se_relative = 0.0;
  rule.target_se_absolute = 0.01;
  rule.max_replicates = 10000;
  const ReplicateRun run = run_until(rule, 1.2, 0.05, 5);
  ASSERT_EQ(run.reason, StopReason::TargetReached);
  EXPECT_LE(run.stats.standard_error(), 0.01);

  rule.target_se_absolute = 1e-6;  // unreachable within 7 replicates
  rule.max_replicates = 7;
  const ReplicateRun capped = run_until(rule, 1.2, 0.05, 5);
  EXPECT_EQ(capped.reason, StopReason::MaxReplicates);
  EXPECT_EQ(capped.stats.count(), 7u);
}

TEST(StoppingRule, NeverStopsBeforeMinimumEvenWithoutSpread) {
  StoppingRule rule;
  rule.min_replicates = 5;
  EXPECT_EQ(rule.check({1.0, 0.0}, 4, 4), StopReason::NotYet);
  EXPECT_EQ(rule.check({1.0, 0.0}, 5, 5), StopReason::TargetReached);
  EXPECT_EQ(rule.check({1.0, std::numeric_limits<double>::infinity()}, 5, 5), StopReason::NotYet);
}

// Impacts on one packing are not independent: whatever their number, fewer than 4 packings never stop.
TEST(StoppingRule, NeverStopsBeforeFourPackings) {
  StoppingRule rule;
  rule.min_replicates = 2;
  EXPECT_EQ(StoppingRule::kMinPackings, 4u);
  EXPECT_EQ(rule.check({1.0, 0.001}, 12, 3), StopReason::NotYet);
  EXPECT_EQ(rule.check({1.0, 0.001}, 12, 4), StopReason::TargetReached);
  rule.max_replicates = 12;
  EXPECT_EQ(rule.check({1.0, 0.001}, 12, 3), StopReason::MaxReplicates);
}

TEST(StoppingRule, ReferenceTargetIsTighterByRootTwo) {
  StoppingRule rule;
  rule.target_se_relative = 0.05;
  EXPECT_NEAR(rule.for_reference().target_se_relative, 0.05 / std::sqrt(2.0), 1e-15);
}

}  // namespace
}  // namespace millkin::breakage
