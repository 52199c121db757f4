#pragma once
// The right-hand side of the batch-milling PBM and its Jacobian (seed Eq. 1-2, method.md §2.2):
//   dm_i/dt = -k_i m_i + sum_{j<i} b_ij k_j m_j,   k_i = S_i F_i(m),   i.e. dm/dt = (b - I)(k o m).
#include <Eigen/Dense>

#include "pbm/problem.hpp"

namespace millkin::pbm {

// k_i = S_i F_i(m); F receives the effectiveness factors. Returns true when F's floor guard was active.
bool breakage_rates(const Problem& p, const Eigen::VectorXd& m, Eigen::VectorXd& k, Eigen::VectorXd& F);

// out = (b - I) v: O(N) when b is a geometric recurrence (problem.b_recurrence), O(N^2) otherwise.
// out may not alias v.
void apply_b_minus_identity(const Problem& p, const Eigen::VectorXd& v, double* out);
Eigen::VectorXd apply_b_minus_identity(const Problem& p, const Eigen::VectorXd& v);

// Buffers one solve reuses across right-hand sides (none allocated per call once sized).
struct RhsWorkspace {
  Eigen::VectorXd m, k, F, km;
};

// dm/dt at m. Returns true when F's floor guard was active.
bool pbm_rhs(const Problem& p, const Eigen::VectorXd& m, Eigen::VectorXd& dmdt);
// The same into dmdt (length N), reusing w's buffers.
bool pbm_rhs(const Problem& p, const Eigen::VectorXd& m, double* dmdt, RhsWorkspace& w);

// J(i, q) = d(dm_i/dt)/dm_q = [(b - I)(diag(k) + diag(m o S) dF)](i, q)   (method.md §2.2, regrouped).
// O(N^2) when F's Jacobian is rank one, O(N^3) otherwise.
void pbm_jacobian(const Problem& p, const Eigen::VectorXd& m, Eigen::MatrixXd& J);

// J v without forming J: J v = (b - I) g'(v) with g'(v) = k o v + (m o S) o (dF v) the derivative of g = k o m.
// prepare() once per state, then apply() is O(N) per vector when dF is rank one (dF v = a (c.v); a dense product
// otherwise). The J s terms of the forward-sensitivity equations (sensitivity_equations.hpp).
struct JacobianInner {
  Eigen::VectorXd k, F;      // at the prepared state
  Eigen::VectorXd mS, w, c;  // m o S; when dF = a c^T is rank one, w = (m o S) o a
  Eigen::MatrixXd dF;        // dense dF when F is non-linear and not rank one
  bool linear = true, rank_one = false;
  bool floor_hit = false;    // F's floor guard was active at the prepared state

  void prepare(const Problem& p, const Eigen::VectorXd& m);
  void apply(const Eigen::Ref<const Eigen::VectorXd>& v, Eigen::Ref<Eigen::VectorXd> out) const;  // out = g'(v)
};

// JV = J(m) V for every column of V.
void pbm_jacobian_times(const Problem& p, const Eigen::VectorXd& m, const Eigen::MatrixXd& V, Eigen::MatrixXd& JV);

// The LTINV rate matrix K = (b - I) diag(S): dm/dt = K m when F == 1.
Eigen::MatrixXd linear_rate_matrix(const Problem& p);

}  // namespace millkin::pbm
