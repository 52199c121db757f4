// Fits recover known parameters from synthetic noisy data within 3 of their reported standard errors.
#include <array>
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "pbm/fit_batch_milling.hpp"
#include "pbm/fit_effectiveness.hpp"
#include "test_problems.hpp"

namespace millkin::pbm {
namespace {

void expect_recovered(const FittedParameter& p, double truth) {
  EXPECT_TRUE(std::isfinite(p.standard_error)) << p.name;
  EXPECT_GT(p.standard_error, 0.0) << p.name;
  EXPECT_LE(std::abs(p.value - truth), 3.0 * p.standard_error)
      << p.name << " = " << p.value << " +- " << p.standard_error << ", truth " << truth;
}

// Converged, kappa and omega within 3 SE of the truth and off their bounds, RMSE at the noise level.
void expect_kappa_omega_recovered(const FitReport& r, double kappa, double omega, double sigma) {
  EXPECT_TRUE(r.converged) << r.message;
  for (const auto& [name, truth] : {std::pair{"kappa", kappa}, std::pair{"omega", omega}}) {
    expect_recovered(r.parameter(name), truth);
    EXPECT_FALSE(r.parameter(name).at_bound) << name;
  }
  EXPECT_NEAR(r.rmse, sigma, 0.5 * sigma);
}

// F of two binary pairs of different size ratio (classes 1 + 6 and 2 + 8 of 10) at fines 0.1 ... 0.9, with
// Gaussian noise of standard deviation sigma (stated on every point).
std::vector<EffectivenessObservation> noisy_binary_beds(const EffectivenessFactor& truth, double sigma, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, sigma);
  std::vector<EffectivenessObservation> data;
  for (const auto& [coarse, fine] : {std::pair{1, 6}, std::pair{2, 8}})
    for (int k = 1; k < 10; ++k) {
      Eigen::VectorXd m = Eigen::VectorXd::Zero(10);
      m[fine] = k / 10.0;
      m[coarse] = 1.0 - m[fine];
      Eigen::VectorXd F;
      truth.evaluate(m, F);
      for (int cls : {coarse, fine})
        data.push_back({{m.data(), m.data() + 10}, static_cast<std::size_t>(cls), F[cls] + noise(rng), sigma, {}});
    }
  return data;
}

TEST(FitEffectiveness, RecoversKappaOmegaFromNoisyBinaryBeds) {
  const SizeGrid grid = SizeGrid::geometric(2e-3, std::sqrt(2.0), 10);
  const double kappa = 0.8, omega = 1.2, sigma = 0.01;
  const auto data = noisy_binary_beds(PowerLawEffectiveness(grid.representative_sizes(), kappa, omega), sigma, 12345);
  const FitReport r = fit_power_law_effectiveness(grid.representative_sizes(), data, {0.3, 0.5});
  expect_kappa_omega_recovered(r, kappa, omega, sigma);
  EXPECT_LT(r.parameter("kappa").standard_error, 0.05);
  EXPECT_GT(r.r_squared, 0.9);
}

TEST(FitEffectiveness, RecoversSaturatingKappaOmegaFromNoisyBinaryBeds) {
  // Two size ratios are needed: one alone fixes only κ (x_fine/x_coarse)^ω.
  const SizeGrid grid = SizeGrid::geometric(2e-3, std::sqrt(2.0), 10);
  const double kappa = 1.5, omega = 0.7, sigma = 0.01;
  const auto data = noisy_binary_beds(SaturatingEffectiveness(grid.representative_sizes(), kappa, omega), sigma, 777);
  expect_kappa_omega_recovered(fit_saturating_effectiveness(grid.representative_sizes(), data, {0.3, 1.5}), kappa,
                               omega, sigma);
}

TEST(FitEffectiveness, RecoversSplitPowerLawFromNoisyBinaryBeds) {
  const SizeGrid grid = SizeGrid::geometric(2e-3, std::sqrt(2.0), 10);
  // kappa omega_d = 1.2 inside the cap box |lambda| <= ln 100 / ln(x_1/x_10) = 1.47.
  const double kappa = 1.0, omega_a = 0.5, omega_d = 1.2, sigma = 0.005;
  const auto data = noisy_binary_beds(
      SplitPowerLawEffectiveness(grid.representative_sizes(), kappa, omega_a, omega_d), sigma, 2024);
  const FitReport r = fit_split_power_law_effectiveness(grid.representative_sizes(), data, {0.5, 1.0, 1.0});
  EXPECT_TRUE(r.converged) << r.message;
  for (const auto& [name, truth] : {std::pair{"kappa", kappa}, std::pair{"omega_a", omega_a},
                                    std::pair{"omega_d", omega_d}, std::pair{"kappa_omega_a", kappa * omega_a},
                                    std::pair{"kappa_omega_d", kappa * omega_d}}) {
    expect_recovered(r.parameter(name), truth);
    EXPECT_FALSE(r.parameter(name).at_bound) << name;
  }
  EXPECT_NEAR(r.rmse, sigma, 0.5 * sigma);
}

TEST(FitEffectiveness, SplitPowerLawFitsThePowerLawWithEqualExponents) {
  const SizeGrid grid = SizeGrid::geometric(2e-3, std::sqrt(2.0), 10);
  const double kappa = 0.8, omega = 1.2, sigma = 0.01;
  const auto data = noisy_binary_beds(PowerLawEffectiveness(grid.representative_sizes(), kappa, omega), sigma, 12345);
  const FitReport r = fit_split_power_law_effectiveness(grid.representative_sizes(), data);
  const auto& a = r.parameter("omega_a");
  const auto& d = r.parameter("omega_d");
  EXPECT_LE(std::abs(a.value - d.value), 3.0 * std::hypot(a.standard_error, d.standard_error));
  expect_recovered(r.parameter("kappa"), kappa);
  // Never worse than the power law it contains (up to the solver's tolerance).
  EXPECT_LE(r.final_cost, fit_power_law_effectiveness(grid.representative_sizes(), data).final_cost * (1 + 1e-6));
}

// The 6 binary points of examples/study-example.json (24 Dec 2026 run: 2 / 1 mm at fines 0.25, 0.5, 0.75; F, its
// SE, the mono part of it), where both power laws reach their limits (omega -> 0, tau -> 0). Ceres stopped
// short of the optimum against the bound, at a kappa omega that depended on the start (2.07–2.11 for the
// power law); the optimum, by scipy's least_squares on the same points (bench/study/fit_covariance_peer.py):
// kappa omega 2.065245 ± 0.20102 independent, 2.042639 ± 0.21561 with the mono parts shared; split
// 1.931616 ± 0.17170 / 2.480628 ± 0.31472 and 1.887364 ± 0.20542 / 2.459732 ± 0.34444.
TEST(FitEffectiveness, AnOptimumOnABoundIsReachedFromEveryStart) {
  const std::vector<double> x = {2e-3, 1.4e-3, 1e-3};
  struct Point {
    double fines, F, sigma, mono_part;
    std::size_t cls;
  };
  const Point points[] = {{0.25, 0.5472890210713847, 0.07920859965188248, 0.02520819259092789, 0},
                          {0.25, 2.6090214622676524, 0.5716669009366329, 0.1687984582928752, 2},
                          {0.5, 0.4062080139697421, 0.084656611843595, 0.01870998586465702, 0},
                          {0.5, 1.9468074280976295, 0.15379614363893876, 0.1259545378252183, 2},
                          {0.75, 0.366668888031437, 0.07695732838001772, 0.01688880936895724, 0},
                          {0.75, 1.454975003488502, 0.14022889314095113, 0.09413396593145185, 2}};
  for (bool shared : {false, true}) {
    std::vector<EffectivenessObservation> data;
    for (const auto& p : points) {
      data.push_back({{1.0 - p.fines, 0.0, p.fines}, p.cls, p.F, p.sigma, {}});
      if (shared) data.back().shared.push_back({p.cls, p.mono_part});
    }
    for (double kappa0 : {0.5, 2.0, 1000.0})
      for (double omega0 : {1.0, 0.01, 0.001}) {
        SCOPED_TRACE(::testing::Message() << "shared " << shared << ", start " << kappa0 << ", " << omega0);
        const FitReport power = fit_power_law_effectiveness(x, data, {kappa0, omega0});
        EXPECT_TRUE(power.parameter("omega").at_bound);
        EXPECT_NEAR(power.parameter("kappa_omega").value, shared ? 2.042639 : 2.065245, 2e-6);
        EXPECT_NEAR(power.parameter("kappa_omega").standard_error, shared ? 0.21561 : 0.20102, 1e-4);
        const FitReport split = fit_split_power_law_effectiveness(x, data, {kappa0, omega0, omega0});
        EXPECT_TRUE(split.parameter("kappa").at_bound);
        EXPECT_NEAR(split.parameter("kappa_omega_a").value, shared ? 1.887364 : 1.931616, 5e-6);
        EXPECT_NEAR(split.parameter("kappa_omega_d").value, shared ? 2.459732 : 2.480628, 5e-6);
        // In its tau -> 0 limit the SEs are those of the two-exponent form (tau fixed).
        EXPECT_NEAR(split.parameter("kappa_omega_a").standard_error, shared ? 0.20542 : 0.17170, 1e-4);
        EXPECT_NEAR(split.parameter("kappa_omega_d").standard_error, shared ? 0.34444 : 0.31472, 1e-4);
      }
  }
}

// Batch-milling data from an exact solution: noise of `sigma` on the cumulative passing (what a sieve analysis
// measures), then back to class fractions.
BatchMillingData sieved(const Solution& exact, const std::vector<double>& times, double sigma, unsigned seed) {
  const auto n = exact.m.rows();
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, sigma);
  BatchMillingData data{times, Eigen::MatrixXd(n, static_cast<Eigen::Index>(times.size()))};
  for (Eigen::Index t = 0; t < data.m.cols(); ++t) {
    Eigen::VectorXd P = cumulative_passing(exact.m.col(t));
    for (Eigen::Index i = 1; i < n; ++i) P[i] += noise(rng);
    for (Eigen::Index i = 0; i + 1 < n; ++i) data.m(i, t) = P[i] - P[i + 1];
    data.m(n - 1, t) = P[n - 1];
  }
  return data;
}

