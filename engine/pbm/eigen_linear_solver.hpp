#pragma once
// A SUNDIALS direct linear solver on a SUNDenseMatrix that factorises with Eigen's blocked partial-pivoting
// LU instead of SUNLinSol_Dense's unblocked column loop: the same algorithm (LU with partial pivoting),
// several times faster for N in the hundreds, where the factorisation dominates a CVODE solve.
#include <sundials/sundials_context.h>
#include <sundials/sundials_linearsolver.h>

namespace millkin::pbm {

// Free with SUNLinSolFree. Returns NULL when allocation fails.
SUNLinearSolver make_eigen_dense_linear_solver(SUNContext context);

}  // namespace millkin::pbm
