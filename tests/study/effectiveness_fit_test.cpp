#include "study/effectiveness_fit.hpp"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "pbm/grid.hpp"
#include "study/pbm_comparison.hpp"

namespace millkin::study {
namespace {

const std::vector<double> kSizes = {2e-3, 1.4e-3, 1e-3};

BedSpec bed(BedFamily family, std::vector<double> m, std::string name) {
  BedSpec b;
  b.family = family;
  b.mass_fractions = std::move(m);
  b.name = std::move(name);
  return b;
}

// Synthetic F tables drawn from the power law with known (κ, ω) and noise of known standard error.
struct Synthetic {
  std::vector<BedSpec> beds;
  std::vector<BedResult> results;
};
Synthetic synthetic(double kappa, double omega, double noise, unsigned seed) {
  Synthetic s;
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> gauss(0.0, noise);
  for (double fines : {0.1, 0.2, 0.35, 0.5, 0.65, 0.8, 0.9})
    s.beds.push_back(bed(BedFamily::Binary, {1.0 - fines, 0.0, fines}, "b"));
  s.beds.push_back(bed(BedFamily::Ternary, {0.4, 0.3, 0.3}, "t"));
  s.beds.push_back(bed(BedFamily::Polydisperse, {0.2, 0.5, 0.3}, "p"));
  for (const auto& b : s.beds) {
    BedResult r(3);
    r.F.assign(3, breakage::Estimate{NAN, NAN});
    for (std::size_t i = 0; i < 3; ++i)
      if (b.mass_fractions[i] > 0.0) {
        const double truth = power_law_F(kSizes, b.mass_fractions, i, kappa, omega);
        // Binary data noisy, the mixtures exact: their prediction error is then the fit's error only.
        r.F[i] = {b.family == BedFamily::Binary ? truth + gauss(rng) : truth, noise};
      }
    s.results.push_back(std::move(r));
  }
  return s;
}

TEST(EffectivenessFit, RecoversKnownKappaOmegaFromSyntheticBinaryF) {
  const double kappa = 0.8, omega = 1.2, noise = 0.01;
  const Synthetic s = synthetic(kappa, omega, noise, 3);
  const auto obs = binary_observations(s.beds, s.results, true);
  ASSERT_EQ(obs.size(), 14u);  // 7 binary beds × 2 classes; mixtures are not fitted
  const auto fit = pbm::fit_power_law_effectiveness(kSizes, obs, {0.3, 0.5});
  ASSERT_TRUE(fit.converged) << fit.message;
  const auto& k = fit.parameter("kappa");
  const auto& w = fit.parameter("omega");
  EXPECT_NEAR(k.value, kappa, 3.0 * k.standard_error);
  EXPECT_NEAR(w.value, omega, 3.0 * w.standard_error);
  EXPECT_LT(k.standard_error, 0.1);  // the data do constrain it
  const auto pred = predict_mixtures(kSizes, s.beds, s.results, k.value, w.value);
  ASSERT_EQ(pred.points.size(), 6u);
  EXPECT_LT(pred.rmse, 0.02);
  EXPECT_GT(pred.max_abs_error, 0.0);
  // With the true parameters the exact mixture data are predicted exactly.
  EXPECT_LT(predict_mixtures(kSizes, s.beds, s.results, kappa, omega).max_abs_error, 1e-12);
}

TEST(EffectivenessFit, PowerLawIsOneForAMonoBedAndOrdersCoarseAndFine) {
  EXPECT_DOUBLE_EQ(power_law_F(kSizes, {0.0, 1.0, 0.0}, 1, 0.7, 1.3), 1.0);
  EXPECT_LT(power_law_F(kSizes, {0.5, 0.0, 0.5}, 0, 0.7, 1.3), 1.0);  // coarse among fines: deceleration
  EXPECT_GT(power_law_F(kSizes, {0.5, 0.0, 0.5}, 2, 0.7, 1.3), 1.0);  // fine among coarse: acceleration
}

TEST(PsdMapping, NearestClassInLogSizeAndNormalised) {
  const auto grid = pbm::SizeGrid::geometric(2.8e-3, std::sqrt(2.0), 6);  // x ≈ 2.35, 1.66, 1.18, 0.83, 0.59, sink 0.42 mm
  Eigen::VectorXd m(6);
  m << 0.3, 0.2, 0.2, 0.1, 0.1, 0.1;
  const auto f = map_psd_to_classes(grid, m, kSizes);
  ASSERT_EQ(f.size(), 3u);
  EXPECT_NEAR(f[0], 0.3, 1e-12);              // 2.35 mm → 2 mm
  EXPECT_NEAR(f[1], 0.2, 1e-12);              // 1.66 mm → 1.4 mm
  EXPECT_NEAR(f[2], 0.5, 1e-12);              // 1.18 mm and finer → 1 mm
}

}  // namespace
}  // namespace millkin::study
