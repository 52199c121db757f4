#pragma once
// The PBM on SUNDIALS CVODES 6.4 (CVODE with forward sensitivities; the forward solve is CVODE's): BDF, dense
// matrix and dense direct solver, the analytic Jacobian of kinetics.hpp (or CVODE's difference quotient). One
// SUNContext per solve, so solves may run on several threads at once. Set-up order follows cvRoberts_dns.c
// (cvsRoberts_FSA_dns.c for sensitivities). Positivity and unit mass are kept by a projection after each step
// (see SolverOptions::positivity).
#include <cstddef>
#include <vector>

#include <Eigen/Dense>

#include "common/job_context.hpp"
#include "pbm/problem.hpp"
#include "pbm/sensitivity_equations.hpp"
#include "pbm/solution.hpp"
#include "pbm/solver.hpp"

namespace millkin::pbm {

// Fills times, m, stats and floor_hit of a Solution. Throws std::runtime_error naming the failing SUNDIALS
// function and its return code; checks cancellation and reports progress between output times.
Solution solve_cvode(const Problem& problem, const std::vector<double>& times, const SolverOptions& options,
                     const JobContext& ctx);

// Forward sensitivities s_j = dm/dp_j of the solution with respect to parameters p_j of the right-hand side,
// solved beside m by CVODES (the equations: sensitivity_equations.hpp).
// Staggered: the sensitivities' corrector runs after the state's has converged, reusing its Newton matrix;
// simultaneous: one corrector on state and sensitivities together (CVODES user guide, §"forward sensitivity").
enum class SensitivityCorrector { Staggered, Simultaneous };

// Defaults measured (bench/pbm fit_bench.cpp, docs/pbm.md): staggered without the sensitivities in the error test
// is the fastest and as accurate against central differences as the others; its state steps are then the plain
// solve's, so m is the plain solve's bit for bit unless a sensitivity corrector failed to converge.
struct SensitivityOptions {
  SensitivityCorrector corrector = SensitivityCorrector::Staggered;
  bool error_control = false;  // sensitivities in the local error test (CVodeSetSensErrCon)
};

struct SensitivitySolution {
  Solution solution;                 // as solve_cvode's
  std::vector<Eigen::MatrixXd> dm;   // dm[j](i, t) = d m_i(times[t]) / dp_j
  long sensitivity_rhs_evals = 0;    // calls of the sensitivity right-hand side (all parameters at once)
  long sensitivity_error_test_failures = 0;
  long sensitivity_nonlinear_iterations = 0;
  long sensitivity_convergence_failures = 0;  // each one shrinks a step: m then differs from the plain solve's
};

// As solve_cvode, with the sensitivities at every output time. Throws as solve_cvode does and
// std::invalid_argument when derivatives.count() is 0 or its scales are not > 0.
SensitivitySolution solve_cvode_sensitivities(const Problem& problem, const std::vector<double>& times,
                                              const SolverOptions& options, const RhsParameterDerivatives& derivatives,
                                              const SensitivityOptions& sensitivity = {}, const JobContext& ctx = {});

}  // namespace millkin::pbm