TEST(FitBatchMilling, RecoversAustinAndEffectivenessParameters) {
  const std::size_t n = 12;
  const AustinModel truth = austin_example_model(n, 0.7, 1.0, std::sqrt(2.0), 2e-3);
  const std::vector<double> times = {0.5, 1, 2, 4, 8, 15, 30};
  SolverOptions tight;
  tight.rtol = 1e-10;
  tight.atol = 1e-14;
  const Solution exact = solve(truth.problem(), times, tight);

  const double sigma = 0.003;
  const BatchMillingData data = sieved(exact, times, sigma, 2024);

  AustinModel guess = truth;
  guess.rate.A = 0.5;
  guess.rate.alpha = 0.8;
  guess.distribution.phi = 0.5;
  guess.distribution.gamma = 0.8;
  guess.distribution.beta = 3.0;
  guess.kappa = 0.3;
  guess.omega = 0.5;
  const std::vector<std::string> free = {"A", "alpha", "phi", "gamma", "beta", "kappa", "omega"};
  const BatchMillingFit fit = fit_batch_milling(guess, data, free);
  EXPECT_TRUE(fit.report.converged) << fit.report.message;
  const std::vector<std::pair<std::string, double>> truths = {{"A", 0.8},     {"alpha", 1.0}, {"phi", 0.6}, {"gamma", 1.0},
                                                              {"beta", 3.5},  {"kappa", 0.7}, {"omega", 1.0}};
  for (const auto& [name, value] : truths) expect_recovered(fit.report.parameter(name), value);
  EXPECT_NEAR(fit.report.rmse, sigma, 0.5 * sigma);
  EXPECT_FALSE(fit.report.parameter("mu").free);
  EXPECT_EQ(fit.report.parameter("mu").value, 3e-3);
}

