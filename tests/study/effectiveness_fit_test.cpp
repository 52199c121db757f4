// Fits of the PBM engine's F forms through the study's data path: synthetic binary F tables drawn from a
// form with known parameters (the PBM engine's F implementation) are fitted by the PBM engine's fits
// (their own residual code); recovered within 3 reported SE, auto picks the generating form.
#include "study/effectiveness_fit.hpp"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "pbm/grid.hpp"
#include "study/pbm_comparison.hpp"

namespace millkin::study {
namespace {

const std::vector<double> kSizes = {2e-3, 1.4e-3, 1e-3};
constexpr auto kPowerLaw = EffectivenessForm::PowerLaw;
constexpr auto kSaturating = EffectivenessForm::Saturating;
constexpr auto kSplit = EffectivenessForm::SplitPowerLaw;

BedSpec bed(BedFamily family, std::vector<double> m, std::string name) {
  BedSpec b;
  b.family = family;
  b.mass_fractions = std::move(m);
  b.name = std::move(name);
  return b;
}

// Synthetic F tables: binary beds of every pair of classes at 7 fines fractions (noisy, standard error
// `noise` stated on every point), a ternary and a polydisperse bed (exact, so their prediction error is
// the fit's error only).
struct Synthetic {
  std::vector<BedSpec> beds;
  std::vector<BedResult> results;
};
Synthetic synthetic(const FittedForm& truth, double noise, unsigned seed) {
  Synthetic s;
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  for (const auto& [coarse, fine] : {std::pair{0, 1}, std::pair{0, 2}, std::pair{1, 2}})
    for (double fines : {0.1, 0.2, 0.35, 0.5, 0.65, 0.8, 0.9}) {
      std::vector<double> m(3, 0.0);
      m[coarse] = 1.0 - fines;
      m[fine] = fines;
      s.beds.push_back(bed(BedFamily::Binary, m, "b"));
    }
  s.beds.push_back(bed(BedFamily::Ternary, {0.4, 0.3, 0.3}, "t"));
  s.beds.push_back(bed(BedFamily::Polydisperse, {0.2, 0.5, 0.3}, "p"));
  for (const auto& b : s.beds) {
    BedResult r(3);
    r.F.assign(3, breakage::Estimate{NAN, NAN});
    for (std::size_t i = 0; i < 3; ++i)
      if (b.mass_fractions[i] > 0.0) {
        const double F = model_F(truth, kSizes, b.mass_fractions, i);
        r.F[i] = {b.family == BedFamily::Binary ? F + noise * gauss(rng) : F, noise};
      }
    s.results.push_back(std::move(r));
  }
  return s;
}

void expect_recovered(const pbm::FittedParameter& p, double truth, double max_se) {
  EXPECT_TRUE(std::isfinite(p.standard_error)) << p.name;
  EXPECT_NEAR(p.value, truth, 3.0 * p.standard_error) << p.name << " = " << p.value << " ± " << p.standard_error;
  EXPECT_LT(p.standard_error, max_se) << p.name << ": the data do constrain it";
  EXPECT_FALSE(p.at_bound) << p.name;
}

TEST(EffectivenessFit, PowerLawRecoversKnownKappaOmegaFromNoisyBinaryF) {
  const FittedForm truth{kPowerLaw, 0.8, 1.2};
  const double noise = 0.01;
  const Synthetic s = synthetic(truth, noise, 3);
  const auto sel = fit_and_select({kPowerLaw}, kSizes, s.beds, s.results, true, {0.3, 0.5});
  ASSERT_EQ(sel.fits.size(), 1u);
  const FormFit& f = sel.fits[0];
  ASSERT_EQ(f.report.residual_count, 42u);  // 21 binary beds × 2 classes; the mixtures are not fitted
  ASSERT_TRUE(f.report.converged) << f.report.message;
  expect_recovered(f.report.parameter("kappa"), 0.8, 0.1);
  expect_recovered(f.report.parameter("omega"), 1.2, 0.2);
  expect_recovered(f.report.parameter("kappa_omega"), 0.8 * 1.2, 0.1);
  EXPECT_NEAR(f.report.rmse, noise, 0.5 * noise);
  ASSERT_EQ(f.prediction.points.size(), 6u);
  EXPECT_LT(f.prediction.rmse, 3.0 * noise);
  EXPECT_GT(f.prediction.max_abs_error, 0.0);
  // With the true parameters the exact mixture data are predicted exactly.
  EXPECT_LT(predict_mixtures(kSizes, s.beds, s.results, truth).max_abs_error, 1e-12);
}

// One form fitted to the synthetic binary F of `truth` with noise (converged, RMSE at the noise level, mixtures
// predicted to the noise level).
FormFit fit_noisy(const FittedForm& truth, double noise, unsigned seed) {
  const Synthetic s = synthetic(truth, noise, seed);
  FormFit f = fit_and_select({truth.form}, kSizes, s.beds, s.results, true, {0.5, 1.0}).fits[0];
  EXPECT_TRUE(f.report.converged) << f.report.message;
  EXPECT_NEAR(f.report.rmse, noise, 0.5 * noise);
  EXPECT_LT(f.prediction.rmse, 3.0 * noise);
  return f;
}

TEST(EffectivenessFit, SaturatingRecoversKnownKappaOmegaFromNoisyBinaryF) {
  // Two size ratios (1.4 and 2) in the binary pairs: one alone would fix only κ (x_fine/x_coarse)^ω.
  const FormFit f = fit_noisy({kSaturating, 2.0, 1.5}, 0.01, 5);
  expect_recovered(f.report.parameter("kappa"), 2.0, 0.3);
  expect_recovered(f.report.parameter("omega"), 1.5, 0.5);
}

TEST(EffectivenessFit, AutoPicksTheGeneratingFormOnCleanData) {
  for (const FittedForm& truth : {FittedForm{kPowerLaw, 0.8, 1.2}, FittedForm{kSaturating, 2.0, 1.5}}) {
    const Synthetic s = synthetic(truth, 0.0, 1);
    // Clean data; the stated SE (floored at kMinSigma) only weights.
    const auto sel = fit_and_select({kPowerLaw, kSaturating}, kSizes, s.beds, s.results, true, {0.5, 1.0});
    ASSERT_EQ(sel.fits.size(), 2u);
    EXPECT_EQ(sel.fits[sel.chosen].model.form, truth.form) << to_string(truth.form);
    EXPECT_LT(sel.fits[sel.chosen].report.rmse, 1e-6) << to_string(truth.form);
    EXPECT_GT(sel.fits[1 - sel.chosen].report.rmse, 1e-3) << "the other form must not fit clean data";
    EXPECT_NEAR(sel.fits[sel.chosen].model.kappa, truth.kappa, 1e-5);
    EXPECT_NEAR(sel.fits[sel.chosen].model.omega, truth.omega, 1e-5);
  }
}

TEST(EffectivenessFit, SplitPowerLawRecoversKnownParametersFromNoisyBinaryF) {
  const FormFit f = fit_noisy({kSplit, 1.5, 0.6, 1.6}, 0.002, 7);
  expect_recovered(f.report.parameter("kappa"), 1.5, 1.0);
  expect_recovered(f.report.parameter("omega_a"), 0.6, 0.5);
  expect_recovered(f.report.parameter("omega_d"), 1.6, 1.0);
  expect_recovered(f.report.parameter("kappa_omega_a"), 1.5 * 0.6, 0.1);
  expect_recovered(f.report.parameter("kappa_omega_d"), 1.5 * 1.6, 0.1);
  EXPECT_NEAR(f.model.omega, f.report.parameter("omega_a").value, 0.0);
  EXPECT_NEAR(f.model.omega_d, f.report.parameter("omega_d").value, 0.0);
}

TEST(EffectivenessFit, AutoPicksTheSplitPowerLawOnNoisyDataItGenerates) {
  // Deceleration per unit log-size twice the acceleration: one exponent cannot give both.
  const FittedForm truth{kSplit, 1.5, 0.6, 1.6};
  const Synthetic s = synthetic(truth, 0.01, 11);
  const auto sel = fit_and_select({kPowerLaw, kSaturating, kSplit}, kSizes, s.beds, s.results, true, {0.5, 1.0});
  ASSERT_EQ(sel.fits.size(), 3u);
  EXPECT_EQ(sel.fits[sel.chosen].model.form, kSplit);
  EXPECT_LT(sel.fits[2].aic, sel.fits[0].aic - 10.0) << "the power law must lose clearly";
  // And on power-law data the power law keeps the lower AIC: the split form's third parameter buys nothing.
  const Synthetic p = synthetic({kPowerLaw, 0.8, 1.2}, 0.01, 13);
  const auto sel_p = fit_and_select({kPowerLaw, kSplit}, kSizes, p.beds, p.results, true, {0.5, 1.0});
  EXPECT_EQ(sel_p.fits[sel_p.chosen].model.form, kPowerLaw);
  EXPECT_LE(sel_p.fits[1].report.final_cost, sel_p.fits[0].report.final_cost * (1 + 1e-6));  // nested: never worse
}

TEST(EffectivenessFit, PowerLawAtItsGeometricMeanLimitIsFlaggedAtBound) {
  // F_i = (x_g / x_i)^λ, ln x_g = Σ_q m_q ln x_q: the power law's ω → 0 limit at fixed λ = κω, where κ alone
  // is not identifiable. The fit must land on ω's lower bound, say so, and still recover λ.
  const double lambda = 2.4;
  Synthetic s = synthetic({kPowerLaw, 1.0, 1.0}, 0.0, 1);
  for (std::size_t b = 0; b < s.beds.size(); ++b) {
    double log_xg = 0.0;
    for (std::size_t q = 0; q < 3; ++q) log_xg += s.beds[b].mass_fractions[q] * std::log(kSizes[q]);
    for (std::size_t i = 0; i < 3; ++i)
      if (s.beds[b].mass_fractions[i] > 0.0) s.results[b].F[i] = {std::exp(lambda * (log_xg - std::log(kSizes[i]))), 0.01};
  }
  const auto sel = fit_and_select({kPowerLaw}, kSizes, s.beds, s.results, true, {0.5, 1.0});
  const auto& r = sel.fits[0].report;
  EXPECT_TRUE(r.parameter("omega").at_bound);
  EXPECT_NEAR(r.parameter("omega").value, pbm::kOmegaMin, 1e-12);
  EXPECT_TRUE(r.parameter("kappa").at_bound);
  EXPECT_FALSE(r.parameter("kappa_omega").at_bound);
  EXPECT_NEAR(r.parameter("kappa_omega").value, lambda, 1e-3);  // the limit is reached to O(ω_min) in ln F
  EXPECT_LT(r.rmse, 1e-3);
}

TEST(EffectivenessFit, KappaOmegaCannotLeaveTheFCap) {
  // Data asking for |κω| ln(x_1/x_N) > ln(kFCap): the fit stops at the bound and flags it.
  Synthetic s = synthetic({kPowerLaw, 20.0, 1.0}, 0.0, 1);  // κω ln 2 = 13.9 > ln 100
  const auto sel = fit_and_select({kPowerLaw}, kSizes, s.beds, s.results, false, {0.5, 1.0});
  const auto& l = sel.fits[0].report.parameter("kappa_omega");
  EXPECT_TRUE(l.at_bound);
  EXPECT_NEAR(l.value, std::log(pbm::kFCap) / std::log(2.0), 1e-9);
}

TEST(EffectivenessFit, FormsAgreeWithTheirEquationsOnABinaryBed) {
  // Coarse 2 mm + fine 1 mm, 50/50: power law F_c = (0.5 + 0.5·2^-ω)^κ, F_f = (0.5·2^ω + 0.5)^κ;
  // saturating F_c = 1 / (1 + κ 0.5·2^-ω), F_f = 1 (no finer class).
  const std::vector<double> m = {0.5, 0.0, 0.5};
  const double kappa = 0.7, omega = 1.3;
  EXPECT_NEAR(model_F({kPowerLaw, kappa, omega}, kSizes, m, 0), std::pow(0.5 + 0.5 * std::pow(2.0, -omega), kappa), 1e-13);
  EXPECT_NEAR(model_F({kPowerLaw, kappa, omega}, kSizes, m, 2), std::pow(0.5 * std::pow(2.0, omega) + 0.5, kappa), 1e-13);
  EXPECT_NEAR(model_F({kSaturating, kappa, omega}, kSizes, m, 0), 1.0 / (1.0 + kappa * 0.5 * std::pow(2.0, -omega)), 1e-13);
  EXPECT_DOUBLE_EQ(model_F({kSaturating, kappa, omega}, kSizes, m, 2), 1.0);
  EXPECT_DOUBLE_EQ(model_F({kPowerLaw, kappa, omega}, kSizes, {0.0, 1.0, 0.0}, 1), 1.0);  // mono bed
  // split power law, omega_a for the coarser class, omega_d for the finer: F_c = (0.5 + 0.5·2^-ω_d)^κ,
  // F_f = (0.5·2^ω_a + 0.5)^κ.
  const double omega_d = 2.1;
  EXPECT_NEAR(model_F({kSplit, kappa, omega, omega_d}, kSizes, m, 0), std::pow(0.5 + 0.5 * std::pow(2.0, -omega_d), kappa),
              1e-13);
  EXPECT_NEAR(model_F({kSplit, kappa, omega, omega_d}, kSizes, m, 2), std::pow(0.5 * std::pow(2.0, omega) + 0.5, kappa),
              1e-13);
  EXPECT_DOUBLE_EQ(model_F({kSplit, kappa, omega, omega_d}, kSizes, {0.0, 1.0, 0.0}, 1), 1.0);
}

TEST(EffectivenessFit, AkaikeFavoursTheSmallerChiSquareAtEqualParameterCount) {
  pbm::FitReport a, b;
  a.residual_count = b.residual_count = 10;
  a.final_cost = 0.5 * 10.0;  // chi² 10
  b.final_cost = 0.5 * 20.0;
  EXPECT_NEAR(akaike(a, 2), 10.0 * std::log(1.0) + 4.0, 1e-12);
  EXPECT_NEAR(akaike(b, 2) - akaike(a, 2), 10.0 * std::log(2.0), 1e-12);
  // One more free parameter costs 2; the split power law has 3 (kappa_omega_a, _d are products).
  EXPECT_NEAR(akaike(a, 3) - akaike(a, 2), 2.0, 1e-12);
  EXPECT_EQ(free_parameter_count(kSplit), 3);
  EXPECT_EQ(free_parameter_count(kPowerLaw), 2);
}

// Every F of a class divides by the same mono k: a weighted point names that mono's part of its SE as shared
// (source = class), on the scale the study fits (ln F): se(k_mono)/k_mono, with sigma se(F)/F, so the fit weighs
// a column by its covariance and no point's weight depends on where its F was drawn.
TEST(EffectivenessFit, BinaryPointsNameTheirMonoBedsErrorAsShared) {
  std::vector<BedSpec> beds = {bed(BedFamily::Mono, {1, 0, 0}, "m0"), bed(BedFamily::Mono, {0, 0, 1}, "m2"),
                               bed(BedFamily::Binary, {0.6, 0, 0.4}, "b"), bed(BedFamily::Binary, {0.6, 0.4, 0}, "c"),
                               bed(BedFamily::Binary, {0.5, 0.5, 0}, "d")};
  std::vector<BedResult> results(5, BedResult(3));
  results[0].k.add(0, {0.010, 0, 0});
  results[0].k.add(1, {0.012, 0, 0});  // mean 0.011, se 0.001
  results[1].k.add(0, {0, 0, 0.002});
  results[1].k.add(1, {0, 0, 0.003});  // mean 0.0025, se 0.0005
  results[2].F = {{0.8, 0.2}, {NAN, NAN}, {3.0, 1.0}};
  results[3].F = {{0.9, 0.2}, {1.5, 0.3}, {NAN, NAN}};  // class 1 has no mono bed: nothing to share
  results[4].F = {{0.0, 0.0}, {2.0, 0.4}, {NAN, NAN}};  // no impact broke class 0 here: no ln F, the point is left out
  const auto weighted = binary_observations(beds, results, true);
  ASSERT_EQ(weighted.size(), 5u);
  ASSERT_EQ(weighted[0].shared.size(), 1u);
  EXPECT_EQ(weighted[0].shared[0].source, 0u);
  EXPECT_NEAR(weighted[0].shared[0].sigma, 0.001 / 0.011, 1e-12);
  EXPECT_DOUBLE_EQ(weighted[0].sigma, 0.2 / 0.8);
  ASSERT_EQ(weighted[1].shared.size(), 1u);
  EXPECT_EQ(weighted[1].shared[0].source, 2u);
  EXPECT_NEAR(weighted[1].shared[0].sigma, 0.0005 / 0.0025, 1e-12);
  EXPECT_DOUBLE_EQ(weighted[1].sigma, 1.0 / 3.0);
  EXPECT_EQ(weighted[2].shared.size(), 1u);  // class 0 again: the same source as the first point
  EXPECT_NEAR(weighted[2].shared[0].sigma, weighted[0].shared[0].sigma, 1e-15);
  EXPECT_TRUE(weighted[3].shared.empty());
  EXPECT_EQ(weighted[4].class_index, 1u);
  EXPECT_DOUBLE_EQ(weighted[4].F, 2.0);
  // A mono part larger than the point's own SE (inconsistent input) is capped below it.
  results[2].F[2].se = 0.1;
  EXPECT_NEAR(binary_observations(beds, results, true)[1].shared[0].sigma, kSharedShareMax * 0.1 / 3.0, 1e-15);
  for (const auto& o : binary_observations(beds, results, false)) {
    EXPECT_EQ(o.sigma, 1.0);
    EXPECT_TRUE(o.shared.empty());
  }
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
