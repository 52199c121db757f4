#include "pbm/fit_effectiveness.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <ceres/ceres.h>

#include "pbm/fit_statistics.hpp"

namespace millkin::pbm {

namespace {

// (F_model - F) / sigma with F_model = exp(kappa ln s), s = sum_q exp(omega ln(x_q/x_i)) m_q (method.md §2.2).
struct PowerLawResidual {
  std::vector<double> log_ratio;  // ln(x_q / x_i)
  std::vector<double> m;
  double F, sigma;

  template <typename T>
  bool operator()(const T* kappa, const T* omega, T* residual) const {
    T s(0.0);
    for (std::size_t q = 0; q < m.size(); ++q)
      if (m[q] != 0.0) s += exp(omega[0] * log_ratio[q]) * m[q];
    if (!(s > T(0.0))) return false;
    residual[0] = (exp(kappa[0] * log(s)) - F) / sigma;
    return true;
  }
};

Eigen::MatrixXd dense_jacobian(const ceres::CRSMatrix& crs) {
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(crs.num_rows, crs.num_cols);
  for (int r = 0; r < crs.num_rows; ++r)
    for (int k = crs.rows[r]; k < crs.rows[r + 1]; ++k) J(r, crs.cols[k]) = crs.values[k];
  return J;
}

}  // namespace

FitReport fit_power_law_effectiveness(const std::vector<double>& x, const std::vector<EffectivenessObservation>& data,
                                      PowerLawGuess guess, int max_iterations) {
  const std::size_t n = x.size();
  if (data.size() < 2) throw std::invalid_argument("effectiveness fit: at least 2 observations");
  for (double xi : x)
    if (!(xi > 0.0)) throw std::invalid_argument("effectiveness fit: sizes must be > 0");
  double kappa = std::clamp(guess.kappa, -4.0, 4.0), omega = std::clamp(guess.omega, 0.0, 3.0);
  ceres::Problem problem;
  Eigen::VectorXd observed(static_cast<Eigen::Index>(data.size())), sigma(observed.size());
  for (std::size_t k = 0; k < data.size(); ++k) {
    const auto& d = data[k];
    if (d.composition.size() != n) throw std::invalid_argument("effectiveness fit: each composition needs N values");
    if (d.class_index >= n) throw std::invalid_argument("effectiveness fit: class index out of range");
    if (!(d.sigma > 0.0)) throw std::invalid_argument("effectiveness fit: sigma must be > 0");
    auto* functor = new PowerLawResidual{{}, d.composition, d.F, d.sigma};
    for (std::size_t q = 0; q < n; ++q) functor->log_ratio.push_back(std::log(x[q] / x[d.class_index]));
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<PowerLawResidual, 1, 1, 1>(functor), nullptr, &kappa, &omega);
    observed[static_cast<Eigen::Index>(k)] = d.F;
    sigma[static_cast<Eigen::Index>(k)] = d.sigma;
  }
  problem.SetParameterLowerBound(&kappa, 0, -4.0);
  problem.SetParameterUpperBound(&kappa, 0, 4.0);
  problem.SetParameterLowerBound(&omega, 0, 0.0);
  problem.SetParameterUpperBound(&omega, 0, 3.0);

  ceres::Solver::Options options;
  options.max_num_iterations = max_iterations;
  options.function_tolerance = 1e-14;
  options.parameter_tolerance = 1e-12;
  options.gradient_tolerance = 1e-14;
  options.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);

  FitReport report;
  report.parameters = {{"kappa", kappa, 0.0, true}, {"omega", omega, 0.0, true}};
  report.initial_cost = summary.initial_cost;
  report.final_cost = summary.final_cost;
  report.iterations = static_cast<int>(summary.iterations.size());
  report.converged = summary.termination_type == ceres::CONVERGENCE;
  report.message = summary.message;
  std::vector<double> weighted;
  ceres::CRSMatrix crs;
  problem.Evaluate(ceres::Problem::EvaluateOptions(), nullptr, &weighted, nullptr, &crs);
  const Eigen::VectorXd r = Eigen::Map<const Eigen::VectorXd>(weighted.data(), static_cast<Eigen::Index>(weighted.size()));
  set_standard_errors(dense_jacobian(crs), r, {&report.parameters[0], &report.parameters[1]});
  set_goodness_of_fit(r.cwiseProduct(sigma), observed, report);
  return report;
}

}  // namespace millkin::pbm
