// Mass conservation, non-negativity and the extremes of issue 2 §3: each solved to tolerance or refused,
// never NaN.
#include <cmath>

#include <gtest/gtest.h>

#include "pbm/solver.hpp"
#include "test_problems.hpp"

namespace millkin::pbm {
namespace {

using testing::austin_problem;
using testing::power_law;
using testing::with_effectiveness;
using testing::with_m0;

std::vector<double> log_times(double first, double last, int count) {
  std::vector<double> t;
  for (int k = 0; k < count; ++k) t.push_back(first * std::pow(last / first, k / double(count - 1)));
  return t;
}

void expect_physical(const Solution& s) {
  ASSERT_TRUE(s.m.allFinite());
  ASSERT_TRUE(s.F.allFinite());
  EXPECT_LE(s.mass_balance_error, 1e-10);
  EXPECT_GE(s.min_mass, -1e-14);
}

TEST(Conservation, MassBalanceAndNonNegativityAllAlong) {
  const Problem base = austin_problem(30);
  const Problem p = with_effectiveness(base, power_law(base, 1.5, 1.0));
  const Solution s = solve(p, log_times(1e-3, 1e3, 200));
  expect_physical(s);
  for (Eigen::Index t = 0; t < s.m.cols(); ++t) EXPECT_NEAR(s.m.col(t).sum(), 1.0, 1e-10);
}

// CVODE's inequality constraints keep its steps >= 0; the outputs between steps (interpolated) too. The second
// case grinds everything into the sink, where the emptied classes' interpolants dip below zero by round-off.
TEST(Conservation, ConstraintsKeepEveryOutputNonNegativeAndAgreeWithTheProjection) {
  const Problem grinding = with_effectiveness(austin_problem(30), power_law(austin_problem(30), 1.5, 1.0));
  const Problem to_the_sink = with_effectiveness(austin_problem(16), power_law(austin_problem(16), 1.0, 1.0));
  for (const auto& [p, times] : {std::pair{grinding, log_times(1e-3, 1e3, 200)},
                                 std::pair{to_the_sink, log_times(1e-2, 1e7, 200)}}) {
    SolverOptions constrained;
    constrained.positivity = Positivity::Constraints;
    const Solution s = solve(p, times, constrained);
    ASSERT_TRUE(s.m.allFinite());
    EXPECT_GE(s.m.minCoeff(), 0.0);
    EXPECT_LE(s.mass_balance_error, 1e-6);  // no projection: BDF keeps sum m to about the tolerance
    EXPECT_LE((s.m - solve(p, times).m).cwiseAbs().maxCoeff(), 1e-5);
  }
}

TEST(Extremes, TwoClasses) {
  const Problem base = austin_problem(2);
  const Problem p = with_effectiveness(base, power_law(base, 2.0, 1.0));
  const Solution s = solve(p, {0.5, 5.0, 500.0});
  expect_physical(s);
  // With N = 2 the power law is s_1 = m_1 + (x_2/x_1) m_2 and k_1 = S_1 s_1^2: check against a direct RK4.
  const double S1 = p.S[0], w = p.grid.representative(1) / p.grid.representative(0);
  double m1 = 1.0, t = 0.0;
  auto f = [&](double y) { return -S1 * std::pow(y + w * (1.0 - y), 2.0) * y; };
  const double h = 1e-4;
  while (t < 0.5 - 1e-12) {
    const double k1 = f(m1), k2 = f(m1 + 0.5 * h * k1), k3 = f(m1 + 0.5 * h * k2), k4 = f(m1 + h * k3);
    m1 += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
    t += h;
  }
  EXPECT_NEAR(s.m(0, 0), m1, 1e-7);
}

TEST(Extremes, FourHundredClasses) {
  const Problem base = austin_problem(400, nullptr, std::pow(2.0, 1.0 / 16.0), 10e-3);
  const std::vector<double> times = {1.0, 10.0, 100.0};
  const Solution linear = solve(base, times);
  expect_physical(linear);
  SolverOptions cvode;
  cvode.method = Method::Cvode;
  cvode.rtol = 1e-9;
  cvode.atol = 1e-14;
  const Solution peer = solve(base, times, cvode);
  EXPECT_LE((linear.m - peer.m).cwiseAbs().maxCoeff(), 1e-6) << linear.stats.method;
  const Solution nonlinear = solve(with_effectiveness(base, power_law(base, 1.0, 1.0)), times);
  expect_physical(nonlinear);
}

TEST(Extremes, RateRatioAboveTenToTheTwelve) {
  const std::size_t n = 12;
  const SizeGrid g = SizeGrid::geometric(2e-3, std::sqrt(2.0), n);
  std::vector<double> table;
  for (std::size_t i = 0; i + 1 < n; ++i) table.push_back(1e6 * std::pow(1e-13, double(i) / double(n - 2)));
  const Problem base = make_problem(g, tabulated_rates(table, g), austin_problem(n).b, nullptr, testing::feed_in_class(n, 0));
  EXPECT_GE(base.S.head(n - 1).maxCoeff() / base.S.head(n - 1).minCoeff(), 1e12);
  const std::vector<double> times = {1e-6, 1e-2, 1.0, 1e3, 1e6};
  const Solution exact = solve(base, times);
  expect_physical(exact);
  SolverOptions cvode;
  cvode.method = Method::Cvode;
  cvode.rtol = 1e-10;
  cvode.atol = 1e-16;
  const Solution peer = solve(base, times, cvode);
  EXPECT_LE(testing::max_relative_error(peer.m, exact.m, 1e-8), 1e-6);
  expect_physical(solve(with_effectiveness(base, power_law(base, 2.0, 1.0)), times));
}

TEST(Extremes, KappaAndOmegaOverTheirRangesAgreeWithDifferenceQuotientPeer) {
  const Problem base = austin_problem(16);
  for (double kappa : {-4.0, -2.0, 2.0, 4.0})
    for (double omega : {0.5, 1.5, 3.0}) {
      SCOPED_TRACE("kappa " + std::to_string(kappa) + " omega " + std::to_string(omega));
      const Problem p = with_effectiveness(base, power_law(base, kappa, omega));
      SolverOptions o;
      o.rtol = 1e-9;
      o.atol = 1e-13;
      const Solution analytic = solve(p, {1.0, 10.0, 100.0}, o);
      expect_physical(analytic);
      o.jacobian = JacobianKind::DifferenceQuotient;
      const Solution dq = solve(p, {1.0, 10.0, 100.0}, o);
      EXPECT_LE((analytic.m - dq.m).cwiseAbs().maxCoeff(), 1e-6);
    }
}

TEST(Extremes, IntegrationToSteadyStateEndsInTheSink) {
  const Problem base = austin_problem(16);
  const Solution linear = solve(base, {1e6});
  EXPECT_NEAR(linear.m(15, 0), 1.0, 1e-10);
  const Solution nonlinear = solve(with_effectiveness(base, power_law(base, 1.0, 1.0)), {1e4, 1e7});
  expect_physical(nonlinear);
  EXPECT_NEAR(nonlinear.m(15, 1), 1.0, 1e-8);
}

TEST(Extremes, EmptyClassesAndAllMassInTheSink) {
  const Problem base = austin_problem(12);
  Eigen::VectorXd m0 = Eigen::VectorXd::Zero(12);
  m0[2] = 0.5;
  m0[7] = 0.5;
  const Problem gaps = with_effectiveness(with_m0(base, m0), power_law(base, 1.0, 1.0));
  expect_physical(solve(gaps, {0.1, 1.0, 10.0}));
  const Problem sink = with_effectiveness(with_m0(base, testing::feed_in_class(12, 11)), power_law(base, 1.0, 1.0));
  const Solution s = solve(sink, {1.0, 100.0});
  expect_physical(s);
  EXPECT_EQ(s.m(11, 1), 1.0);
  EXPECT_EQ(solve(with_m0(base, testing::feed_in_class(12, 11)), {5.0}).m(11, 0), 1.0);
}

TEST(Extremes, FloorGuardIsReported) {
  // kappa = -4, omega = 3, all mass in the sink: s_1 = (x_N/x_1)^3 ~ 1e-8 < floor 1e-6.
  const Problem base = austin_problem(16);
  const Problem p = with_effectiveness(with_m0(base, testing::feed_in_class(16, 15)), power_law(base, -4.0, 3.0));
  const Solution s = solve(p, {1.0});
  EXPECT_TRUE(s.floor_hit);
  EXPECT_TRUE(s.F.allFinite());
  EXPECT_NEAR(s.F(0, 0), std::pow(kDefaultFloor, -4.0), 1e-6 * std::pow(kDefaultFloor, -4.0));
  const Solution ordinary = solve(with_effectiveness(base, power_law(base, 1.0, 1.0)), {1.0});
  EXPECT_FALSE(ordinary.floor_hit);
}

TEST(Extremes, TooFewStepsIsAClearErrorNamingCvode) {
  const Problem base = austin_problem(16);
  SolverOptions o;
  o.max_steps = 5;
  try {
    solve(with_effectiveness(base, power_law(base, 1.0, 1.0)), {100.0}, o);
    FAIL() << "expected a solver error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("CVode"), std::string::npos) << e.what();
  }
}

TEST(Cancellation, CancelledContextStopsTheSolve) {
  const Problem base = austin_problem(8);
  std::atomic<bool> cancel{true};
  const JobContext ctx({}, &cancel);
  EXPECT_THROW(solve(with_effectiveness(base, power_law(base, 1.0, 1.0)), {1.0, 2.0}, {}, ctx), Cancelled);
  EXPECT_THROW(solve(base, {1.0}, {}, ctx), Cancelled);
}

}  // namespace
}  // namespace millkin::pbm

