#include "pbm/fit_batch_milling.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <ceres/ceres.h>

#include "pbm/fit_statistics.hpp"
#include "pbm/solution.hpp"

namespace millkin::pbm {

namespace {

constexpr std::size_t kParameterCount = 9;

struct Bounds {
  double lo, hi;
};
// Same order as batch_milling_parameter_names(); the spec's ranges (mu, gamma, beta kept off 0).
constexpr Bounds kBounds[kParameterCount] = {{1e-12, 1e15}, {0.0, 5.0},  {1e-9, 1.0},  {0.0, 20.0}, {0.0, 1.0},
                                             {1e-3, 10.0},  {1e-3, 20.0}, {-4.0, 4.0}, {0.0, 3.0}};

std::array<double, kParameterCount> pack(const AustinModel& m) {
  return {m.rate.A, m.rate.alpha, m.rate.mu, m.rate.Lambda, m.distribution.phi, m.distribution.gamma,
          m.distribution.beta, m.kappa, m.omega};
}

AustinModel unpack(AustinModel m, const double* const* v) {
  m.rate.A = *v[0];
  m.rate.alpha = *v[1];
  m.rate.mu = *v[2];
  m.rate.Lambda = *v[3];
  m.distribution.phi = *v[4];
  m.distribution.gamma = *v[5];
  m.distribution.beta = *v[6];
  m.kappa = *v[7];
  m.omega = *v[8];
  return m;
}

// The measured cumulative passing at u_2..u_N for every time, stacked time-major.
Eigen::VectorXd stacked_passing(const Eigen::MatrixXd& m_by_time) {
  const Eigen::Index n = m_by_time.rows(), nt = m_by_time.cols();
  Eigen::VectorXd out((n - 1) * nt);
  for (Eigen::Index t = 0; t < nt; ++t) out.segment(t * (n - 1), n - 1) = cumulative_passing(m_by_time.col(t)).tail(n - 1);
  return out;
}

struct PassingResidual {
  const AustinModel* initial;
  const BatchMillingData* data;
  SolverOptions solver;
  Eigen::VectorXd observed;

  bool operator()(const double* const* parameters, double* residuals) const {
    try {
      const AustinModel model = unpack(*initial, parameters);
      const Solution sol = solve(model.problem(), data->times, solver);
      const Eigen::VectorXd modelled = stacked_passing(sol.m);
      Eigen::Map<Eigen::VectorXd>(residuals, observed.size()) = modelled - observed;
      return modelled.allFinite();
    } catch (const std::exception&) {
      return false;  // an invalid trial point: Ceres shrinks its step
    }
  }
};

}  // namespace

Problem AustinModel::problem() const {
  std::shared_ptr<const EffectivenessFactor> F;
  if (kappa != 0.0) F = std::make_shared<PowerLawEffectiveness>(grid.representative_sizes(), kappa, omega, floor);
  if (F && bounds) F = std::make_shared<BoundedEffectiveness>(F, *bounds);
  return make_problem(grid, austin_rates(rate, grid), austin_breakage_matrix(distribution, grid), F, m0);
}

BatchMillingFit fit_batch_milling(const AustinModel& initial, const BatchMillingData& data,
                                  const std::vector<std::string>& free, const SolverOptions& solver_options,
                                  int max_iterations) {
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
  std::array<double, kParameterCount> values = pack(initial);
  if (is_free[2] && !(values[2] > 0.0)) values[2] = initial.grid.upper(0);  // fitting mu needs a finite start
  if (is_free[8] && values[7] == 0.0) values[7] = 0.1;  // omega is invisible at kappa = 0

  auto* functor = new PassingResidual{&initial, &data, solver_options, stacked_passing(data.m)};
  // Numerical differences need answers much tighter than their step: tighten the ODE tolerances.
  functor->solver.rtol = std::min(solver_options.rtol, 1e-10);
  functor->solver.atol = std::min(solver_options.atol, 1e-14);
  const auto residual_count = static_cast<int>(functor->observed.size());
  ceres::NumericDiffOptions diff_options;
  diff_options.relative_step_size = 1e-5;
  auto* cost = new ceres::DynamicNumericDiffCostFunction<PassingResidual, ceres::CENTRAL>(
      functor, ceres::TAKE_OWNERSHIP, diff_options);
  std::vector<double*> blocks;
  for (auto& v : values) {
    cost->AddParameterBlock(1);
    blocks.push_back(&v);
  }
  cost->SetNumResiduals(residual_count);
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

  BatchMillingFit out{{}, initial};
  FitReport& report = out.report;
  for (std::size_t k = 0; k < kParameterCount; ++k) report.parameters.push_back({names[k], values[k], 0.0, is_free[k]});
  report.initial_cost = summary.initial_cost;
  report.final_cost = summary.final_cost;
  report.iterations = static_cast<int>(summary.iterations.size());
  report.converged = summary.termination_type == ceres::CONVERGENCE;
  report.message = summary.message;

  std::vector<double> residuals;
  ceres::CRSMatrix crs;
  ceres::Problem::EvaluateOptions evaluate;  // Jacobian columns of the free parameters only, in order
  for (std::size_t k = 0; k < kParameterCount; ++k)
    if (is_free[k]) evaluate.parameter_blocks.push_back(blocks[k]);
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

  std::array<const double*, kParameterCount> fitted;
  for (std::size_t k = 0; k < kParameterCount; ++k) fitted[k] = &values[k];
  out.model = unpack(initial, fitted.data());
  return out;
}

}  // namespace millkin::pbm
