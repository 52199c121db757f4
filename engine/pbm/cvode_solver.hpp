#pragma once
// The PBM on SUNDIALS CVODE 6.4: BDF, dense matrix and dense direct solver, the analytic Jacobian of
// kinetics.hpp (or CVODE's difference quotient). One SUNContext per solve, so solves
// may run on several threads at once. Set-up order follows cvRoberts_dns.c. Positivity and unit mass are kept
// by a projection after each step (see SolverOptions::positivity).
#include <vector>

#include "common/job_context.hpp"
#include "pbm/problem.hpp"
#include "pbm/solution.hpp"
#include "pbm/solver.hpp"

namespace millkin::pbm {

// Fills times, m, stats and floor_hit of a Solution. Throws std::runtime_error naming the failing SUNDIALS
// function and its return code; checks cancellation and reports progress between output times.
Solution solve_cvode(const Problem& problem, const std::vector<double>& times, const SolverOptions& options,
                     const JobContext& ctx);

}  // namespace millkin::pbm
