#include "pbm/fit_batch_milling.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <stdexcept>

#include <ceres/ceres.h>

#include "pbm/austin_sensitivities.hpp"
#include "pbm/cvode_solver.hpp"
#include "pbm/fit_bounds.hpp"
#include "pbm/fit_statistics.hpp"
#include "pbm/solution.hpp"

namespace millkin::pbm {

namespace {

constexpr std::size_t kParameterCount = kAustinParameterCount;

struct Bounds {
  double lo, hi;
};
// Same order as batch_milling_parameter_names(); the spec's ranges (mu, gamma, beta kept off 0).
constexpr Bounds kBounds[kParameterCount] = {{1e-12, 1e15}, {0.0, 5.0},  {1e-9, 1.0},  {0.0, 20.0}, {0.0, 1.0},
                                             {1e-3, 10.0},  {1e-3, 20.0}, {-4.0, 4.0}, {0.0, 3.0}};

AustinParameterValues values_of(const double* const* v) {
  AustinParameterValues out;
  for (std::size_t k = 0; k < kParameterCount; ++k) out[k] = *v[k];
  return out;
}

// The measured cumulative passing at u_2..u_N for every time, stacked time-major.
Eigen::VectorXd stacked_passing(const Eigen::MatrixXd& m_by_time) {
  const Eigen::Index n = m_by_time.rows(), nt = m_by_time.cols();
  Eigen::VectorXd out((n - 1) * nt);
  for (Eigen::Index t = 0; t < nt; ++t) out.segment(t * (n - 1), n - 1) = cumulative_passing(m_by_time.col(t)).tail(n - 1);
  return out;
}

struct SolveCounts {
  std::atomic<long> solves{0}, sensitivity_solves{0}, solve_steps{0}, sensitivity_solve_steps{0};
};

// The residuals at one point: modelled minus observed passing. False for an invalid trial point (Ceres then
// shrinks its step).
bool passing_residuals(const AustinModel& model, const BatchMillingData& data, const SolverOptions& solver,
                       const Eigen::VectorXd& observed, double* residuals, SolveCounts& counts) {
  try {
    ++counts.solves;
    const Solution sol = solve(model.problem(), data.times, solver);
    counts.solve_steps += sol.stats.steps;
    const Eigen::VectorXd modelled = stacked_passing(sol.m);
    Eigen::Map<Eigen::VectorXd>(residuals, observed.size()) = modelled - observed;
    return modelled.allFinite();
  } catch (const std::exception&) {
    return false;
  }
}

// For Ceres' central differences (DynamicNumericDiffCostFunction).
struct PassingResidual {
  const AustinModel* initial;
  const BatchMillingData* data;
  SolverOptions solver;
  Eigen::VectorXd observed;
  SolveCounts* counts;

  bool operator()(const double* const* parameters, double* residuals) const {
    return passing_residuals(with_parameter_values(*initial, values_of(parameters)), *data, solver, observed, residuals,
                             *counts);
  }
};

// The analytic cost: residuals as PassingResidual's, and where Ceres asks for the Jacobian, dP/dp_k from one
// CVODES solve with the sensitivities of every parameter Ceres wants (the free ones). Every cost Ceres compares
// must be the same function of the parameters whichever evaluation produced it, so the residuals of a Jacobian
// evaluation are the sensitivity solve's m only where that is the plain solve's m bit for bit (CVODE path, no
// sensitivity convergence failure: cvode_solver.hpp), else those of a plain solve.
class PassingSensitivityCost final : public ceres::CostFunction {
 public:
  PassingSensitivityCost(const AustinModel* initial, const BatchMillingData* data, SolverOptions solver,
                         Eigen::VectorXd observed, SolveCounts* counts)
      : initial_(initial), data_(data), solver_(solver), observed_(std::move(observed)), counts_(counts) {
    for (std::size_t k = 0; k < kParameterCount; ++k) mutable_parameter_block_sizes()->push_back(1);
    set_num_residuals(static_cast<int>(observed_.size()));
  }

  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    const AustinModel model = with_parameter_values(*initial_, values_of(parameters));
    std::vector<AustinParameter> wanted;
    for (std::size_t k = 0; jacobians && k < kParameterCount; ++k)
      if (jacobians[k]) wanted.push_back(static_cast<AustinParameter>(k));
    if (wanted.empty()) return passing_residuals(model, *data_, solver_, observed_, residuals, *counts_);
    try {
      ++counts_->sensitivity_solves;
      const Problem problem = model.problem();
      const AustinRhsDerivatives derivatives(model, problem, wanted);
      const SensitivitySolution sol = solve_cvode_sensitivities(problem, data_->times, solver_, derivatives);
      counts_->sensitivity_solve_steps += sol.solution.stats.steps;
      for (std::size_t j = 0; j < wanted.size(); ++j) {
        const Eigen::VectorXd column = stacked_passing(sol.dm[j]);  // P is linear in m
        if (!column.allFinite()) return false;
        Eigen::Map<Eigen::VectorXd>(jacobians[static_cast<std::size_t>(wanted[j])], column.size()) = column;
      }
      if (chosen_method(problem, solver_) != Method::Cvode || sol.sensitivity_convergence_failures > 0)
        return passing_residuals(model, *data_, solver_, observed_, residuals, *counts_);
      const Eigen::VectorXd modelled = stacked_passing(sol.solution.m);
      Eigen::Map<Eigen::VectorXd>(residuals, observed_.size()) = modelled - observed_;
      return modelled.allFinite();
    } catch (const std::exception&) {
      return false;
    }
  }

