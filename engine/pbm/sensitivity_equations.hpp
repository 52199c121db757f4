#pragma once
// The forward-sensitivity equations of the PBM, solved beside m by CVODES (cvode_solver.hpp). For parameters
// p_j of f(m; p) = (b - I) g, g = k o m (kinetics.hpp):
//   ds_j/dt = J(m) s_j + df/dp_j = (b - I) [g'(s_j) + dg/dp_j] + (db/dp_j) g,   s_j(0) = 0
// (m0 does not depend on the parameters), g'(v) = k o v + (m o S) o (dF v) (JacobianInner): one b product per
// parameter, O(N) each on a geometric b with a rank-one dF.
#include <cstddef>
#include <vector>

#include <Eigen/Dense>

#include "pbm/kinetics.hpp"
#include "pbm/problem.hpp"

namespace millkin::pbm {

// What a model gives for its parameters: df/dp_j in the two parts above.
class RhsParameterDerivatives {
 public:
  virtual ~RhsParameterDerivatives() = default;
  virtual std::size_t count() const = 0;
  // dg(:, j) = d(k o m)/dp_j at fixed m, dbg(:, j) = (db/dp_j)(k o m) (0 where b does not depend on p_j), both
  // N x count(); state: k and F at m (JacobianInner::prepare).
  virtual void evaluate(const Eigen::VectorXd& m, const JacobianInner& state, Eigen::MatrixXd& dg,
                        Eigen::MatrixXd& dbg) const = 0;
  // |p_j| or another typical magnitude, > 0 (CVODES' pbar): s_j's absolute tolerance is atol / scale_j.
  virtual std::vector<double> scales() const = 0;
};

// Buffers one solve reuses across calls.
struct SensitivityWorkspace {
  Eigen::VectorXd m;  // the state, copied out of the integrator's vector
  JacobianInner state;
  Eigen::MatrixXd dg, dbg;
  Eigen::VectorXd inner;
};

// sdot_j = ds_j/dt at m for the sensitivities s_j (pointers to N values each). Returns true when F's floor
// guard was active.
bool sensitivity_rhs(const Problem& p, const RhsParameterDerivatives& derivatives, const Eigen::VectorXd& m,
                     const std::vector<const double*>& s, const std::vector<double*>& sdot, SensitivityWorkspace& w);

// df/dp whole (N x count()): (b - I) dg + dbg.
Eigen::MatrixXd rhs_parameter_derivatives(const Problem& p, const RhsParameterDerivatives& derivatives,
                                          const Eigen::VectorXd& m);

}  // namespace millkin::pbm
