#pragma once
// Small problems shared by the PBM tests.
#include <cmath>
#include <memory>
#include <utility>

#include "pbm/effectiveness_factor.hpp"
#include "pbm/example_problem.hpp"
#include "pbm/problem.hpp"

namespace millkin::pbm::testing {

using millkin::pbm::feed_in_class;

// The shared example (pbm/example_problem.hpp) on a sqrt(2) grid from 2 mm unless told otherwise.
inline Problem austin_problem(std::size_t n, std::shared_ptr<const EffectivenessFactor> F = nullptr,
                              double ratio = std::sqrt(2.0), double top = 2e-3) {
  return austin_example_problem(n, std::move(F), ratio, top);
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
