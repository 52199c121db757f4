// Analytic Jacobians (effectiveness factors and the PBM right-hand side) against central differences.
#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include <gtest/gtest.h>

#include "pbm/bounded_effectiveness.hpp"
#include "pbm/kinetics.hpp"
#include "pbm/tabulated_effectiveness.hpp"
#include "test_problems.hpp"

namespace millkin::pbm {
namespace {

Eigen::VectorXd random_composition(std::size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.01, 1.0);
  Eigen::VectorXd m(static_cast<Eigen::Index>(n));
  for (auto& v : m) v = u(rng);
  return m / m.sum();
}

Eigen::MatrixXd central_difference(const std::function<Eigen::VectorXd(const Eigen::VectorXd&)>& f,
                                   const Eigen::VectorXd& m, double h) {
  const Eigen::VectorXd f0 = f(m);
  Eigen::MatrixXd J(f0.size(), m.size());
  for (Eigen::Index q = 0; q < m.size(); ++q) {
    Eigen::VectorXd up = m, down = m;
    up[q] += h;
    down[q] -= h;
    J.col(q) = (f(up) - f(down)) / (2 * h);
  }
  return J;
}

void expect_jacobians_agree(const Problem& p, const Eigen::VectorXd& m, double tolerance) {
  auto F_of = [&](const Eigen::VectorXd& x) {
    Eigen::VectorXd F;
    p.F->evaluate(x, F);
    return F;
  };
  Eigen::MatrixXd dF;
  p.F->jacobian(m, dF);
  const Eigen::MatrixXd dF_fd = central_difference(F_of, m, 1e-6);
  const double scale_F = std::max(1.0, dF_fd.cwiseAbs().maxCoeff());
  EXPECT_LE((dF - dF_fd).cwiseAbs().maxCoeff() / scale_F, tolerance) << p.F->name() << " dF";

  Eigen::VectorXd a, c;
  if (p.F->rank_one_jacobian(m, a, c)) {
    EXPECT_LE((a * c.transpose() - dF).cwiseAbs().maxCoeff() / scale_F, 1e-12);
  }

  auto rhs = [&](const Eigen::VectorXd& x) {
    Eigen::VectorXd d;
    pbm_rhs(p, x, d);
    return d;
  };
  Eigen::MatrixXd J;
  pbm_jacobian(p, m, J);
  const Eigen::MatrixXd J_fd = central_difference(rhs, m, 1e-6);
  const double scale_J = std::max(1.0, J_fd.cwiseAbs().maxCoeff());
  EXPECT_LE((J - J_fd).cwiseAbs().maxCoeff() / scale_J, tolerance) << p.F->name() << " J";
}

TEST(Jacobian, PowerLawAcrossKappaAndOmega) {
  const Problem base = testing::austin_problem(12);
  for (double kappa : {-4.0, -1.0, 0.5, 2.0, 4.0})
    for (double omega : {0.0, 1.0, 3.0}) {
      SCOPED_TRACE("kappa " + std::to_string(kappa) + " omega " + std::to_string(omega));
      expect_jacobians_agree(testing::with_effectiveness(base, testing::power_law(base, kappa, omega)),
                             random_composition(12, 7), 1e-6);
    }
}

TEST(Jacobian, SaturatingForm) {
  const Problem base = testing::austin_problem(10);
  auto F = std::make_shared<SaturatingEffectiveness>(base.grid.representative_sizes(), 2.5, 1.2);
  expect_jacobians_agree(testing::with_effectiveness(base, F), random_composition(10, 3), 1e-6);
}

TEST(Jacobian, SplitPowerLawAcrossKappaAndBothExponents) {
  const Problem base = testing::austin_problem(12);
  for (double kappa : {-2.0, 0.7, 3.0})
    for (const auto& [omega_a, omega_d] : {std::pair{0.0, 2.0}, std::pair{1.5, 0.3}, std::pair{3.0, 3.0}}) {
      SCOPED_TRACE("kappa " + std::to_string(kappa) + " omega_a " + std::to_string(omega_a) + " omega_d " +
                   std::to_string(omega_d));
      auto F = std::make_shared<SplitPowerLawEffectiveness>(base.grid.representative_sizes(), kappa, omega_a, omega_d);
      expect_jacobians_agree(testing::with_effectiveness(base, F), random_composition(12, 11), 1e-6);
    }
}

TEST(Jacobian, TabulatedInverseDistanceAndFinesFraction) {
  const std::size_t n = 6;
  const Problem base = testing::austin_problem(n);
  std::vector<TabulatedPoint> points;
  for (unsigned k = 0; k < 4; ++k) {
    const Eigen::VectorXd c = random_composition(n, 10 + k), F = 0.5 + random_composition(n, 20 + k).array();
    points.push_back({{c.data(), c.data() + n}, {F.data(), F.data() + n}});
  }
  auto idw = std::make_shared<TabulatedEffectiveness>(n, points, TabulatedEffectiveness::Interpolation::InverseDistance);
  expect_jacobians_agree(testing::with_effectiveness(base, idw), random_composition(n, 99), 1e-6);
  auto fines = std::make_shared<TabulatedEffectiveness>(n, points, TabulatedEffectiveness::Interpolation::FinesFraction,
                                                        2.0, 2);
  // Inside a segment (not at a breakpoint, where the piecewise-linear F has a kink).
  Eigen::VectorXd m = random_composition(n, 99);
  const double phi = fines->fines_fraction(m);
  SCOPED_TRACE("fines fraction " + std::to_string(phi));
  expect_jacobians_agree(testing::with_effectiveness(base, fines), m, 1e-6);
}

// Bounds that clip F at m on some classes but not all: lo between the two smallest F below 1, hi between the
// two largest above 1 (where there are two), so no F lies within a difference step of a bound.
EffectivenessBounds bounds_clipping_some(const EffectivenessFactor& F, const Eigen::VectorXd& m) {
  Eigen::VectorXd values;
  F.evaluate(m, values);
  std::vector<double> below, above;
  for (double f : values) (f < 1.0 ? below : above).push_back(f);
  std::sort(below.begin(), below.end());
  std::sort(above.begin(), above.end());
  EffectivenessBounds b{0.0, std::numeric_limits<double>::infinity()};
  if (below.size() >= 2) b.lo = 0.5 * (below[0] + below[1]);
  if (above.size() >= 2 && above[above.size() - 2] > 1.0) b.hi = 0.5 * (above[above.size() - 2] + above.back());
  return b;
}

void expect_bounded_jacobians_agree(const Problem& base, std::shared_ptr<const EffectivenessFactor> F,
                                    const Eigen::VectorXd& m) {
  const auto bounded = std::make_shared<BoundedEffectiveness>(F, bounds_clipping_some(*F, m));
  const BoundMask clipped = bounded->active(m);
  SCOPED_TRACE(F->name() + ", bounds [" + std::to_string(bounded->bounds().lo) + ", " +
               std::to_string(bounded->bounds().hi) + "], " + std::to_string(clipped.count()) + " classes clipped");
  ASSERT_GE(clipped.count(), 1);  // the bound is active somewhere ...
  ASSERT_LT(clipped.count(), clipped.size() - 1);  // ... and some breaking classes keep their derivative
  Eigen::MatrixXd dF;
  bounded->jacobian(m, dF);
  for (Eigen::Index i = 0; i < clipped.size(); ++i)
    if (clipped[i]) {
      EXPECT_EQ(dF.row(i).cwiseAbs().maxCoeff(), 0.0) << "row " << i;
    }
  Eigen::VectorXd a, c, a_inner, c_inner;
  EXPECT_EQ(bounded->rank_one_jacobian(m, a, c), F->rank_one_jacobian(m, a_inner, c_inner));  // structure kept
  expect_jacobians_agree(testing::with_effectiveness(base, bounded), m, 1e-6);
}

TEST(Jacobian, BoundedFormsWithTheBoundActiveOnSomeClasses) {
  const std::size_t n = 12;
  const Problem base = testing::austin_problem(n);
  const auto& x = base.grid.representative_sizes();
  const Eigen::VectorXd m = random_composition(n, 7);
  expect_bounded_jacobians_agree(base, std::make_shared<PowerLawEffectiveness>(x, 2.0, 1.0), m);  // rank one
  expect_bounded_jacobians_agree(base, std::make_shared<PowerLawEffectiveness>(x, -2.0, 1.5), m);
  expect_bounded_jacobians_agree(base, std::make_shared<SplitPowerLawEffectiveness>(x, 3.0, 1.5, 0.3), m);
  expect_bounded_jacobians_agree(base, std::make_shared<SaturatingEffectiveness>(x, 2.5, 1.2), m);
  std::vector<TabulatedPoint> points;
  for (unsigned k = 0; k < 4; ++k) {
    const Eigen::VectorXd c = random_composition(n, 10 + k), F = 0.2 + 2.0 * random_composition(n, 20 + k).array() * n;
    points.push_back({{c.data(), c.data() + n}, {F.data(), F.data() + n}});
  }
  expect_bounded_jacobians_agree(
      base, std::make_shared<TabulatedEffectiveness>(n, points, TabulatedEffectiveness::Interpolation::InverseDistance), m);
  expect_bounded_jacobians_agree(
      base,
      std::make_shared<TabulatedEffectiveness>(n, points, TabulatedEffectiveness::Interpolation::FinesFraction, 2.0, 2),
      m);
}

TEST(TabulatedEffectiveness, ExactAtTablePointsAndLinearInFinesFraction) {
  const std::size_t n = 4;
  std::vector<TabulatedPoint> pts = {{{1, 0, 0, 0}, {1.0, 1.0, 1.0, 1.0}}, {{0.5, 0, 0.5, 0}, {0.6, 1.0, 1.3, 1.0}},
                                     {{0, 0, 1, 0}, {0.4, 1.0, 1.0, 1.0}}};
  TabulatedEffectiveness idw(n, pts, TabulatedEffectiveness::Interpolation::InverseDistance);
  Eigen::VectorXd F;
  idw.evaluate(Eigen::Vector4d(0.5, 0, 0.5, 0), F);
  EXPECT_DOUBLE_EQ(F[0], 0.6);
  TabulatedEffectiveness lin(n, pts, TabulatedEffectiveness::Interpolation::FinesFraction, 2.0, 2);
  lin.evaluate(Eigen::Vector4d(0.75, 0, 0.2, 0.05), F);  // phi = 0.25: halfway between 0 and 0.5
  EXPECT_NEAR(F[0], 0.8, 1e-15);
  EXPECT_NEAR(F[2], 1.15, 1e-15);
  lin.evaluate(Eigen::Vector4d(0, 0, 0, 1), F);  // phi = 1: the last point
  EXPECT_NEAR(F[0], 0.4, 1e-15);
}

TEST(PowerLaw, MonoBedHasUnitFactorAndCoarseAmongFinesDecelerates) {
  const Problem base = testing::austin_problem(8);
  const auto F = testing::power_law(base, 1.0, 1.0);
  Eigen::VectorXd values;
  F->evaluate(testing::feed_in_class(8, 3), values);
  EXPECT_NEAR(values[3], 1.0, 1e-15);
  Eigen::VectorXd binary = Eigen::VectorXd::Zero(8);
  binary[1] = 0.5;
  binary[6] = 0.5;
  F->evaluate(binary, values);
  EXPECT_LT(values[1], 1.0);
  EXPECT_GT(values[6], 1.0);
  // O(N) recurrences against the direct double sum.
  const auto& x = base.grid.representative_sizes();
  for (int i = 0; i < 8; ++i) {
    double s = 0.0;
    for (int q = 0; q < 8; ++q) s += (x[static_cast<std::size_t>(q)] / x[static_cast<std::size_t>(i)]) * binary[q];
    EXPECT_NEAR(values[i], s, 1e-14 * s);
  }
}

TEST(SplitPowerLaw, MonoBedHasUnitFactorAndTheDirectDoubleSum) {
  const std::size_t n = 8;
  const Problem base = testing::austin_problem(n);
  const auto& x = base.grid.representative_sizes();
  const double kappa = 1.3, omega_a = 0.6, omega_d = 1.9;
  const SplitPowerLawEffectiveness split(x, kappa, omega_a, omega_d);
  Eigen::VectorXd values;
  for (std::size_t i = 0; i < n; ++i) {
    split.evaluate(testing::feed_in_class(n, i), values);
    EXPECT_NEAR(values[static_cast<Eigen::Index>(i)], 1.0, 1e-15) << "mono bed of class " << i;
  }
  // O(N) recurrences against the direct double sum with W_iq = (x_q/x_i)^(omega_a if q < i else omega_d).
  const Eigen::VectorXd m = random_composition(n, 5);
  split.evaluate(m, values);
  for (std::size_t i = 0; i < n; ++i) {
    double s = 0.0;
    for (std::size_t q = 0; q < n; ++q) s += std::pow(x[q] / x[i], q < i ? omega_a : omega_d) * m[static_cast<Eigen::Index>(q)];
    EXPECT_NEAR(values[static_cast<Eigen::Index>(i)], std::pow(s, kappa), 1e-13 * std::pow(s, kappa)) << i;
  }
}

TEST(SplitPowerLaw, EqualExponentsIsThePowerLawAndSmallOnesTheTwoExponentLimit) {
  const std::size_t n = 10;
  const Problem base = testing::austin_problem(n);
  const auto& x = base.grid.representative_sizes();
  const Eigen::VectorXd m = random_composition(n, 8);
  Eigen::VectorXd split_F, power_F;
  SplitPowerLawEffectiveness(x, -1.7, 1.1, 1.1).evaluate(m, split_F);
  PowerLawEffectiveness(x, -1.7, 1.1).evaluate(m, power_F);
  EXPECT_LE((split_F - power_F).cwiseAbs().maxCoeff(), 1e-13);
  // omega -> 0 at fixed lambda = kappa omega: F_i -> exp(lambda_a sum_{q<i} m_q ln(x_q/x_i) + lambda_d sum_{q>i} ...),
  // the difference being O(omega) in ln F.
  const double lambda_a = 2.1, lambda_d = 2.9, omega = 1e-5;
  SplitPowerLawEffectiveness(x, lambda_a / omega, omega, omega * lambda_d / lambda_a).evaluate(m, split_F);
  for (std::size_t i = 0; i < n; ++i) {
    double log_F = 0.0;
    for (std::size_t q = 0; q < n; ++q)
      if (q != i) log_F += (q < i ? lambda_a : lambda_d) * m[static_cast<Eigen::Index>(q)] * std::log(x[q] / x[i]);
    EXPECT_NEAR(std::log(split_F[static_cast<Eigen::Index>(i)]), log_F, 1e-3) << i;
  }
  // Acceleration only from coarser neighbours, deceleration only from finer ones.
  Eigen::VectorXd binary = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(n));
  binary[2] = binary[6] = 0.5;
  SplitPowerLawEffectiveness(x, 1.0, 0.0, 1.0).evaluate(binary, split_F);
  EXPECT_LT(split_F[2], 1.0);
  EXPECT_DOUBLE_EQ(split_F[6], 1.0);  // omega_a = 0: coarser neighbours weigh as the class itself
}

TEST(SplitPowerLaw, FloorGuardWithNegativeKappa) {
  const Problem base = testing::austin_problem(6);
  const SplitPowerLawEffectiveness split(base.grid.representative_sizes(), -2.0, 1.0, 3.0, 1e-2);
  Eigen::VectorXd m = Eigen::VectorXd::Zero(6), F;
  m[5] = 1.0;  // class 0 sees only the finest: s_0 = (x_5/x_0)^3 = 2^-7.5 < 1e-2
  EXPECT_TRUE(split.evaluate(m, F));
  EXPECT_NEAR(F[0], std::pow(1e-2, -2.0), 1e-14 * std::pow(1e-2, -2.0));  // F = exp(kappa ln s): a few ulp
  EXPECT_FALSE(split.evaluate(testing::feed_in_class(6, 2), F));
  Eigen::MatrixXd dF;
  split.jacobian(m, dF);
  EXPECT_EQ(dF.row(0).cwiseAbs().maxCoeff(), 0.0);  // no derivative through the floor
  Eigen::VectorXd a, c;
  EXPECT_FALSE(split.rank_one_jacobian(m, a, c));  // dense Newton solve
}

}  // namespace
}  // namespace millkin::pbm
