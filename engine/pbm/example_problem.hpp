#pragma once
// The worked example the PBM tests and benchmarks share, so both run exactly the same problem: Austin S
// (A 0.8, alpha 1, mu 3 mm, Lambda 3) and B (phi 0.6, gamma 1, beta 3.5) on a geometric grid, all feed in
// one class. Also as an AustinModel, and noisy sieve data made from a model (for the batch-milling fit).
#include <cstddef>
#include <memory>
#include <random>
#include <utility>
#include <vector>

#include "pbm/austin_model.hpp"
#include "pbm/breakage_distribution.hpp"
#include "pbm/breakage_rate.hpp"
#include "pbm/effectiveness_factor.hpp"
#include "pbm/grid.hpp"
#include "pbm/problem.hpp"
#include "pbm/solution.hpp"
#include "pbm/solver.hpp"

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

// The same example as an AustinModel with a power-law F (kappa = 0: none).
inline AustinModel austin_example_model(std::size_t n, double kappa, double omega, double ratio, double top) {
  AustinModel model{SizeGrid::geometric(top, ratio, n), {}, {}, kappa, omega, kDefaultFloor, feed_in_class(n, 0)};
  model.rate.A = 0.8;
  model.rate.alpha = 1.0;
  model.rate.mu = 3e-3;
  model.rate.Lambda = 3.0;
  model.distribution.phi = 0.6;
  model.distribution.gamma = 1.0;
  model.distribution.beta = 3.5;
  return model;
}

// What a sieve analysis of the model's solution (rtol 1e-10) at `times` would give: Gaussian noise of standard
// deviation sigma on the cumulative passing at u_2..u_N, then back to class fractions (columns: times).
inline Eigen::MatrixXd noisy_sieve_data(const AustinModel& model, const std::vector<double>& times, double sigma,
                                        unsigned seed) {
  SolverOptions tight;
  tight.rtol = 1e-10;
  tight.atol = 1e-14;
  const Solution exact = solve(model.problem(), times, tight);
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, sigma);
  const Eigen::Index n = exact.m.rows();
  Eigen::MatrixXd m(n, exact.m.cols());
  for (Eigen::Index t = 0; t < m.cols(); ++t) {
    Eigen::VectorXd P = cumulative_passing(exact.m.col(t));
    for (Eigen::Index i = 1; i < n; ++i) P[i] += noise(rng);
    for (Eigen::Index i = 0; i + 1 < n; ++i) m(i, t) = P[i] - P[i + 1];
    m(n - 1, t) = P[n - 1];
  }
  return m;
}

}  // namespace millkin::pbm
