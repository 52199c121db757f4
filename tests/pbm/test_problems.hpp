#pragma once
// Small problems shared by the PBM tests.
#include <memory>

#include "pbm/breakage_distribution.hpp"
#include "pbm/breakage_rate.hpp"
#include "pbm/effectiveness_factor.hpp"
#include "pbm/problem.hpp"

namespace millkin::pbm::testing {

inline Eigen::VectorXd feed_in_class(std::size_t n, std::size_t i) {
  Eigen::VectorXd m0 = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(n));
  m0[static_cast<Eigen::Index>(i)] = 1.0;
  return m0;
}

// Austin S (A 0.8, alpha 1, mu 3 mm, Lambda 3) and B (phi 0.6, gamma 1, beta 3.5) on a sqrt(2) grid from 2 mm.
inline Problem austin_problem(std::size_t n, std::shared_ptr<const EffectivenessFactor> F = nullptr,
                              double ratio = std::sqrt(2.0), double top = 2e-3) {
  const SizeGrid grid = SizeGrid::geometric(top, ratio, n);
  AustinRateParams rate;
  rate.A = 0.8;
  rate.alpha = 1.0;
  rate.mu = 3e-3;
  rate.Lambda = 3.0;
  AustinDistributionParams dist;
  dist.phi = 0.6;
  dist.gamma = 1.0;
  dist.beta = 3.5;
  return make_problem(grid, austin_rates(rate, grid), austin_breakage_matrix(dist, grid), std::move(F),
                      feed_in_class(n, 0));
}

inline std::shared_ptr<const EffectivenessFactor> power_law(const Problem& p, double kappa, double omega,
                                                            double floor = kDefaultFloor) {
  return std::make_shared<PowerLawEffectiveness>(p.grid.representative_sizes(), kappa, omega, floor);
}

inline Problem with_effectiveness(const Problem& p, std::shared_ptr<const EffectivenessFactor> F) {
  return make_problem(p.grid, p.S, p.b, std::move(F), p.m0);
}

inline Problem with_m0(const Problem& p, Eigen::VectorXd m0) { return make_problem(p.grid, p.S, p.b, p.F, std::move(m0)); }

// max_i |a_i - b_i| / max(|b_i|, floor): relative error with an absolute floor for near-zero entries.
inline double max_relative_error(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b, double floor) {
  return ((a - b).array().abs() / b.array().abs().max(floor)).maxCoeff();
}

}  // namespace millkin::pbm::testing
