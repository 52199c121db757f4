// Forward sensitivities of the Austin model (austin_sensitivities.hpp, CVODES) against central differences, and
// the batch-milling fit's two Jacobians (sensitivities, central differences) reaching the same optimum.
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "pbm/austin_sensitivities.hpp"
#include "pbm/example_problem.hpp"
#include "pbm/fit_batch_milling.hpp"
#include "pbm/kinetics.hpp"
#include "test_problems.hpp"

namespace millkin::pbm {
namespace {

const std::vector<AustinParameter> kAll = {AustinParameter::A,   AustinParameter::alpha, AustinParameter::mu,
                                           AustinParameter::Lambda, AustinParameter::phi, AustinParameter::gamma,
                                           AustinParameter::beta,  AustinParameter::kappa, AustinParameter::omega};

std::string name_of(AustinParameter p) { return batch_milling_parameter_names()[static_cast<std::size_t>(p)]; }

AustinModel shifted(const AustinModel& model, AustinParameter p, double delta) {
  AustinParameterValues v = parameter_values(model);
  v[static_cast<std::size_t>(p)] += delta;
  return with_parameter_values(model, v);
}

// A step that is small against the parameter and keeps it inside its domain.
double step_for(const AustinModel& model, AustinParameter p, double relative) {
  const double v = std::abs(parameter_values(model)[static_cast<std::size_t>(p)]);
  return relative * (v > 0.0 ? v : 1.0);
}

// A model of 10 classes with every part active: the maximum of S inside the grid, delta != 0, kappa != 0.
AustinModel small_model(double kappa = 0.7, double omega = 1.2) {
  AustinModel model = austin_example_model(10, kappa, omega, std::sqrt(2.0), 2e-3);
  model.rate.mu = 1e-3;
  model.distribution.delta = -0.1;
  return model;
}

// Random compositions on the simplex.
std::vector<Eigen::VectorXd> random_states(std::size_t n, int count, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Eigen::VectorXd> out;
  for (int c = 0; c < count; ++c) {
    Eigen::VectorXd m(static_cast<Eigen::Index>(n));
    for (auto& v : m) v = u(rng);
    out.push_back(m / m.sum());
  }
  return out;
}

// df/dp against (f(p + h) - f(p - h)) / 2h at h = 1e-6 |p|: agreement to 1e-7 of the column's largest entry
// (the central difference's own error is ~1e-10 of it).
void expect_rhs_derivatives_match(const AustinModel& model, const std::vector<Eigen::VectorXd>& states) {
  const Problem problem = model.problem();
  const AustinRhsDerivatives derivatives(model, problem, kAll);
  for (const auto& m : states) {
    const Eigen::MatrixXd dfdp = rhs_parameter_derivatives(problem, derivatives, m);
    for (std::size_t j = 0; j < kAll.size(); ++j) {
      const double h = step_for(model, kAll[j], 1e-6);
      Eigen::VectorXd up, down;
      pbm_rhs(shifted(model, kAll[j], h).problem(), m, up);
      pbm_rhs(shifted(model, kAll[j], -h).problem(), m, down);
      const Eigen::VectorXd central = (up - down) / (2.0 * h);
      const double scale = std::max(central.cwiseAbs().maxCoeff(), 1e-12);
      EXPECT_LE((dfdp.col(static_cast<Eigen::Index>(j)) - central).cwiseAbs().maxCoeff(), 1e-7 * scale)
          << name_of(kAll[j]) << " at kappa " << model.kappa;
    }
  }
}

TEST(AustinRhsDerivatives, EqualCentralDifferencesOfTheRightHandSide) {
  expect_rhs_derivatives_match(small_model(), random_states(10, 5, 7));
  expect_rhs_derivatives_match(small_model(-1.5, 0.4), random_states(10, 5, 8));
}

TEST(AustinRhsDerivatives, AtKappaZeroGiveTheDerivativeTowardsTheNonLinearModel) {
  // kappa = 0 is LTINV (no F in the problem), yet dF/dkappa = ln s there; dF/domega = 0.
  expect_rhs_derivatives_match(small_model(0.0, 1.2), random_states(10, 5, 9));
}

TEST(AustinRhsDerivatives, PassNothingThroughTheFloorOmegaOrABound) {
  // A floor of 0.3 holds the coarse classes' s_i for fine-rich beds; bounds [0.8, 1.25] clip most F_i.
  AustinModel floored = small_model(1.5, 2.0);
  floored.floor = 0.3;
  std::vector<Eigen::VectorXd> fine_rich = random_states(10, 5, 10);
  for (auto& m : fine_rich) {
    m.head(6) *= 1e-3;
    m /= m.sum();
  }
  const PowerLawEffectiveness weights(floored.grid.representative_sizes(), 1.5, 2.0);
  int held = 0;
  for (const auto& m : fine_rich) held += static_cast<int>((weights.weighted_sums(m).array() < 0.3).count());
  ASSERT_GT(held, 5);  // the floor is active somewhere, or this tests nothing
  expect_rhs_derivatives_match(floored, fine_rich);

  AustinModel bounded = small_model(1.5, 1.0);
  bounded.bounds = EffectivenessBounds{0.8, 1.25};
  const auto states = random_states(10, 5, 11);
  const Problem bounded_problem = bounded.problem();
  const auto* F = as_bounded(bounded_problem.F.get());
  ASSERT_NE(F, nullptr);
  int clipped = 0;
  for (const auto& m : states) clipped += static_cast<int>(F->active(m).count());
  ASSERT_GT(clipped, 10);
  expect_rhs_derivatives_match(bounded, states);
}

TEST(JacobianTimes, EqualsTheJacobianTimesTheVectors) {
  const Problem base = testing::austin_problem(12);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::MatrixXd V(12, 4);
  for (auto& v : V.reshaped()) v = u(rng);
  const auto m = random_states(12, 1, 4).front();
  const std::vector<Problem> problems = {
      base, testing::with_effectiveness(base, testing::power_law(base, 0.8, 1.1)),
      testing::with_effectiveness(
          base, std::make_shared<BoundedEffectiveness>(testing::power_law(base, 2.0, 1.0), EffectivenessBounds{0.5, 2.0})),
      testing::with_effectiveness(base, std::make_shared<SaturatingEffectiveness>(base.grid.representative_sizes(), 1.5, 0.7)),
      testing::with_effectiveness(
          base, std::make_shared<SplitPowerLawEffectiveness>(base.grid.representative_sizes(), 0.8, 0.5, 1.2))};
  for (const auto& p : problems) {
    Eigen::MatrixXd J, JV;
    pbm_jacobian(p, m, J);
    pbm_jacobian_times(p, m, V, JV);
    EXPECT_LE((JV - J * V).cwiseAbs().maxCoeff(), 1e-13 * (J.cwiseAbs() * V.cwiseAbs()).maxCoeff())
        << (p.F ? p.F->name() : "none");
  }
}

// dm/dp from CVODES (rtol 1e-10) against central differences of solves at rtol 1e-12 with h = 1e-4 |p|, at every
// output, class and parameter: within 2e-6 of the parameter's largest |dm/dp| (measured ≤ 3e-7; the central
// difference's truncation is ~1e-8 and the solves' noise ~1e-8 of it).
void expect_sensitivities_match(const AustinModel& model, const SensitivityOptions& sensitivity) {
  const std::vector<double> times = {0.5, 2.0, 8.0, 30.0};
  SolverOptions options;
  options.rtol = 1e-10;
  options.atol = 1e-14;
  const SensitivitySolution sol = solve_austin_sensitivities(model, times, kAll, options, sensitivity);
  SolverOptions tight;
  tight.rtol = 1e-12;
  tight.atol = 1e-16;
  tight.method = Method::Cvode;  // the linear model too: both sides then differ only by the tolerance
  EXPECT_LE((sol.solution.m - solve(model.problem(), times, tight).m).cwiseAbs().maxCoeff(), 1e-8);
  ASSERT_EQ(sol.dm.size(), kAll.size());
  for (std::size_t j = 0; j < kAll.size(); ++j) {
    const double h = step_for(model, kAll[j], 1e-4);
    const Eigen::MatrixXd central = (solve(shifted(model, kAll[j], h).problem(), times, tight).m -
                                     solve(shifted(model, kAll[j], -h).problem(), times, tight).m) /
                                    (2.0 * h);
    const double scale = central.cwiseAbs().maxCoeff();
    if (model.kappa == 0.0 && kAll[j] == AustinParameter::omega) {
      EXPECT_EQ(scale, 0.0);  // omega is invisible at kappa = 0
      EXPECT_LE(sol.dm[j].cwiseAbs().maxCoeff(), 1e-12);
      continue;
    }
    ASSERT_GT(scale, 1e-6) << name_of(kAll[j]);
    EXPECT_LE((sol.dm[j] - central).cwiseAbs().maxCoeff(), 2e-6 * scale) << name_of(kAll[j]);
  }
}

TEST(AustinSensitivities, EqualCentralDifferencesOfTightSolves) {
  expect_sensitivities_match(small_model(), {});
}

TEST(AustinSensitivities, EqualCentralDifferencesAtKappaZero) { expect_sensitivities_match(small_model(0.0, 1.2), {}); }

TEST(AustinSensitivities, EqualCentralDifferencesWithEitherCorrectorAndErrorControl) {
  expect_sensitivities_match(small_model(-1.0, 0.8), {SensitivityCorrector::Simultaneous, true});
  expect_sensitivities_match(small_model(-1.0, 0.8), {SensitivityCorrector::Staggered, false});
}

TEST(AustinSensitivities, WithTheDefaultOptionsLeaveTheStateAsThePlainSolveHasIt) {
  // What the fit relies on to take a Jacobian evaluation's residuals from the sensitivity solve: without a
  // sensitivity convergence failure the steps and m are the plain solve's exactly; with one, m agrees to the
  // tolerance only (and the fit solves again).
  int identical = 0;
  for (const AustinModel& model : {small_model(), small_model(-1.0, 0.8), small_model(0.3, 0.5),
                                   austin_example_model(30, 0.7, 1.0, 1.33, 4e-3)}) {
    SolverOptions options;
    options.rtol = 1e-10;
    options.atol = 1e-14;
    const std::vector<double> times = {1, 2, 5, 10, 20, 40};
    const SensitivitySolution sol = solve_austin_sensitivities(model, times, kAll, options);
    const Solution plain = solve(model.problem(), times, options);
    if (sol.sensitivity_convergence_failures == 0) {
      ++identical;
      EXPECT_EQ(sol.solution.stats.steps, plain.stats.steps);
      EXPECT_EQ((sol.solution.m - plain.m).cwiseAbs().maxCoeff(), 0.0);
    } else {
      EXPECT_LE((sol.solution.m - plain.m).cwiseAbs().maxCoeff(), 1e-8);
    }
  }
  EXPECT_GE(identical, 2);
}

TEST(AustinSensitivities, RefuseNoParameters) {
  EXPECT_THROW(solve_austin_sensitivities(small_model(), {1.0}, {}), std::invalid_argument);
}

// The batch-milling fit of A, alpha, kappa, omega (12 classes, noisy sieve data) by both Jacobians: the same
// optimum within 1e-3 of each parameter's standard error (measured <= 1.6e-4), standard errors within 2e-4
// relative, the same cost within 1e-7 relative (measured 4e-9).
TEST(BatchMillingJacobian, SensitivitiesAndCentralDifferencesReachTheSameOptimum) {
  const AustinModel truth = austin_example_model(12, 0.7, 1.0, std::sqrt(2.0), 2e-3);
  const std::vector<double> times = {0.5, 1, 2, 4, 8, 15, 30};
  const BatchMillingData data{times, noisy_sieve_data(truth, times, 0.003, 2024)};
  AustinModel guess = truth;
  guess.rate.A = 0.5;
  guess.rate.alpha = 0.8;
  guess.kappa = 0.3;
  guess.omega = 0.5;
  const std::vector<std::string> free = {"A", "alpha", "kappa", "omega"};
  const BatchMillingFit sens = fit_batch_milling(guess, data, free, {}, 100, FitJacobian::Sensitivities);
  const BatchMillingFit cd = fit_batch_milling(guess, data, free, {}, 100, FitJacobian::CentralDifferences);
  ASSERT_TRUE(sens.report.converged) << sens.report.message;
  ASSERT_TRUE(cd.report.converged) << cd.report.message;
  for (const auto& name : free) {
    const auto& a = sens.report.parameter(name);
    const auto& b = cd.report.parameter(name);
    ASSERT_GT(b.standard_error, 0.0) << name;
    EXPECT_LE(std::abs(a.value - b.value), 1e-3 * b.standard_error) << name << ": " << a.value << " vs " << b.value;
    EXPECT_NEAR(a.standard_error, b.standard_error, 2e-4 * b.standard_error) << name;  // measured <= 8e-5
  }
  EXPECT_NEAR(sens.report.final_cost, cd.report.final_cost, 1e-7 * cd.report.final_cost);
  EXPECT_GT(sens.effort.sensitivity_solves, 0);
  EXPECT_EQ(cd.effort.sensitivity_solves, 0);
}

}  // namespace
}  // namespace millkin::pbm
