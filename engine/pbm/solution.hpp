#pragma once
// What a PBM solve returns at the requested output times, and the derived PSD measures.
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "pbm/bounded_effectiveness.hpp"
#include "pbm/grid.hpp"

namespace millkin::pbm {

// Below this mass fraction a class counts as empty for the bound's share (an empty class's F multiplies nothing).
inline constexpr double kHeldMass = 1e-12;

struct SolverStats {
  std::string method;         // "exact-reid", "exact-matrix-exponential", "cvode-bdf"
  std::string linear_solver;  // "structured", "sundials-dense", "eigen-lu" or "" (exact path)
  std::string jacobian;       // "analytic", "difference-quotient" or "" (exact path)
  long steps = 0;
  long rhs_evals = 0;         // including those spent on a difference-quotient Jacobian
  long jacobian_evals = 0;
  long linear_setups = 0;     // factorisations of I - gamma J
  long error_test_failures = 0;
  long nonlinear_iterations = 0;
  long nonlinear_convergence_failures = 0;
  double wall_seconds = 0.0;
};

struct Solution {
  std::vector<double> times;
  Eigen::MatrixXd m;  // m(i, t): mass fraction of class i at times[t]
  Eigen::MatrixXd F;  // effectiveness factor F_i at times[t]
  Eigen::MatrixXd k;  // breakage rate k_i = S_i F_i at times[t]
  SolverStats stats;
  bool floor_hit = false;           // the effectiveness factor's floor guard was active at some point
  double mass_balance_error = 0.0;  // max over outputs of |sum_i m_i - 1|
  double min_mass = 0.0;            // smallest m_i over all outputs
  // With a bound on F (bounded_effectiveness.hpp): bound_active(i, t) when F_i was held at lo or hi at times[t],
  // and the share of (class, output time) points where it was, over the points where F_i matters: the class
  // breaks (S_i > 0) and holds mass (m_i > kHeldMass). Without a bound: no bounds, an empty matrix, share 0.
  std::optional<EffectivenessBounds> bounds{};
  Eigen::Array<bool, Eigen::Dynamic, Eigen::Dynamic> bound_active;
  double bound_active_share = 0.0;
  std::vector<double> bound_active_share_by_time;  // the same share at each output time (0 where none count)
};

// Cumulative passing P(u_i) = sum_{q >= i} m_q at every upper size u_i (P(u_1) = 1).
Eigen::VectorXd cumulative_passing(const Eigen::VectorXd& m);

// Size x_p at which the cumulative passing equals p (0 < p < 1), interpolating P linearly in log size
// between the sieve sizes u_i. Empty when p falls below P(u_N) (the size lies inside the sink, below the
// finest sieve) or above 1.
std::optional<double> characteristic_size(const SizeGrid& grid, const Eigen::VectorXd& m, double p);

}  // namespace millkin::pbm
