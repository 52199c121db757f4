// The O(N) geometric-recurrence path for b (geometric_breakage.hpp) against the dense O(N^2) path: detection on
// Austin b over geometric grids (normalised, non-normalised, one-sequence cases), refusal of every other b, and
// b v, the Newton solves, the right-hand side and whole solves equal to round-off.
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "pbm/breakage_distribution.hpp"
#include "pbm/kinetics.hpp"
#include "pbm/solver.hpp"
#include "pbm/structured_linear_solver.hpp"
#include "test_problems.hpp"

namespace millkin::pbm {
namespace {

struct Case {
  std::size_t n;
  double ratio;
  AustinDistributionParams dist;
};

std::vector<Case> austin_cases() {
  std::vector<Case> cases;
  for (std::size_t n : {6, 7, 13, 30, 97, 240, 1000}) {
    const double ratio = std::pow(2.0, 12.0 / static_cast<double>(n - 1));
    cases.push_back({n, ratio, {0.6, 1.0, 3.5, 0.0}});   // the examples' B
    cases.push_back({n, ratio, {0.3, 0.7, 2.0, -0.1}});  // non-normalised: phi_j varies by column
  }
  cases.push_back({40, std::sqrt(2.0), {1.0, 1.2, 3.0, 0.0}});  // phi = 1: one geometric sequence
  cases.push_back({40, std::sqrt(2.0), {0.5, 2.0, 2.0, 0.0}});  // gamma = beta: one geometric sequence
  return cases;
}

Eigen::VectorXd random_vector(Eigen::Index n, std::mt19937& rng, double lo, double hi) {
  std::uniform_real_distribution<double> u(lo, hi);
  Eigen::VectorXd v(n);
  for (auto& x : v) x = u(rng);
  return v;
}

Eigen::MatrixXd normalised_columns(Eigen::MatrixXd b) {
  for (Eigen::Index j = 0; j + 1 < b.cols(); ++j) b.col(j) /= b.col(j).sum();
  return b;
}

TEST(GeometricBreakage, DetectedForAustinBOnGeometricGrids) {
  for (const Case& c : austin_cases()) {
    const SizeGrid grid = SizeGrid::geometric(4e-3, c.ratio, c.n);
    const Eigen::MatrixXd b = normalised_columns(austin_breakage_matrix(c.dist, grid));
    const auto g = GeometricBreakage::detect(b);
    ASSERT_TRUE(g.has_value()) << "N = " << c.n << " phi " << c.dist.phi << " delta " << c.dist.delta;
    const bool one_sequence = c.dist.phi == 1.0 || c.dist.gamma == c.dist.beta;
    EXPECT_EQ(g->terms(), one_sequence ? 1 : 2) << "N = " << c.n;
    if (!one_sequence) {  // the rho's are r^-gamma and r^-beta
      EXPECT_NEAR(g->rho(0), std::pow(c.ratio, -c.dist.gamma), 1e-12);
      EXPECT_NEAR(g->rho(1), std::pow(c.ratio, -c.dist.beta), 1e-12);
    }
    // The fitted matrix stands for b: every entry within the fit tolerance, columns summing to 1.
    const Eigen::MatrixXd fitted = g->matrix();
    EXPECT_LE((fitted - b).cwiseAbs().maxCoeff(), 1e-12) << "N = " << c.n;
    for (Eigen::Index j = 0; j + 1 < fitted.cols(); ++j) EXPECT_NEAR(fitted.col(j).sum(), 1.0, 1e-14);
  }
}

TEST(GeometricBreakage, RefusesAnyOtherB) {
  std::mt19937 rng(7);
  for (Eigen::Index n : {6, 30, 240}) {
    // Random strictly lower triangular b with unit columns.
    Eigen::MatrixXd random = Eigen::MatrixXd::Zero(n, n);
    for (Eigen::Index j = 0; j + 1 < n; ++j)
      random.col(j).tail(n - 1 - j) = random_vector(n - 1 - j, rng, 0.01, 1.0);
    EXPECT_FALSE(GeometricBreakage::detect(normalised_columns(random)).has_value()) << "random, N = " << n;

    // Austin b with one entry above the sink moved by 1e-9 (and its sink entry by the opposite amount), in a
    // column with at least three entries above the sink (two or fewer are always fitted exactly by the
    // column's own alpha's, and the recurrence is then exact for that column too).
    const SizeGrid grid = SizeGrid::geometric(4e-3, std::pow(2.0, 12.0 / static_cast<double>(n - 1)), n);
    Eigen::MatrixXd nudged = austin_breakage_matrix({}, grid);
    const Eigen::Index j = std::min(n / 3, n - 5), i = std::min(j + 3, n - 2);
    nudged(i, j) += 1e-9;
    nudged(n - 1, j) -= 1e-9;
    EXPECT_TRUE(GeometricBreakage::detect(normalised_columns(austin_breakage_matrix({}, grid))).has_value());
    EXPECT_FALSE(GeometricBreakage::detect(normalised_columns(nudged)).has_value()) << "nudged, N = " << n;
  }
  // Austin b on a grid whose ratio changes halfway: b_ij no longer depends on i - j alone.
  std::vector<double> upper = {4e-3};
  for (int i = 1; i < 30; ++i) upper.push_back(upper.back() / (i < 15 ? std::sqrt(2.0) : 2.0));
  const Eigen::MatrixXd mixed = austin_breakage_matrix({}, SizeGrid::from_upper_sizes(upper));
  EXPECT_FALSE(GeometricBreakage::detect(normalised_columns(mixed)).has_value());
  // Fewer than 6 classes: nothing to gain, never detected.
  EXPECT_FALSE(GeometricBreakage::detect(austin_breakage_matrix({}, SizeGrid::geometric(4e-3, 2.0, 5))).has_value());
}

TEST(GeometricBreakage, ProductAndNewtonSolveEqualTheDensePath) {
  std::mt19937 rng(11);
  for (const Case& c : austin_cases()) {
    const SizeGrid grid = SizeGrid::geometric(4e-3, c.ratio, c.n);
    const auto g = GeometricBreakage::detect(normalised_columns(austin_breakage_matrix(c.dist, grid)));
    ASSERT_TRUE(g.has_value());
    const Eigen::MatrixXd b = g->matrix();
    const auto n = static_cast<Eigen::Index>(c.n);
    for (int trial = 0; trial < 5; ++trial) {
      const Eigen::VectorXd v = random_vector(n, rng, -1.0, 1.0);
      const Eigen::VectorXd dense = b.triangularView<Eigen::StrictlyLower>() * v;
      Eigen::VectorXd fast(n);
      g->multiply(v.data(), fast.data());
      EXPECT_LE((fast - dense).cwiseAbs().maxCoeff(), 1e-14 * v.cwiseAbs().sum()) << "b v, N = " << c.n;

      // (I - gamma (b - I) diag(k)) z = r over stiff and mild gamma k.
      const double gamma = std::pow(10.0, std::uniform_real_distribution<double>(-3.0, 2.0)(rng));
      Eigen::VectorXd k = random_vector(n, rng, 0.0, 3.0);
      k[n - 1] = 0.0;
      const Eigen::VectorXd r = random_vector(n, rng, -1.0, 1.0);
      Eigen::MatrixXd L = -gamma * b.triangularView<Eigen::StrictlyLower>().toDenseMatrix() * k.asDiagonal();
      L.diagonal() = (1.0 + gamma * k.array()).matrix();
      const Eigen::VectorXd z_dense = L.triangularView<Eigen::Lower>().solve(r);
      Eigen::VectorXd z = r;
      g->solve_lower(gamma, k.data(), z.data(), z.data());
      EXPECT_LE((z - z_dense).cwiseAbs().maxCoeff(), 1e-12 * std::max(1.0, z_dense.cwiseAbs().maxCoeff()))
          << "solve, N = " << c.n << " gamma " << gamma;
    }
  }
}

TEST(GeometricBreakage, RightHandSideAndSolvesEqualTheGeneralPath) {
  std::mt19937 rng(3);
  for (std::size_t n : {13, 30, 240}) {
    const Problem base = testing::austin_problem(n, nullptr, std::pow(2.0, 12.0 / static_cast<double>(n - 1)), 4e-3);
    const Problem fast = testing::with_effectiveness(base, testing::power_law(base, 1.5, 1.0));
    ASSERT_TRUE(fast.b_recurrence.has_value()) << "make_problem should find the recurrence, N = " << n;
    Problem general = fast;
    general.b_recurrence.reset();
    for (int trial = 0; trial < 10; ++trial) {
      Eigen::VectorXd m = random_vector(static_cast<Eigen::Index>(n), rng, 0.0, 1.0);
      m /= m.sum();
      Eigen::VectorXd d_fast, d_general;
      pbm_rhs(fast, m, d_fast);
      pbm_rhs(general, m, d_general);
      EXPECT_LE((d_fast - d_general).cwiseAbs().maxCoeff(), 1e-13 * std::max(1.0, d_general.cwiseAbs().maxCoeff()));
      StructuredJacobian J;
      ASSERT_TRUE(evaluate_structured_jacobian(fast, m, J));
      Eigen::VectorXd z_fast = d_general, z_general = d_general;
      solve_newton_lower(fast, 0.7, J.k, z_fast);
      solve_newton_lower(general, 0.7, J.k, z_general);
      EXPECT_LE((z_fast - z_general).cwiseAbs().maxCoeff(), 1e-13 * std::max(1.0, z_general.cwiseAbs().maxCoeff()));
    }
    SolverOptions o;
    o.rtol = 1e-10;
    o.atol = 1e-14;
    const std::vector<double> times = {0.5, 2, 10, 40};
    const Solution s_fast = solve(fast, times, o), s_general = solve(general, times, o);
    EXPECT_LE((s_fast.m - s_general.m).cwiseAbs().maxCoeff(), 1e-9) << "N = " << n;
    EXPECT_LE(std::abs(s_fast.m.col(3).sum() - 1.0), 1e-12);
  }
}

}  // namespace
}  // namespace millkin::pbm