// Austin S with alpha = 0 (one rate for every size) and sieve noise: the least-squares alpha is below 0, so the
// optimum lies on alpha's bound. From four starts the fit must reach the optimum with alpha held at 0, i.e. the
// fit of the other parameters with alpha fixed there (no bound active: the reference). Before the hold Ceres
// stopped on the step norm at costs 3.9186e-4 … 3.9216e-4 against the optimum's 3.8910e-4, phi 0.643–0.647 and beta
// 3.93–3.96 against 0.635 and 3.857, depending on the start.
TEST(FitBatchMilling, AnOptimumOnABoundIsReachedFromEveryStart) {
  const std::size_t n = 12;
  AustinModel truth = austin_example_model(n, 0.7, 1.0, std::sqrt(2.0), 2e-3);
  truth.rate.alpha = 0.0;
  const std::vector<double> times = {0.5, 1, 2, 4, 8, 15, 30};
  SolverOptions tight;
  tight.rtol = 1e-10;
  tight.atol = 1e-14;
  const Solution exact = solve(truth.problem(), times, tight);
  const BatchMillingData data = sieved(exact, times, 0.003, 1);
  const BatchMillingFit reference = fit_batch_milling(truth, data, {"A", "phi", "gamma", "beta"});
  ASSERT_TRUE(reference.report.converged) << reference.report.message;
  for (const auto& [A, alpha, phi, gamma, beta] : {std::array<double, 5>{0.5, 0.8, 0.5, 0.8, 3.0}, {1.2, 1.3, 0.9, 1.2, 4.0},
                                                   {0.8, 1.0, 0.99, 1.0, 3.5}, {0.3, 0.6, 0.2, 0.5, 2.0}}) {
    SCOPED_TRACE("start A " + std::to_string(A) + ", alpha " + std::to_string(alpha));
    AustinModel guess = truth;
    guess.rate.A = A;
    guess.rate.alpha = alpha;
    guess.distribution.phi = phi;
    guess.distribution.gamma = gamma;
    guess.distribution.beta = beta;
    const BatchMillingFit fit = fit_batch_milling(guess, data, {"A", "alpha", "phi", "gamma", "beta"});
    EXPECT_TRUE(fit.report.converged) << fit.report.message;
    EXPECT_EQ(fit.report.parameter("alpha").value, 0.0);
    EXPECT_TRUE(fit.report.parameter("alpha").at_bound);
    EXPECT_FALSE(fit.report.parameter("A").at_bound);
    EXPECT_NEAR(fit.report.final_cost, reference.report.final_cost, 1e-9 * reference.report.final_cost);
    // B = phi y^gamma + (1 - phi) y^beta is the same B with the two terms swapped: compare with gamma < beta.
    double p = fit.report.parameter("phi").value, g = fit.report.parameter("gamma").value, b = fit.report.parameter("beta").value;
    if (g > b) std::swap(g, b), p = 1.0 - p;
    EXPECT_NEAR(fit.report.parameter("A").value, reference.report.parameter("A").value, 1e-6);
    EXPECT_NEAR(p, reference.report.parameter("phi").value, 1e-5);
    EXPECT_NEAR(g, reference.report.parameter("gamma").value, 1e-5);
    EXPECT_NEAR(b, reference.report.parameter("beta").value, 1e-4);
  }
}

}  // namespace
}  // namespace millkin::pbm
