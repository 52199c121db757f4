#include "pbm/kinetics.hpp"

#include <algorithm>

#include "pbm/axpy.hpp"

namespace millkin::pbm {

void apply_b_minus_identity(const Problem& p, const Eigen::VectorXd& v, double* out) {
  const Eigen::Index n = v.size();
  if (p.b_recurrence) {
    p.b_recurrence->multiply(v.data(), out);
  } else {
    // Column by column (b is column-major): out += v_j b(:, j) below the diagonal, four columns per pass over
    // out (axpy4; each element still adds its columns in ascending order, so the same bits as one at a time).
    // Plain loops: at N = 30 Eigen's triangular product cost more in set-up than in arithmetic (callgrind).
    std::fill(out, out + n, 0.0);
    Eigen::Index j = 0;
    for (; j + 4 < n; j += 4) {
      for (Eigen::Index r = j + 1; r < j + 4; ++r)  // the block's triangle: row r takes columns j..r-1
        for (Eigen::Index c = j; c < r; ++c) out[r] += v[c] * p.b(r, c);
      const double a[4] = {v[j], v[j + 1], v[j + 2], v[j + 3]};
      axpy4(n - (j + 4), a, p.b.col(j).data() + j + 4, p.b.col(j + 1).data() + j + 4, p.b.col(j + 2).data() + j + 4,
            p.b.col(j + 3).data() + j + 4, out + j + 4);
    }
    for (; j + 1 < n; ++j) axpy(n - 1 - j, v[j], p.b.col(j).data() + j + 1, out + j + 1);
  }
  for (Eigen::Index i = 0; i < n; ++i) out[i] -= v[i];
}

Eigen::VectorXd apply_b_minus_identity(const Problem& p, const Eigen::VectorXd& v) {
  Eigen::VectorXd out(v.size());
  apply_b_minus_identity(p, v, out.data());
  return out;
}

bool breakage_rates(const Problem& p, const Eigen::VectorXd& m, Eigen::VectorXd& k, Eigen::VectorXd& F) {
  bool floor_hit = false;
  if (p.is_linear()) F.setOnes(m.size());
  else floor_hit = p.F->evaluate(m, F);
  k = p.S.cwiseProduct(F);
  return floor_hit;
}

bool pbm_rhs(const Problem& p, const Eigen::VectorXd& m, double* dmdt, RhsWorkspace& w) {
  const bool floor_hit = breakage_rates(p, m, w.k, w.F);
  w.km = w.k.cwiseProduct(m);
  apply_b_minus_identity(p, w.km, dmdt);
  return floor_hit;
}

bool pbm_rhs(const Problem& p, const Eigen::VectorXd& m, Eigen::VectorXd& dmdt) {
  RhsWorkspace w;
  dmdt.resize(m.size());
  return pbm_rhs(p, m, dmdt.data(), w);
}

void pbm_jacobian(const Problem& p, const Eigen::VectorXd& m, Eigen::MatrixXd& J) {
  const Eigen::Index n = m.size();
  Eigen::VectorXd k, F;
  breakage_rates(p, m, k, F);
  // Linear part (b - I) diag(k): column q is k_q (b(:, q) - e_q).
  J = p.b.triangularView<Eigen::StrictlyLower>();
  for (Eigen::Index q = 0; q < n; ++q) {
    J.col(q) *= k[q];
    J(q, q) -= k[q];
  }
  if (p.is_linear()) return;
  const Eigen::VectorXd mS = m.cwiseProduct(p.S);
  Eigen::VectorXd a, c;
  if (p.F->rank_one_jacobian(m, a, c)) {
    J += apply_b_minus_identity(p, mS.cwiseProduct(a)) * c.transpose();
    return;
  }
  Eigen::MatrixXd G;
  p.F->jacobian(m, G);
  G = mS.asDiagonal() * G;
  Eigen::MatrixXd bG = p.b.triangularView<Eigen::StrictlyLower>() * G;
  J += bG - G;
}

void JacobianInner::prepare(const Problem& p, const Eigen::VectorXd& m) {
  floor_hit = breakage_rates(p, m, k, F);
  linear = p.is_linear();
  rank_one = false;
  if (linear) return;
  mS = m.cwiseProduct(p.S);
  Eigen::VectorXd a;
  rank_one = p.F->rank_one_jacobian(m, a, c);
  if (rank_one) w = mS.cwiseProduct(a);
  else p.F->jacobian(m, dF);
}

void JacobianInner::apply(const Eigen::Ref<const Eigen::VectorXd>& v, Eigen::Ref<Eigen::VectorXd> out) const {
  out = k.cwiseProduct(v);
  if (linear) return;
  if (rank_one) out += c.dot(v) * w;
  else out += mS.cwiseProduct(dF * v);
}

void pbm_jacobian_times(const Problem& p, const Eigen::VectorXd& m, const Eigen::MatrixXd& V, Eigen::MatrixXd& JV) {
  JacobianInner inner;
  inner.prepare(p, m);
  JV.resize(V.rows(), V.cols());
  Eigen::VectorXd g(V.rows());
  for (Eigen::Index j = 0; j < V.cols(); ++j) {
    inner.apply(V.col(j), g);
    apply_b_minus_identity(p, g, JV.col(j).data());
  }
}

Eigen::MatrixXd linear_rate_matrix(const Problem& p) {
  Eigen::MatrixXd K = p.b.triangularView<Eigen::StrictlyLower>();
  K -= Eigen::MatrixXd::Identity(p.b.rows(), p.b.cols());
  return K * p.S.asDiagonal();
}

}  // namespace millkin::pbm
