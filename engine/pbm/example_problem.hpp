#pragma once
// The worked example the PBM tests and benchmarks share, so both run exactly the same problem: Austin S
// (A 0.8, alpha 1, mu 3 mm, Lambda 3) and B (phi 0.6, gamma 1, beta 3.5) on a geometric grid, all feed in
// one class.
#include <cstddef>
#include <memory>
#include <utility>

#include "pbm/breakage_distribution.hpp"
#include "pbm/breakage_rate.hpp"
#include "pbm/effectiveness_factor.hpp"
#include "pbm/grid.hpp"
#include "pbm/problem.hpp"

namespace millkin::pbm {

inline Eigen::VectorXd feed_in_class(std::size_t n, std::size_t i) {
  Eigen::VectorXd m0 = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(n));
  m0[static_cast<Eigen::Index>(i)] = 1.0;
  return m0;
}

// n classes from `top` down by `ratio`, feed in the top class; F null means F = 1.
inline Problem austin_example_problem(std::size_t n, std::shared_ptr<const EffectivenessFactor> F, double ratio,
                                      double top) {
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

}  // namespace millkin::pbm
