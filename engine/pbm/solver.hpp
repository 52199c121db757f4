#pragma once
// One entry point for solving a Problem at output times: linear problems (F == 1, including kappa = 0)
// take the exact path, non-linear ones CVODE BDF, unless the options force a method.
#include <vector>

#include "common/job_context.hpp"
#include "pbm/problem.hpp"
#include "pbm/solution.hpp"

namespace millkin::pbm {

enum class Method { Auto, Exact, Cvode };
enum class JacobianKind { Analytic, DifferenceQuotient };
// How CVODE keeps m >= 0 and sum m = 1: projection onto the simplex after each step (default), CVODE's
// inequality constraints (CVodeSetConstraints; it may refuse very stiff extremes), or nothing.
// The linear solver of CVODE's Newton iteration. Auto (default): Structured when the Jacobian is analytic
// and dF rank one (power law, fines-fraction table, LTINV), O(N^2) per step (structured_linear_solver.hpp);
// SundialsDense otherwise (dense SUNMatrix + SUNLinSol_Dense). EigenLU: the same dense LU with partial
// pivoting done by Eigen's blocked factorisation (eigen_linear_solver.hpp), faster than SUNLinSol_Dense for
// large N.
enum class LinearSolver { Auto, SundialsDense, EigenLU, Structured };
enum class Positivity { Projection, Constraints, None };

struct SolverOptions {
  Method method = Method::Auto;
  double rtol = 1e-8;
  double atol = 1e-12;
  long max_steps = 100000;  // CVodeSetMaxNumSteps, per output interval
  JacobianKind jacobian = JacobianKind::Analytic;
  Positivity positivity = Positivity::Projection;
  LinearSolver linear_solver = LinearSolver::Auto;
};

// times: non-negative, strictly increasing. Throws std::invalid_argument for bad times, std::runtime_error
// when the solver fails (the message names the SUNDIALS function), Cancelled when the context is cancelled,
// and std::invalid_argument when Method::Exact is asked for a non-linear problem.
Solution solve(const Problem& problem, const std::vector<double>& times, const SolverOptions& options = {},
               const JobContext& ctx = {});

// The method Auto picks for this problem.
Method chosen_method(const Problem& problem, const SolverOptions& options);

}  // namespace millkin::pbm
