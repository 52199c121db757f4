#include "pbm/cvode_solver.hpp"

#include <chrono>
#include <cmath>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>

#include <cvodes/cvodes.h>
#include <cvodes/cvodes_ls.h>
#include <cvodes/cvodes_proj.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include "pbm/eigen_linear_solver.hpp"
#include "pbm/kinetics.hpp"
#include "pbm/structured_linear_solver.hpp"
#include "pbm/vectorised_serial_ops.hpp"

namespace millkin::pbm {

namespace {

// The smallest growth CVODE takes after a successful step with the structured solver (it must exceed 1;
// see integrate below).
constexpr double kStepGrowthThreshold = 1.01;

struct CallbackData {
  const Problem* problem;
  const RhsParameterDerivatives* derivatives = nullptr;  // set when sensitivities are solved for
  SensitivityWorkspace sensitivity;
  std::vector<const double*> s;  // the sensitivities' data, and their derivatives' (CVSensRhsFn)
  std::vector<double*> sdot;
  StructuredJacobian structured;  // filled instead of the dense matrix when the structured solver is used
  long structured_evaluations = 0;
  RhsWorkspace rhs;  // reused by every right-hand side
  bool floor_hit = false;
  std::string callback_error;  // an exception caught inside a callback (C code cannot carry it)
  std::string cvode_message;   // the last message of CVODE's error handler
};

Eigen::Map<Eigen::VectorXd> as_eigen(N_Vector v) {
  return {N_VGetArrayPointer(v), static_cast<Eigen::Index>(N_VGetLength(v))};
}

int rhs_callback(sunrealtype, N_Vector y, N_Vector ydot, void* user_data) {
  auto* data = static_cast<CallbackData*>(user_data);
  try {
    data->rhs.m = as_eigen(y);
    data->floor_hit |= pbm_rhs(*data->problem, data->rhs.m, N_VGetArrayPointer(ydot), data->rhs);
    if (!as_eigen(ydot).allFinite()) return 1;  // recoverable: CVODE retries with a smaller step
    return 0;
  } catch (const std::exception& e) {
    data->callback_error = e.what();
    return -1;
  }
}

// ds_j/dt = J s_j + df/dp_j for every parameter at once (CVSensRhsFn).
int sensitivity_rhs_callback(int ns, sunrealtype, N_Vector y, N_Vector, N_Vector* yS, N_Vector* ySdot, void* user_data,
                             N_Vector, N_Vector) {
  auto* data = static_cast<CallbackData*>(user_data);
  try {
    SensitivityWorkspace& w = data->sensitivity;
    w.m = as_eigen(y);
    data->s.resize(static_cast<std::size_t>(ns));
    data->sdot.resize(static_cast<std::size_t>(ns));
    for (int j = 0; j < ns; ++j) {
      data->s[static_cast<std::size_t>(j)] = N_VGetArrayPointer(yS[j]);
      data->sdot[static_cast<std::size_t>(j)] = N_VGetArrayPointer(ySdot[j]);
    }
    sensitivity_rhs(*data->problem, *data->derivatives, w.m, data->s, data->sdot, w);  // floor: the state's RHS says
    for (int j = 0; j < ns; ++j)
      if (!as_eigen(ySdot[j]).allFinite()) return 1;  // recoverable: CVODES retries with a smaller step
    return 0;
  } catch (const std::exception& e) {
    data->callback_error = e.what();
    return -1;
  }
}

int jacobian_callback(sunrealtype, N_Vector y, N_Vector, SUNMatrix J, void* user_data, N_Vector, N_Vector, N_Vector) {
  auto* data = static_cast<CallbackData*>(user_data);
  try {
    const Eigen::VectorXd m = as_eigen(y);
    Eigen::MatrixXd jac;
    pbm_jacobian(*data->problem, m, jac);
    if (!jac.allFinite()) return 1;
    const auto n = static_cast<Eigen::Index>(SUNDenseMatrix_Rows(J));
    Eigen::Map<Eigen::MatrixXd>(SUNDenseMatrix_Data(J), n, n) = jac;  // both column-major
    return 0;
  } catch (const std::exception& e) {
    data->callback_error = e.what();
    return -1;
  }
}

// Projection onto the simplex {m >= 0, sum m = 1} after every step (CVodeSetProjFn): negative round-off is
// set to 0 and the positive part rescaled to unit mass. BDF alone keeps sum(m) only to the Newton tolerance,
// and its tiny negative undershoots would otherwise persist; the correction is of the order of that
// tolerance, so accuracy is unchanged. The error estimate loses its component along the mass direction.
// The positive part stays an expression: a vector of it was a heap allocation three times a step.
int simplex_projection(sunrealtype, N_Vector ycur, N_Vector corr, sunrealtype, N_Vector err, void*) {
  const auto y = as_eigen(ycur);
  const auto positive = y.cwiseMax(0.0);
  const double mass = positive.sum();
  if (!(mass > 0.0)) return 1;  // recoverable: CVODE retries with a smaller step
  as_eigen(corr) = positive / mass - y;
  if (err) {
    auto e = as_eigen(err);
    e -= (e.sum() / mass) * positive;
  }
  return 0;
}

// An output between steps (CVODE's interpolant) held to what the steps keep: the interpolant of projected steps
// keeps unit mass to round-off, of constrained steps their sign only roughly; either may dip below zero by
// round-off where a class is emptied. Projected onto the simplex, or clipped at zero, as the steps are.
void hold_output_as_the_steps(Positivity positivity, Eigen::Map<Eigen::VectorXd> y) {
  if (positivity == Positivity::None) return;
  const auto positive = y.cwiseMax(0.0);  // element by element, so y may be assigned from it
  const double mass = positive.sum();
  if (positivity == Positivity::Projection && mass > 0.0)
    y = positive / mass;
  else
    y = positive;
}

// The linear system for the structured linear solver (CVodeSetLinSysFn): the Jacobian's pieces, evaluated
// when CVODE says the saved ones are stale (jok false); the SUNMatrix stays untouched (see
// structured_linear_solver.hpp) and gamma is read by the solver's setup.
int structured_linear_system(sunrealtype, N_Vector y, N_Vector, SUNMatrix, sunbooleantype jok, sunbooleantype* jcur,
                             sunrealtype, void* user_data, N_Vector, N_Vector, N_Vector) {
  auto* data = static_cast<CallbackData*>(user_data);
  *jcur = SUNFALSE;
  if (jok && data->structured.k.size() > 0) return 0;
  try {
    const Eigen::VectorXd m = as_eigen(y);
    if (!evaluate_structured_jacobian(*data->problem, m, data->structured)) {
      data->callback_error = "the effectiveness factor's Jacobian is not rank one here";
      return -1;
    }
    ++data->structured_evaluations;
    *jcur = SUNTRUE;
    const bool finite = data->structured.k.allFinite() &&
                        (!data->structured.rank_one || (data->structured.w.allFinite() && data->structured.c.allFinite()));
    return finite ? 0 : 1;
  } catch (const std::exception& e) {
    data->callback_error = e.what();
    return -1;
  }
}

void error_handler(int, const char* module, const char* function, char* msg, void* user_data) {
  auto* data = static_cast<CallbackData*>(user_data);
  data->cvode_message = std::string(module) + "/" + function + ": " + msg;
}

// Owns every SUNDIALS object of one solve; freed in reverse order of creation.
struct CvodeSession {
  SUNContext context = nullptr;
  N_Vector y = nullptr;
  N_Vector* yS = nullptr;  // the sensitivities, ns of them
  int ns = 0;
  N_Vector constraints = nullptr;
  SUNMatrix matrix = nullptr;
  SUNLinearSolver linear_solver = nullptr;
  void* cvode = nullptr;
  ~CvodeSession() {
    if (cvode) CVodeFree(&cvode);
    if (linear_solver) SUNLinSolFree(linear_solver);
    if (matrix) SUNMatDestroy(matrix);
    if (constraints) N_VDestroy(constraints);
    if (yS) N_VDestroyVectorArray(yS, ns);
    if (y) N_VDestroy(y);
    if (context) SUNContext_Free(&context);
  }
};

void check(int flag, const char* function, const CallbackData& data) {
  if (flag >= 0) return;
  std::ostringstream msg;
  msg << "CVODE: " << function << " failed with code " << flag;
  if (!data.callback_error.empty()) msg << " (callback: " << data.callback_error << ")";
  if (!data.cvode_message.empty()) msg << " (" << data.cvode_message << ")";
  throw std::runtime_error(msg.str());
}

template <typename T>
T* check_created(T* object, const char* function) {
  if (!object) throw std::runtime_error(std::string("CVODE: ") + function + " returned NULL");
  return object;
}

// What a sensitivity solve adds to a plain one: its request and, after the solve, its results.
struct SensitivityRun {
  const RhsParameterDerivatives* derivatives;
  SensitivityOptions options;
  SensitivitySolution* out;  // dm and the sensitivity statistics are written here
};

void start_sensitivities(CvodeSession& s, CallbackData& data, const SensitivityRun& run) {
  const std::vector<double> scales = run.derivatives->scales();
  const std::size_t count = run.derivatives->count();
  if (count == 0 || scales.size() != count)
    throw std::invalid_argument("CVODES: sensitivities need at least one parameter and one scale per parameter");
  for (const double scale : scales)
    if (!(scale > 0.0) || !std::isfinite(scale)) throw std::invalid_argument("CVODES: parameter scales must be finite and > 0");
  data.derivatives = run.derivatives;
  s.ns = static_cast<int>(count);
  s.yS = check_created(N_VCloneVectorArray(s.ns, s.y), "N_VCloneVectorArray");
  for (int j = 0; j < s.ns; ++j) N_VConst(0.0, s.yS[j]);  // m0 does not depend on the parameters
  const int corrector = run.options.corrector == SensitivityCorrector::Staggered ? CV_STAGGERED : CV_SIMULTANEOUS;
  check(CVodeSensInit(s.cvode, s.ns, corrector, sensitivity_rhs_callback, s.yS), "CVodeSensInit", data);
  check(CVodeSensEEtolerances(s.cvode), "CVodeSensEEtolerances", data);  // the state's, atol scaled by 1/scale
  check(CVodeSetSensParams(s.cvode, nullptr, const_cast<double*>(scales.data()), nullptr), "CVodeSetSensParams", data);
  check(CVodeSetSensErrCon(s.cvode, run.options.error_control ? SUNTRUE : SUNFALSE), "CVodeSetSensErrCon", data);
}

void finish_sensitivities(CvodeSession& s, const CallbackData& data, const SensitivityRun& run) {
  long value = 0;
  check(CVodeGetSensNumRhsEvals(s.cvode, &value), "CVodeGetSensNumRhsEvals", data);
  run.out->sensitivity_rhs_evals = value;
  check(CVodeGetSensNumErrTestFails(s.cvode, &value), "CVodeGetSensNumErrTestFails", data);
  run.out->sensitivity_error_test_failures = value;
  check(CVodeGetSensNumNonlinSolvIters(s.cvode, &value), "CVodeGetSensNumNonlinSolvIters", data);
  run.out->sensitivity_nonlinear_iterations = value;
  check(CVodeGetSensNumNonlinSolvConvFails(s.cvode, &value), "CVodeGetSensNumNonlinSolvConvFails", data);
  run.out->sensitivity_convergence_failures = value;
}

Solution integrate(const Problem& p, const std::vector<double>& times, const SolverOptions& options,
                   const JobContext& ctx, const SensitivityRun* sensitivities) {
  const auto start = std::chrono::steady_clock::now();
  const auto n = static_cast<sunindextype>(p.size());
  CallbackData data;
  data.problem = &p;
  CvodeSession s;
  check(SUNContext_Create(nullptr, &s.context), "SUNContext_Create", data);
  s.y = check_created(N_VNew_Serial(n, s.context), "N_VNew_Serial");
  use_vectorised_serial_ops(s.y);  // before CVodeInit, which clones its work vectors from y
  as_eigen(s.y) = p.m0;
  const double t0 = 0.0;
  s.cvode = check_created(CVodeCreate(CV_BDF, s.context), "CVodeCreate");
  check(CVodeSetErrHandlerFn(s.cvode, error_handler, &data), "CVodeSetErrHandlerFn", data);
  check(CVodeInit(s.cvode, rhs_callback, t0, s.y), "CVodeInit", data);
  check(CVodeSetUserData(s.cvode, &data), "CVodeSetUserData", data);
  check(CVodeSStolerances(s.cvode, options.rtol, options.atol), "CVodeSStolerances", data);
  check(CVodeSetMaxNumSteps(s.cvode, options.max_steps), "CVodeSetMaxNumSteps", data);
  if (options.positivity == Positivity::Projection) {
    check(CVodeSetProjFn(s.cvode, simplex_projection), "CVodeSetProjFn", data);
  } else if (options.positivity == Positivity::Constraints) {
    s.constraints = check_created(N_VNew_Serial(n, s.context), "N_VNew_Serial");
    N_VConst(1.0, s.constraints);  // 1.0: component must stay >= 0
    check(CVodeSetConstraints(s.cvode, s.constraints), "CVodeSetConstraints", data);
  }
  const bool structured = options.linear_solver == LinearSolver::Structured ||
                          (options.linear_solver == LinearSolver::Auto && options.jacobian == JacobianKind::Analytic &&
                           has_rank_one_structure(p));
  if (structured) {
    if (options.jacobian != JacobianKind::Analytic || !has_rank_one_structure(p))
      throw std::invalid_argument("CVODE: the structured linear solver needs the analytic Jacobian and a rank-one dF");
    // CVODE needs a matrix to drive a direct solver; this one is never filled (see structured_linear_solver.hpp).
    s.matrix = check_created(SUNDenseMatrix(n, n, s.context), "SUNDenseMatrix");
    s.linear_solver = check_created(make_structured_linear_solver(s.context, p, s.cvode, &data.structured),
                                    "make_structured_linear_solver");
    check(CVodeSetLinearSolver(s.cvode, s.linear_solver, s.matrix), "CVodeSetLinearSolver", data);
    check(CVodeSetLinSysFn(s.cvode, structured_linear_system), "CVodeSetLinSysFn", data);
    // CVODE keeps its step after a success unless it may grow 1.5× (its default band, which spares a dense
    // LU refactorisation: the dense solvers below keep it). With this solver a new Newton matrix is O(N) to
    // O(N²) and comes only when γ moves by 30 %, so the step grows whenever the error test allows: same
    // tolerance, fewer steps and a smaller error on the non-linear problems measured (issue 12's case: 326 →
    // 264 steps at N = 30), `pbm-bench precision`; with a dense LU it only added setups (docs/pbm.md).
    check(CVodeSetEtaFixedStepBounds(s.cvode, 0.0, kStepGrowthThreshold), "CVodeSetEtaFixedStepBounds", data);
  } else {
    s.matrix = check_created(SUNDenseMatrix(n, n, s.context), "SUNDenseMatrix");
    if (options.linear_solver == LinearSolver::EigenLU)
      s.linear_solver = check_created(make_eigen_dense_linear_solver(s.context), "make_eigen_dense_linear_solver");
    else
      s.linear_solver = check_created(SUNLinSol_Dense(s.y, s.matrix, s.context), "SUNLinSol_Dense");
    check(CVodeSetLinearSolver(s.cvode, s.linear_solver, s.matrix), "CVodeSetLinearSolver", data);
    if (options.jacobian == JacobianKind::Analytic)
      check(CVodeSetJacFn(s.cvode, jacobian_callback), "CVodeSetJacFn", data);
  }

  if (sensitivities) {
    start_sensitivities(s, data, *sensitivities);
    sensitivities->out->dm.assign(sensitivities->derivatives->count(),
                                  Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(times.size())));
  }

