// Analytic Jacobians (effectiveness factors and the PBM right-hand side) against central differences.
#include <cmath>
#include <random>

#include <gtest/gtest.h>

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

}  // namespace
}  // namespace millkin::pbm
