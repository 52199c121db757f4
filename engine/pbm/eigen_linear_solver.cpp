#include "pbm/eigen_linear_solver.hpp"

#include <Eigen/Dense>
#include <nvector/nvector_serial.h>
#include <sunmatrix/sunmatrix_dense.h>

#include "pbm/sundials_linear_solver_adapter.hpp"

namespace millkin::pbm {

namespace {

struct Content {
  Eigen::PartialPivLU<Eigen::MatrixXd> lu;
  sunindextype last_flag = 0;
};

Content& content(SUNLinearSolver S) { return solver_content<Content>(S); }

int initialize(SUNLinearSolver S) {
  content(S).last_flag = 0;
  return SUNLS_SUCCESS;
}

int setup(SUNLinearSolver S, SUNMatrix A) {
  const auto n = static_cast<Eigen::Index>(SUNDenseMatrix_Rows(A));
  Content& c = content(S);
  c.lu.compute(Eigen::Map<const Eigen::MatrixXd>(SUNDenseMatrix_Data(A), n, n));  // both column-major
  const Eigen::VectorXd pivots = c.lu.matrixLU().diagonal();
  for (Eigen::Index i = 0; i < n; ++i)
    if (pivots[i] == 0.0) {
      c.last_flag = i + 1;
      return SUNLS_LUFACT_FAIL;  // recoverable: CVODE retries with a smaller step
    }
  c.last_flag = 0;
  return SUNLS_SUCCESS;
}

int solve(SUNLinearSolver S, SUNMatrix, N_Vector x, N_Vector b, sunrealtype) {
  const auto n = static_cast<Eigen::Index>(N_VGetLength(b));
  Eigen::Map<Eigen::VectorXd>(N_VGetArrayPointer(x), n) =
      content(S).lu.solve(Eigen::Map<const Eigen::VectorXd>(N_VGetArrayPointer(b), n));
  return SUNLS_SUCCESS;
}

}  // namespace

SUNLinearSolver make_eigen_dense_linear_solver(SUNContext context) {
  return make_direct_linear_solver(context, {setup, solve, initialize}, Content{});
}

}  // namespace millkin::pbm