  Solution sol;
  sol.times = times;
  sol.m.resize(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(times.size()));
  const double t_end = times.empty() ? 0.0 : times.back();
  // CVODE steps past the earlier outputs and interpolates them (its Nordsieck polynomial, accurate to the
  // tolerance, as scipy's dense output is); only the last is a stop time, so nothing is integrated beyond it.
  if (t_end > t0) check(CVodeSetStopTime(s.cvode, t_end), "CVodeSetStopTime", data);
  for (std::size_t k = 0; k < times.size(); ++k) {
    ctx.throw_if_cancelled();
    if (times[k] > t0) {
      double t_reached = t0;
      check(CVode(s.cvode, times[k], s.y, &t_reached, CV_NORMAL), "CVode", data);
      hold_output_as_the_steps(options.positivity, as_eigen(s.y));
      if (sensitivities) {
        check(CVodeGetSens(s.cvode, &t_reached, s.yS), "CVodeGetSens", data);
        for (int j = 0; j < s.ns; ++j)
          sensitivities->out->dm[static_cast<std::size_t>(j)].col(static_cast<Eigen::Index>(k)) = as_eigen(s.yS[j]);
      }
    }
    sol.m.col(static_cast<Eigen::Index>(k)) = as_eigen(s.y);
    ctx.report(t_end > 0.0 ? times[k] / t_end : 1.0, "CVODE BDF");
  }

