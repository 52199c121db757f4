// The exact LTINV path (Reid / matrix exponential) against closed forms and against CVODE (method.md §2.3).
#include <cmath>

#include <gtest/gtest.h>

#include "pbm/solver.hpp"
#include "test_problems.hpp"

namespace millkin::pbm {
namespace {

using testing::austin_problem;
using testing::max_relative_error;

TEST(ExactSolver, TwoClassesIsASingleExponential) {
  const SizeGrid g = SizeGrid::geometric(1e-3, 2.0, 2);
  Eigen::MatrixXd b = Eigen::MatrixXd::Zero(2, 2);
  b(1, 0) = 1.0;
  const Problem p = make_problem(g, Eigen::Vector2d(0.7, 0.0), b, nullptr, Eigen::Vector2d(1.0, 0.0));
  const Solution s = solve(p, {0.0, 0.5, 3.0});
  EXPECT_EQ(s.stats.method, "exact-reid");
  for (int t = 0; t < 3; ++t) EXPECT_NEAR(s.m(0, t), std::exp(-0.7 * s.times[static_cast<std::size_t>(t)]), 1e-15);
}

// The same linear problem through CVODE instead of the exact path.
Solution solved_by_cvode(const Problem& p, const std::vector<double>& times, double rtol, double atol) {
  SolverOptions forced;
  forced.method = Method::Cvode;
  forced.rtol = rtol;
  forced.atol = atol;
  return solve(p, times, forced);
}

TEST(ExactSolver, ReidAgreesWithCvodeAtTightTolerance) {
  const Problem p = austin_problem(20);
  const std::vector<double> times = {0.1, 0.5, 1, 2, 5, 10, 20, 50};
  const Solution exact = solve(p, times);
  ASSERT_EQ(exact.stats.method, "exact-reid");
  const Solution cvode = solved_by_cvode(p, times, 1e-10, 1e-16);
  ASSERT_EQ(cvode.stats.method, "cvode-bdf");
  // Relative error in every class above 1e-8 of the mass (below that the absolute tolerance governs).
  EXPECT_LE(max_relative_error(cvode.m, exact.m, 1e-8), 1e-7);
}

// CVODE steps past the outputs and interpolates them (cvode_solver.cpp): dense outputs, far more than the steps,
// are as accurate as the tolerance asks and stay on the simplex.
TEST(ExactSolver, CvodeOutputsBetweenItsStepsMatchReidToTheTolerance) {
  const Problem p = austin_problem(20);
  std::vector<double> times;
  for (int k = 1; k <= 1000; ++k) times.push_back(0.05 * k);  // to t = 50
  const Solution exact = solve(p, times);
  ASSERT_EQ(exact.stats.method, "exact-reid");
  const Solution cvode = solved_by_cvode(p, times, 1e-8, 1e-14);
  ASSERT_EQ(cvode.stats.method, "cvode-bdf");
  EXPECT_LT(cvode.stats.steps, static_cast<long>(times.size()));  // outputs fall between steps, not stepped to
  // Measured 2.9e-6 (8.3e-7 while CVODE kept its step unless it could grow 1.5×: the steps that grow by less
  // cost the smallest classes' relative accuracy on this linear problem, which Auto solves exactly anyway;
  // `pbm-bench precision` has both settings' work against error, docs/pbm.md).
  EXPECT_LE(max_relative_error(cvode.m, exact.m, 1e-6), 5e-6)
      << cvode.stats.steps << " steps";
  EXPECT_GE(cvode.m.minCoeff(), 0.0);
  for (Eigen::Index t = 0; t < cvode.m.cols(); ++t) EXPECT_NEAR(cvode.m.col(t).sum(), 1.0, 1e-14);
}

TEST(ExactSolver, EqualRatesFallBackToTheMatrixExponential) {
  // Classes 1 and 2 share a rate: Reid's 1/(S_i - S_j) is singular; the confluent closed form for
  // dm1 = -S m1, dm2 = -S m2 + S m1 (b_21 = 1 - b_31) is m2 = (m2(0) + b21 S t m1(0)) e^{-St}.
  const SizeGrid g = SizeGrid::geometric(1e-3, 2.0, 3);
  Eigen::MatrixXd b = Eigen::MatrixXd::Zero(3, 3);
  b(1, 0) = 0.4;
  b(2, 0) = 0.6;
  b(2, 1) = 1.0;
  const double S = 1.3;
  const Problem p = make_problem(g, Eigen::Vector3d(S, S, 0.0), b, nullptr, Eigen::Vector3d(0.8, 0.2, 0.0));
  const Solution s = solve(p, {0.0, 0.7, 4.0});
  EXPECT_EQ(s.stats.method, "exact-matrix-exponential");
  for (int k = 0; k < 3; ++k) {
    const double t = s.times[static_cast<std::size_t>(k)];
    EXPECT_NEAR(s.m(0, k), 0.8 * std::exp(-S * t), 1e-14);
    EXPECT_NEAR(s.m(1, k), (0.2 + 0.4 * S * t * 0.8) * std::exp(-S * t), 1e-14);
    EXPECT_NEAR(s.m.col(k).sum(), 1.0, 1e-14);
  }
}

TEST(ExactSolver, KappaZeroIsRoutedToTheExactPath) {
  const Problem base = austin_problem(10);
  const Problem p = testing::with_effectiveness(base, testing::power_law(base, 0.0, 1.5));
  EXPECT_TRUE(p.is_linear());
  const Solution s = solve(p, {1.0, 2.0});
  EXPECT_EQ(s.stats.method, "exact-reid");
  EXPECT_EQ(s.stats.steps, 0);
}

TEST(ExactSolver, ExactMethodRefusesANonLinearProblem) {
  const Problem base = austin_problem(6);
  const Problem p = testing::with_effectiveness(base, testing::power_law(base, 1.0, 1.0));
  SolverOptions o;
  o.method = Method::Exact;
  EXPECT_THROW(solve(p, {1.0}, o), std::invalid_argument);
}

}  // namespace
}  // namespace millkin::pbm
