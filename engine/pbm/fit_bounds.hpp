#pragma once
// Bounded least squares with Ceres: where a fit's optimum lies on a bound of one parameter. Ceres projects its
// steps onto the bounds, and when the optimum is on one its trust region shrinks against the bound until it stops
// on the step norm, short of the optimum in the other parameters and at a point that depends on the start (the
// effectiveness fit's omega -> 0 limit: kappa omega 2.07–2.11 over 9 starts against 2.065; a batch-milling fit with
// alpha on 0: the cost 0.7–0.8 % above the optimum's). Each fit therefore holds a parameter that ends on its bound with
// the cost still falling outward (the KKT condition of a minimum there) and solves the others again.
#include <cmath>

namespace millkin::pbm {

inline bool on_bound(double value, double bound) { return std::fabs(value - bound) <= 1e-9 * (1.0 + std::fabs(bound)); }

// gradient = d cost / d value at the end of the solve.
inline bool held_by_bound(double value, double lower, double upper, double gradient) {
  return (on_bound(value, lower) && gradient >= 0.0) || (on_bound(value, upper) && gradient <= 0.0);
}

}  // namespace millkin::pbm
