#include "pbm/structured_linear_solver.hpp"

#include <cmath>

#include <Eigen/Dense>
#include <cvodes/cvodes.h>
#include <nvector/nvector_serial.h>

#include "pbm/axpy.hpp"
#include "pbm/kinetics.hpp"
#include "pbm/sundials_linear_solver_adapter.hpp"

namespace millkin::pbm {

namespace {

struct Content {
  const Problem* problem;
  void* cvode;
  const StructuredJacobian* jacobian;
  double gamma = 0.0;  // of the last setup: L = I - gamma (b - I) diag(k)
  Eigen::VectorXd v;  // L^-1 u
  double denominator = 1.0;  // 1 + c.v
  sunindextype last_flag = 0;
};

Content& content(SUNLinearSolver S) { return solver_content<Content>(S); }

int setup(SUNLinearSolver S, SUNMatrix) {
  Content& c = content(S);
  const Problem& p = *c.problem;
  const StructuredJacobian& J = *c.jacobian;
  double gamma = 0.0;
  if (CVodeGetCurrentGamma(c.cvode, &gamma) < 0) return -1;
  const auto n = static_cast<Eigen::Index>(p.size());
  if (J.k.size() != n) return -1;  // the Jacobian callback has not run
  c.gamma = gamma;
  if (J.rank_one) {
    c.v = -gamma * J.w;
    solve_newton_lower(p, gamma, J.k, c.v);
    c.denominator = 1.0 + J.c.dot(c.v);
    if (!std::isfinite(c.denominator) || std::abs(c.denominator) < 1e-12) {
      c.last_flag = 1;
      return 1;  // recoverable: CVODE retries with a smaller step (smaller gamma)
    }
  }
  c.last_flag = 0;
  return SUNLS_SUCCESS;
}

int solve(SUNLinearSolver S, SUNMatrix, N_Vector x, N_Vector b, sunrealtype) {
  Content& c = content(S);
  const auto n = static_cast<Eigen::Index>(N_VGetLength(b));
  Eigen::Map<Eigen::VectorXd> z(N_VGetArrayPointer(x), n);
  z = Eigen::Map<const Eigen::VectorXd>(N_VGetArrayPointer(b), n);
  solve_newton_lower(*c.problem, c.gamma, c.jacobian->k, z);
  if (c.jacobian->rank_one) z -= c.v * (c.jacobian->c.dot(z) / c.denominator);
  return SUNLS_SUCCESS;
}

}  // namespace

void solve_newton_lower(const Problem& p, double gamma, const Eigen::VectorXd& k, Eigen::Ref<Eigen::VectorXd> z) {
  if (p.b_recurrence) {
    p.b_recurrence->solve_lower(gamma, k.data(), z.data(), z.data());
    return;
  }
  // Column-oriented forward substitution on b itself (no L formed): z_j is final once the columns left of it
  // are subtracted; then column j's contribution gamma k_j z_j b(:, j) goes to the rows below.
  // Plain loops: at N = 30 Eigen's per-column expression set-up cost more than the arithmetic (callgrind).
  // Four columns per pass over the rows below them (axpy4): inside a block of four, each z_c is finished and its
  // column applied to the block's later rows first, then the four columns go to the rows below the block in
  // ascending order, so every element gets the same operations in the same order as one column at a time.
  const Eigen::Index n = z.size();
  double* zd = z.data();
  Eigen::Index j = 0;
  for (; j + 4 < n; j += 4) {
    double a[4];
    for (Eigen::Index c = j; c < j + 4; ++c) {
      zd[c] /= 1.0 + gamma * k[c];
      a[c - j] = gamma * k[c] * zd[c];
      for (Eigen::Index r = c + 1; r < j + 4; ++r) zd[r] += a[c - j] * p.b(r, c);
    }
    axpy4(n - (j + 4), a, p.b.col(j).data() + j + 4, p.b.col(j + 1).data() + j + 4, p.b.col(j + 2).data() + j + 4,
          p.b.col(j + 3).data() + j + 4, zd + j + 4);
  }
  for (; j < n; ++j) {
    zd[j] /= 1.0 + gamma * k[j];
    axpy(n - 1 - j, gamma * k[j] * zd[j], p.b.col(j).data() + j + 1, zd + j + 1);
  }
}

bool has_rank_one_structure(const Problem& p) {
  if (p.is_linear()) return true;
  Eigen::VectorXd a, c;
  return p.F->rank_one_jacobian(p.m0, a, c);
}

bool evaluate_structured_jacobian(const Problem& p, const Eigen::VectorXd& m, StructuredJacobian& J) {
  Eigen::VectorXd F, a;
  breakage_rates(p, m, J.k, F);
  J.rank_one = false;
  if (p.is_linear()) return true;
  if (!p.F->rank_one_jacobian(m, a, J.c)) return false;
  // w = (b - I)(m o S o a)   (kinetics.hpp)
  J.w = apply_b_minus_identity(p, m.cwiseProduct(p.S).cwiseProduct(a));
  J.rank_one = true;
  return true;
}

SUNLinearSolver make_structured_linear_solver(SUNContext context, const Problem& problem, void* cvode_mem,
                                              const StructuredJacobian* jacobian) {
  return make_direct_linear_solver(context, {setup, solve},
                                   Content{&problem, cvode_mem, jacobian, 0.0, {}, 1.0, 0});
}

}  // namespace millkin::pbm
