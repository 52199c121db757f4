#pragma once
// A matrix-embedded SUNDIALS linear solver for the Newton systems of the PBM when dF is rank one (power law,
// fines-fraction table) or zero (LTINV). Then J = (b - I) diag(k) + w c^T (kinetics.hpp), so
//   M = I - gamma J = L + u c^T,   L = I - gamma (b - I) diag(k) lower triangular,   u = -gamma w,
// and M x = r is solved by Sherman-Morrison: z = L^-1 r, v = L^-1 u, x = z - v (c.z) / (1 + c.v).
// Setup and solve cost one triangular solve each: O(N^2) by forward substitution on b, O(N) when b is a
// geometric recurrence (geometric_breakage.hpp), instead of the O(N^3) dense LU.
// CVODE still drives it as a matrix-based direct solver, so its logic of when to re-evaluate the Jacobian
// and when to re-form M for a new gamma is unchanged: a linear-system callback (CVodeSetLinSysFn) stores the
// pieces (k, w, c) in a StructuredJacobian when CVODE asks for a new Jacobian, and setup() computes v from
// those pieces and the current gamma. The SUNMatrix CVODE holds is never read or written (CVODE's default
// linear-system function would copy and scale it, O(N^2) per setup: most of a step's time at N = 240).
#include <sundials/sundials_context.h>
#include <sundials/sundials_linearsolver.h>

#include <Eigen/Dense>

#include "pbm/problem.hpp"

namespace millkin::pbm {

// J = (b - I) diag(k) + w c^T at one state; rank_one false means w c^T = 0 (LTINV).
struct StructuredJacobian {
  Eigen::VectorXd k, w, c;
  bool rank_one = false;
};

// True when the problem's Jacobian has this structure (F identity, or dF rank one).
bool has_rank_one_structure(const Problem& problem);

// Solves (I - gamma (b - I) diag(k)) z = r in place (z holds r on entry).
void solve_newton_lower(const Problem& problem, double gamma, const Eigen::VectorXd& k, Eigen::Ref<Eigen::VectorXd> z);

// The pieces at composition m. Returns false when dF is not rank one there.
bool evaluate_structured_jacobian(const Problem& problem, const Eigen::VectorXd& m, StructuredJacobian& J);

// `cvode_mem`: the CVODE instance using the solver (for gamma); `jacobian`: filled by the Jacobian callback,
// outlives the solver. Free with SUNLinSolFree. Returns NULL when allocation fails.
SUNLinearSolver make_structured_linear_solver(SUNContext context, const Problem& problem, void* cvode_mem,
                                              const StructuredJacobian* jacobian);

}  // namespace millkin::pbm