 private:
  const AustinModel* initial_;
  const BatchMillingData* data_;
  SolverOptions solver_;
  Eigen::VectorXd observed_;
  SolveCounts* counts_;
};

}  // namespace

BatchMillingFit fit_batch_milling(const AustinModel& initial, const BatchMillingData& data,
                                  const std::vector<std::string>& free, const SolverOptions& solver_options,
                                  int max_iterations, FitJacobian jacobian) {
  const auto n = static_cast<Eigen::Index>(initial.grid.size());
  if (data.m.rows() != n || data.m.cols() != static_cast<Eigen::Index>(data.times.size()) || data.times.empty())
    throw std::invalid_argument("batch-milling fit: data.m must be N x (number of times), at least one time");
  const auto& names = batch_milling_parameter_names();
  std::array<bool, kParameterCount> is_free{};
  for (const auto& f : free) {
    const auto it = std::find(names.begin(), names.end(), f);
    if (it == names.end()) throw std::invalid_argument("batch-milling fit: unknown parameter " + f);
    is_free[static_cast<std::size_t>(it - names.begin())] = true;
  }
  AustinParameterValues values = parameter_values(initial);
  if (is_free[2] && !(values[2] > 0.0)) values[2] = initial.grid.upper(0);  // fitting mu needs a finite start
  if (is_free[8] && values[7] == 0.0) values[7] = 0.1;  // omega is invisible at kappa = 0

  // Numerical differences need answers much tighter than their step: tighten the ODE tolerances (kept for the
  // sensitivities too, so that both Jacobians belong to the same residuals).
  SolverOptions solver = solver_options;
  solver.rtol = std::min(solver_options.rtol, 1e-10);
  solver.atol = std::min(solver_options.atol, 1e-14);
  const Eigen::VectorXd observed = stacked_passing(data.m);
  const auto residual_count = static_cast<int>(observed.size());
  SolveCounts counts;
  ceres::CostFunction* cost = nullptr;
  if (jacobian == FitJacobian::Sensitivities) {
    cost = new PassingSensitivityCost(&initial, &data, solver, observed, &counts);
  } else {
    ceres::NumericDiffOptions diff_options;
    diff_options.relative_step_size = 1e-5;
    auto* numeric = new ceres::DynamicNumericDiffCostFunction<PassingResidual, ceres::CENTRAL>(
        new PassingResidual{&initial, &data, solver, observed, &counts}, ceres::TAKE_OWNERSHIP, diff_options);
    for (std::size_t k = 0; k < kParameterCount; ++k) numeric->AddParameterBlock(1);
    numeric->SetNumResiduals(residual_count);
    cost = numeric;
  }
  std::vector<double*> blocks;
  for (auto& v : values) blocks.push_back(&v);
  ceres::Problem problem;
  problem.AddResidualBlock(cost, nullptr, blocks);
  for (std::size_t k = 0; k < kParameterCount; ++k) {
    if (!is_free[k]) {
      problem.SetParameterBlockConstant(blocks[k]);
      continue;
    }
    values[k] = std::clamp(values[k], kBounds[k].lo, kBounds[k].hi);
    problem.SetParameterLowerBound(blocks[k], 0, kBounds[k].lo);
    problem.SetParameterUpperBound(blocks[k], 0, kBounds[k].hi);
  }

  ceres::Solver::Options options;
  options.max_num_iterations = max_iterations;
  options.function_tolerance = 1e-12;
  options.parameter_tolerance = 1e-10;
  options.gradient_tolerance = 1e-14;
  options.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  BatchMillingFit out{{}, initial, {}};
  FitReport& report = out.report;
  report.initial_cost = summary.initial_cost;
  report.final_cost = summary.final_cost;
  report.iterations = static_cast<int>(summary.iterations.size());
  report.converged = summary.termination_type == ceres::CONVERGENCE;
  report.message = summary.message;
  int evaluations = summary.num_residual_evaluations, jacobians = summary.num_jacobian_evaluations;

  ceres::Problem::EvaluateOptions evaluate;  // the free parameters only, in order
  for (std::size_t k = 0; k < kParameterCount; ++k)
    if (is_free[k]) evaluate.parameter_blocks.push_back(blocks[k]);
  // A free parameter on its bound with the cost falling outward is held there and the others solved again
  // (fit_bounds.hpp: with alpha's optimum on 0, Ceres stopped on the step norm 0.7 % above the optimum's cost, at a
  // point that depended on the start; FitBatchMilling.AnOptimumOnABoundIsReachedFromEveryStart).
  std::vector<double> gradient;
  problem.Evaluate(evaluate, nullptr, nullptr, &gradient, nullptr);
  std::vector<std::size_t> held;
  for (std::size_t k = 0, g = 0; k < kParameterCount; ++k)
    if (is_free[k] && held_by_bound(values[k], kBounds[k].lo, kBounds[k].hi, gradient[g++])) held.push_back(k);
  if (!held.empty()) {
    for (std::size_t k : held) {
      values[k] = on_bound(values[k], kBounds[k].lo) ? kBounds[k].lo : kBounds[k].hi;
      problem.SetParameterBlockConstant(blocks[k]);
    }
    if (held.size() < evaluate.parameter_blocks.size()) {
      ceres::Solver::Summary polished;
      ceres::Solve(options, &problem, &polished);
      report.final_cost = polished.final_cost;
      report.iterations += static_cast<int>(polished.iterations.size());
      report.converged = polished.termination_type == ceres::CONVERGENCE;
      report.message = polished.message;
      evaluations += polished.num_residual_evaluations;
      jacobians += polished.num_jacobian_evaluations;
    }
    for (std::size_t k : held) problem.SetParameterBlockVariable(blocks[k]);  // the SEs' Jacobian is over every free one
  }
  for (std::size_t k = 0; k < kParameterCount; ++k)
    report.parameters.push_back({names[k], values[k], 0.0, is_free[k],
                                 is_free[k] && (on_bound(values[k], kBounds[k].lo) || on_bound(values[k], kBounds[k].hi))});

  std::vector<double> residuals;
  ceres::CRSMatrix crs;
  problem.Evaluate(evaluate, nullptr, &residuals, nullptr, &crs);
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(crs.num_rows, crs.num_cols);
  for (int r = 0; r < crs.num_rows; ++r)
    for (int k = crs.rows[r]; k < crs.rows[r + 1]; ++k) J(r, crs.cols[k]) = crs.values[k];
  std::vector<FittedParameter*> free_parameters;
  for (auto& p : report.parameters)
    if (p.free) free_parameters.push_back(&p);
  const Eigen::VectorXd r = Eigen::Map<const Eigen::VectorXd>(residuals.data(), static_cast<Eigen::Index>(residuals.size()));
  set_standard_errors(J, r, free_parameters);
  set_goodness_of_fit(r, stacked_passing(data.m), report);

  out.model = with_parameter_values(initial, values);
  out.effort = {evaluations, jacobians, counts.solves.load(),
                counts.sensitivity_solves.load(),   counts.solve_steps.load(),
                counts.sensitivity_solve_steps.load()};
  return out;
}

}  // namespace millkin::pbm