  long value = 0, dq_rhs = 0;
  check(CVodeGetNumSteps(s.cvode, &value), "CVodeGetNumSteps", data);
  sol.stats.steps = value;
  check(CVodeGetNumRhsEvals(s.cvode, &value), "CVodeGetNumRhsEvals", data);
  check(CVodeGetNumLinRhsEvals(s.cvode, &dq_rhs), "CVodeGetNumLinRhsEvals", data);
  sol.stats.rhs_evals = value + dq_rhs;
  check(CVodeGetNumJacEvals(s.cvode, &value), "CVodeGetNumJacEvals", data);
  sol.stats.jacobian_evals = structured ? data.structured_evaluations : value;
  check(CVodeGetNumLinSolvSetups(s.cvode, &value), "CVodeGetNumLinSolvSetups", data);
  sol.stats.linear_setups = value;
  check(CVodeGetNumErrTestFails(s.cvode, &value), "CVodeGetNumErrTestFails", data);
  sol.stats.error_test_failures = value;
  check(CVodeGetNumNonlinSolvIters(s.cvode, &value), "CVodeGetNumNonlinSolvIters", data);
  sol.stats.nonlinear_iterations = value;
  check(CVodeGetNumNonlinSolvConvFails(s.cvode, &value), "CVodeGetNumNonlinSolvConvFails", data);
  sol.stats.nonlinear_convergence_failures = value;
  sol.stats.method = "cvode-bdf";
  sol.stats.linear_solver = structured ? "structured" : options.linear_solver == LinearSolver::EigenLU ? "eigen-lu" : "sundials-dense";
  sol.stats.jacobian = options.jacobian == JacobianKind::Analytic ? "analytic" : "difference-quotient";
  if (sensitivities) {
    finish_sensitivities(s, data, *sensitivities);
    sol.stats.method = "cvodes-bdf-sensitivities";
  }
  sol.floor_hit = data.floor_hit;
  sol.stats.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return sol;
}

}  // namespace

Solution solve_cvode(const Problem& p, const std::vector<double>& times, const SolverOptions& options,
                     const JobContext& ctx) {
  return integrate(p, times, options, ctx, nullptr);
}

SensitivitySolution solve_cvode_sensitivities(const Problem& p, const std::vector<double>& times,
                                              const SolverOptions& options, const RhsParameterDerivatives& derivatives,
                                              const SensitivityOptions& sensitivity, const JobContext& ctx) {
  SensitivitySolution out;
  const SensitivityRun run{&derivatives, sensitivity, &out};
  out.solution = integrate(p, times, options, ctx, &run);
  return out;
}

}  // namespace millkin::pbm
