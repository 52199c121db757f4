#include "pbm/structured_linear_solver.hpp"

#include <cmath>

#include <Eigen/Dense>
#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>

#include "pbm/kinetics.hpp"
#include "pbm/sundials_linear_solver_adapter.hpp"

namespace millkin::pbm {

namespace {

struct Content {
  const Problem* problem;
  void* cvode;
  const StructuredJacobian* jacobian;
  Eigen::MatrixXd L;  // I - gamma (b - I) diag(k), lower triangular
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
  // L = I - gamma (b - I) diag(k): column q is -gamma k_q b(:, q) below the diagonal, 1 + gamma k_q on it.
  c.L = p.b.triangularView<Eigen::StrictlyLower>();
  for (Eigen::Index q = 0; q < n; ++q) {
    c.L.col(q) *= -gamma * J.k[q];
    c.L(q, q) = 1.0 + gamma * J.k[q];
  }
  if (J.rank_one) {
    c.v = c.L.triangularView<Eigen::Lower>().solve(-gamma * J.w);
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
  Eigen::VectorXd z = c.L.triangularView<Eigen::Lower>().solve(Eigen::Map<const Eigen::VectorXd>(N_VGetArrayPointer(b), n));
  if (c.jacobian->rank_one) z -= c.v * (c.jacobian->c.dot(z) / c.denominator);
  Eigen::Map<Eigen::VectorXd>(N_VGetArrayPointer(x), n) = z;
  return SUNLS_SUCCESS;
}

}  // namespace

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
  const Eigen::VectorXd mSa = m.cwiseProduct(p.S).cwiseProduct(a);
  J.w = p.b.triangularView<Eigen::StrictlyLower>() * mSa;
  J.w -= mSa;
  J.rank_one = true;
  return true;
}

SUNLinearSolver make_structured_linear_solver(SUNContext context, const Problem& problem, void* cvode_mem,
                                              const StructuredJacobian* jacobian) {
  return make_direct_linear_solver(context, {setup, solve},
                                   Content{&problem, cvode_mem, jacobian, {}, {}, 1.0, 0});
}

}  // namespace millkin::pbm