namespace millkin::pbm {
namespace {

TEST(LinearSolvers, EachSolvesToToleranceAgainstATightReference) {
  const Problem base = testing::austin_problem(40);
  const Problem p = testing::with_effectiveness(base, testing::power_law(base, 1.5, 1.2));
  const std::vector<double> times = {1.0, 10.0, 100.0};
  SolverOptions o;
  o.rtol = 1e-12;
  o.atol = 1e-16;
  o.linear_solver = LinearSolver::SundialsDense;
  const Solution reference = solve(p, times, o);
  o.rtol = 1e-9;
  o.atol = 1e-13;
  for (const auto ls : {LinearSolver::SundialsDense, LinearSolver::Structured, LinearSolver::EigenLU}) {
    o.linear_solver = ls;
    const Solution s = solve(p, times, o);
    EXPECT_LE((s.m - reference.m).cwiseAbs().maxCoeff(), 1e-7) << s.stats.linear_solver;
  }
  o.linear_solver = LinearSolver::Auto;
  EXPECT_EQ(solve(p, {1.0}, o).stats.linear_solver, "structured");
  o.jacobian = JacobianKind::DifferenceQuotient;
  EXPECT_EQ(solve(p, {1.0}, o).stats.linear_solver, "sundials-dense");
}

}  // namespace
}  // namespace millkin::pbm
