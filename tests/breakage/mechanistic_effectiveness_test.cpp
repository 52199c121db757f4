#include "breakage/mechanistic_effectiveness.hpp"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "breakage/impact_breakage_rate.hpp"
#include "synthetic_impact.hpp"

namespace millkin::breakage {
namespace {

using dem::ContactKind;

// Synthetic replicate: a bed of two classes, each particle stressed by random ball and particle contacts.
dem::ImpactRecord random_impact(std::mt19937_64& rng, int n_coarse, int n_fine) {
  auto r = testing::bed_of({2e-3, 1e-3}, {n_coarse, n_fine});
  const int n = n_coarse + n_fine;
  std::uniform_int_distribution<int> pick(0, n - 1);
  std::exponential_distribution<double> energy(1.0 / 60.0);
  for (int c = 0; c < 3 * n; ++c) {
    const int a = pick(rng);
    int b = pick(rng);
    if (b == a) b = (a + 1) % n;
    if (c % 3 == 0) r.events.push_back(testing::event_with_energy(r, ContactKind::BallParticle, a, -1, energy(rng)));
    else r.events.push_back(testing::event_with_energy(r, ContactKind::ParticleParticle, a, b, energy(rng)));
  }
  return r;
}

ClassRateStats replicates(const BreakageModel& model, int n_coarse, int n_fine, int reps, unsigned seed) {
  std::mt19937_64 rng(seed);
  ClassRateStats stats(2);
  for (int k = 0; k < reps; ++k) stats.add(k, impact_breakage(random_impact(rng, n_coarse, n_fine), model).k);
  return stats;
}

BreakageModel model_with(double f_mat) {
  BreakageModel m;
  m.material.f_mat = f_mat;
  m.material.x_w_min = 0.02;
  return m;
}

// The reference against itself: F = 1 exactly, by construction (labelled so: a check of the arithmetic, not of
// physics); the second half compares independent replicates, which can fail.
TEST(MechanisticEffectiveness, MonoBedAgainstItselfGivesOne) {
  const auto mono = replicates(model_with(2.0), 30, 0, 8, 7);
  const auto f = mechanistic_effectiveness(mono.per_class(), mono.estimates(), {true, false});
  EXPECT_DOUBLE_EQ(f[0].mean, 1.0);
  EXPECT_TRUE(std::isnan(f[1].mean));  // class absent from the bed
  // Independent replicates of the same mono bed: F consistent with 1 within 3 standard errors.
  const auto again = replicates(model_with(2.0), 30, 0, 8, 8);
  const auto g = mechanistic_effectiveness(again.per_class(), mono.estimates(), {true, false});
  EXPECT_NE(g[0].mean, 1.0);
  EXPECT_LT(std::fabs(g[0].mean - 1.0), 3.0 * g[0].se);
}

// Impacts on one packing share its arrangement: the SE is that of the packing means. Two packings whose k
// differ by a lot, each hit many times with a tiny spread: the naive SE over impacts would be small, the
// cluster SE is |a − b| / 2 (the SE of the mean of two values a, b is |a − b| / 2).
TEST(ClassRateStats, TheSeIsOverPackingMeansNotImpacts) {
  ClassRateStats stats(1);
  RunningStats naive;
  for (int k = 0; k < 50; ++k) {
    const double wobble = 1e-3 * ((k % 5) - 2);
    stats.add(7, {1.0 + wobble});
    stats.add(3, {3.0 + wobble});  // interleaved, labels in any order
    naive.add(1.0 + wobble), naive.add(3.0 + wobble);
  }
  EXPECT_EQ(stats.impacts(), 100u);
  EXPECT_EQ(stats.packings(), 2u);
  const Estimate e = stats.estimates()[0];
  EXPECT_NEAR(e.mean, 2.0, 1e-12);
  EXPECT_NEAR(e.se, 1.0, 1e-12);
  EXPECT_LT(naive.standard_error(), 0.11);  // what the old per-impact SE said: ten times too sure
  // Each packing's own mean, in label order whatever the order of arrival.
  const auto means = stats.packing_means();
  ASSERT_EQ(means.size(), 2u);
  EXPECT_EQ(means[0].packing, 3u);
  EXPECT_EQ(means[0].impacts, 50u);
  EXPECT_NEAR(means[0].k[0], 3.0, 1e-12);
  EXPECT_EQ(means[1].packing, 7u);
  EXPECT_NEAR(means[1].k[0], 1.0, 1e-12);
}

// Equal-sized packings: the mean of packing means is the mean of all impacts.
TEST(ClassRateStats, EqualPackingsKeepThePlainMean) {
  ClassRateStats stats(2);
  RunningStats plain;
  for (int k = 0; k < 12; ++k) {
    const double v = 0.5 + 0.1 * k * k;
    stats.add(k / 3, {v, 2.0 * v});
    plain.add(v);
  }
  EXPECT_EQ(stats.packings(), 4u);
  EXPECT_NEAR(stats.per_class()[0].mean(), plain.mean(), 1e-12);
  EXPECT_NEAR(stats.per_class()[1].mean(), 2.0 * plain.mean(), 1e-12);
  EXPECT_THROW(stats.add(0, {1.0}), std::invalid_argument);
}

// Rate form: k ∝ f_Mat, so F does not depend on it (the same packings, different strength).
TEST(MechanisticEffectiveness, RateFormFDoesNotDependOnFMat) {
  std::vector<Estimate> f_by_fmat[2];
  const double f_mats[2] = {0.5, 7.0};
  for (int m = 0; m < 2; ++m) {
    const auto model = model_with(f_mats[m]);
    const auto mono_c = replicates(model, 40, 0, 6, 1);
    const auto mono_f = replicates(model, 0, 80, 6, 2);
    const std::vector<Estimate> ref = {mono_c.estimates()[0], mono_f.estimates()[1]};
    const auto bed = replicates(model, 20, 40, 6, 3);
    f_by_fmat[m] = mechanistic_effectiveness(bed.per_class(), ref, {true, true});
  }
  for (int i = 0; i < 2; ++i) {
    EXPECT_NEAR(f_by_fmat[0][i].mean, f_by_fmat[1][i].mean, 1e-12 * f_by_fmat[0][i].mean);
    EXPECT_NEAR(f_by_fmat[0][i].se, f_by_fmat[1][i].se, 1e-10 * f_by_fmat[0][i].se);
  }
  // The probability form saturates, so there F does depend on f_Mat: the test above can tell.
  auto p0 = model_with(0.5), p1 = model_with(7.0);
  p0.form = p1.form = RateForm::Probability;
  const auto r0 = mechanistic_effectiveness(replicates(p0, 20, 40, 6, 3).per_class(),
                                            replicates(p0, 40, 0, 6, 1).estimates(), {true, false});
  const auto r1 = mechanistic_effectiveness(replicates(p1, 20, 40, 6, 3).per_class(),
                                            replicates(p1, 40, 0, 6, 1).estimates(), {true, false});
  EXPECT_GT(std::fabs(r0[0].mean - r1[0].mean), 1e-6);
}

TEST(ReplicateStatistics, WelfordMatchesTwoPass) {
  const std::vector<double> x = {1e6 + 1.0, 1e6 + 2.0, 1e6 + 4.0, 1e6 + 7.0};
  RunningStats s;
  for (double v : x) s.add(v);
  double mean = 0.0;
  for (double v : x) mean += v;
  mean /= x.size();
  double ss = 0.0;
  for (double v : x) ss += (v - mean) * (v - mean);
  EXPECT_DOUBLE_EQ(s.mean(), mean);
  EXPECT_NEAR(s.variance(), ss / 3.0, 1e-9);
  EXPECT_NEAR(s.standard_error(), std::sqrt(ss / 3.0 / 4.0), 1e-9);
  RunningStats one;
  one.add(3.0);
  EXPECT_TRUE(std::isinf(one.standard_error()));
}

TEST(ReplicateStatistics, RatioPropagatesRelativeErrorsInQuadrature) {
  const Estimate a{2.0, 0.06}, b{4.0, 0.16};  // 3% and 4% relative
  const Estimate r = ratio(a, b);
  EXPECT_DOUBLE_EQ(r.mean, 0.5);
  EXPECT_NEAR(r.se, 0.5 * 0.05, 1e-15);
  // Against a Monte Carlo of the ratio of two independent normals (small errors: delta method holds).
  std::mt19937_64 rng(11);
  std::normal_distribution<double> na(a.mean, a.se), nb(b.mean, b.se);
  RunningStats mc;
  for (int k = 0; k < 200000; ++k) mc.add(na(rng) / nb(rng));
  EXPECT_NEAR(std::sqrt(mc.variance()), r.se, 0.02 * r.se);
}

}  // namespace
}  // namespace millkin::breakage
