// Size grid, Austin S and B: definitions of method.md §1 and §2.1.
#include <cmath>

#include <gtest/gtest.h>

#include "pbm/breakage_distribution.hpp"
#include "pbm/breakage_rate.hpp"
#include "pbm/grid.hpp"

namespace millkin::pbm {
namespace {

TEST(SizeGrid, GeometricSeriesAndRepresentativeSizes) {
  const SizeGrid g = SizeGrid::geometric(4e-3, std::sqrt(2.0), 5);
  ASSERT_EQ(g.size(), 5u);
  EXPECT_DOUBLE_EQ(g.upper(4), 4e-3 / 4.0);
  EXPECT_NEAR(g.representative(0), std::sqrt(4e-3 * 4e-3 / std::sqrt(2.0)), 1e-18);
  EXPECT_NEAR(g.representative(4), g.upper(4) / std::pow(2.0, 0.25), 1e-18);  // sink: u_N / sqrt(r)
}

TEST(SizeGrid, ExplicitUpperSizesMustDecrease) {
  const SizeGrid g = SizeGrid::from_upper_sizes({1e-3, 5e-4, 2e-4});
  EXPECT_NEAR(g.representative(1), std::sqrt(5e-4 * 2e-4), 1e-18);
  EXPECT_NEAR(g.representative(2), 2e-4 / std::sqrt(2.5), 1e-18);
  EXPECT_THROW(SizeGrid::from_upper_sizes({1e-3, 1e-3}), std::invalid_argument);
  EXPECT_THROW(SizeGrid::from_upper_sizes({1e-3}), std::invalid_argument);
  EXPECT_THROW(SizeGrid::geometric(1e-3, 1.0, 4), std::invalid_argument);
}

TEST(BreakageRate, AustinFormAndSinkIsZero) {
  const SizeGrid g = SizeGrid::geometric(2e-3, 2.0, 4);
  AustinRateParams p;
  p.A = 0.5;
  p.alpha = 1.2;
  p.mu = 1e-3;
  p.Lambda = 2.5;
  const Eigen::VectorXd S = austin_rates(p, g);
  const double x = g.representative(1);
  EXPECT_NEAR(S[1], 0.5 * std::pow(x / 1e-3, 1.2) / (1.0 + std::pow(x / 1e-3, 2.5)), 1e-15);
  EXPECT_EQ(S[3], 0.0);
  EXPECT_THROW(tabulated_rates({1.0, -1.0, 0.0}, SizeGrid::geometric(1e-3, 2.0, 3)), std::invalid_argument);
  EXPECT_EQ(tabulated_rates({1.0, 2.0}, SizeGrid::geometric(1e-3, 2.0, 3))[2], 0.0);
}

TEST(BreakageDistribution, AustinColumnsSumToOneAndFollowB) {
  const SizeGrid g = SizeGrid::geometric(2e-3, std::sqrt(2.0), 12);
  AustinDistributionParams p;
  p.phi = 0.6;
  p.gamma = 1.0;
  p.beta = 3.5;
  const Eigen::MatrixXd b = austin_breakage_matrix(p, g);
  EXPECT_TRUE(breakage_matrix_problems(b).empty());
  for (Eigen::Index j = 0; j + 1 < 12; ++j) EXPECT_NEAR(b.col(j).sum(), 1.0, 1e-15);
  // b_{j+2,j} = B_{j+2,j} - B_{j+3,j}, B(y) = phi y^gamma + (1-phi) y^beta, y = u_i / u_{j+1}.
  const double y2 = g.upper(3) / g.upper(2), y3 = g.upper(4) / g.upper(2);
  EXPECT_NEAR(b(3, 1), austin_cumulative_breakage(0.6, 1.0, 3.5, y2) - austin_cumulative_breakage(0.6, 1.0, 3.5, y3), 1e-15);
  // Sink row takes the rest: b_{N,j} = B_{N,j}.
  EXPECT_NEAR(b(11, 0), austin_cumulative_breakage(0.6, 1.0, 3.5, g.upper(11) / g.upper(1)), 1e-15);
}

TEST(BreakageDistribution, NonNormalisedPhiVariesWithClass) {
  const SizeGrid g = SizeGrid::geometric(2e-3, 2.0, 6);
  AustinDistributionParams p;
  p.phi = 0.5;
  p.delta = 0.2;
  EXPECT_NEAR(austin_phi(p, g, 3), 0.5 * std::pow(8.0, 0.2), 1e-15);
  const Eigen::MatrixXd b = austin_breakage_matrix(p, g);
  EXPECT_TRUE(breakage_matrix_problems(b).empty());
  p.delta = 2.0;  // phi_j grows past 1
  EXPECT_THROW(austin_breakage_matrix(p, g), std::invalid_argument);
}

TEST(BreakageDistribution, MatrixChecksNameTheColumn) {
  Eigen::MatrixXd b = Eigen::MatrixXd::Zero(3, 3);
  b(1, 0) = 0.5;
  b(2, 0) = 0.5 + 1e-11;
  b(2, 1) = 1.0;
  const auto problems = breakage_matrix_problems(b);
  ASSERT_EQ(problems.size(), 1u);
  EXPECT_NE(problems[0].find("column 0"), std::string::npos);
  b(2, 0) = 0.5;
  b(0, 1) = 0.1;  // above the diagonal
  EXPECT_FALSE(breakage_matrix_problems(b).empty());
}

}  // namespace
}  // namespace millkin::pbm
