#include "pbm/fit_effectiveness.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <ceres/ceres.h>

#include "pbm/fit_statistics.hpp"

namespace millkin::pbm {

namespace {

// What one residual of either form needs: ln(x_q / x_i) for every q, the bed, the observed F_i.
struct ObservationTerms {
  std::vector<double> log_ratio;
  std::vector<double> m;
  std::size_t i;
  double F, sigma;
};

// Power law in (lambda, omega) (method.md §2.2 with kappa = lambda / omega):
// F = exp(lambda ln(s) / omega), s = sum_q exp(omega ln(x_q/x_i)) m_q.
struct PowerLawResidual {
  ObservationTerms t;
  template <typename T>
  bool operator()(const T* lambda, const T* omega, T* residual) const {
    T s(0.0);
    for (std::size_t q = 0; q < t.m.size(); ++q)
      if (t.m[q] != 0.0) s += exp(omega[0] * t.log_ratio[q]) * t.m[q];
    if (!(s > T(0.0))) return false;
    residual[0] = (exp(lambda[0] * log(s) / omega[0]) - t.F) / t.sigma;
    return true;
  }
};

// Saturating cushioning (method.md §2.2): F = 1 / (1 + kappa sum_{q>i} exp(omega ln(x_q/x_i)) m_q).
struct SaturatingResidual {
  ObservationTerms t;
  template <typename T>
  bool operator()(const T* kappa, const T* omega, T* residual) const {
    T finer(0.0);
    for (std::size_t q = t.i + 1; q < t.m.size(); ++q)
      if (t.m[q] != 0.0) finer += exp(omega[0] * t.log_ratio[q]) * t.m[q];
    const T denominator = T(1.0) + kappa[0] * finer;
    if (!(denominator > T(0.0))) return false;
    residual[0] = (T(1.0) / denominator - t.F) / t.sigma;
    return true;
  }
};

struct Bounds {
  double lower, upper;
  double clamp(double v) const { return std::clamp(v, lower, upper); }
  static bool near(double v, double b) { return std::fabs(v - b) <= 1e-9 * (1.0 + std::fabs(b)); }
  bool at_lower(double v) const { return near(v, lower); }
  bool hit(double v) const { return near(v, lower) || near(v, upper); }
};

// The optimum of a two-parameter fit (a, b) with its weighted residuals and their Jacobian.
struct TwoParameterSolution {
  double a, b;
  Eigen::MatrixXd J;   // d(weighted residual)/d(a, b)
  Eigen::VectorXd weighted, observed, sigma;
  ceres::Solver::Summary summary;
};

void check_observations(const std::vector<double>& x, const std::vector<EffectivenessObservation>& data) {
  if (data.size() < 2) throw std::invalid_argument("effectiveness fit: at least 2 observations");
  for (double xi : x)
    if (!(xi > 0.0)) throw std::invalid_argument("effectiveness fit: sizes must be > 0");
  for (const auto& d : data) {
    if (d.composition.size() != x.size()) throw std::invalid_argument("effectiveness fit: each composition needs N values");
    if (d.class_index >= x.size()) throw std::invalid_argument("effectiveness fit: class index out of range");
    if (!(d.sigma > 0.0)) throw std::invalid_argument("effectiveness fit: sigma must be > 0");
  }
}

Eigen::MatrixXd dense_jacobian(const ceres::CRSMatrix& crs) {
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(crs.num_rows, crs.num_cols);
  for (int r = 0; r < crs.num_rows; ++r)
    for (int k = crs.rows[r]; k < crs.rows[r + 1]; ++k) J(r, crs.cols[k]) = crs.values[k];
  return J;
}

// The one Ceres set-up both forms share: Residual(ObservationTerms) per observation over (a, b) in their bounds.
template <typename Residual>
TwoParameterSolution solve_two_parameter(const std::vector<double>& x, const std::vector<EffectivenessObservation>& data,
                                         double a0, Bounds a_bounds, double b0, Bounds b_bounds, int max_iterations) {
  check_observations(x, data);
  TwoParameterSolution s{a_bounds.clamp(a0), b_bounds.clamp(b0), {}, {}, {}, {}, {}};
  const auto rows = static_cast<Eigen::Index>(data.size());
  s.observed.resize(rows);
  s.sigma.resize(rows);
  ceres::Problem problem;
  for (std::size_t k = 0; k < data.size(); ++k) {
    const auto& d = data[k];
    ObservationTerms t{{}, d.composition, d.class_index, d.F, d.sigma};
    for (double xq : x) t.log_ratio.push_back(std::log(xq / x[d.class_index]));
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<Residual, 1, 1, 1>(new Residual{std::move(t)}), nullptr,
                             &s.a, &s.b);
    s.observed[static_cast<Eigen::Index>(k)] = d.F;
    s.sigma[static_cast<Eigen::Index>(k)] = d.sigma;
  }
  problem.SetParameterLowerBound(&s.a, 0, a_bounds.lower);
  problem.SetParameterUpperBound(&s.a, 0, a_bounds.upper);
  problem.SetParameterLowerBound(&s.b, 0, b_bounds.lower);
  problem.SetParameterUpperBound(&s.b, 0, b_bounds.upper);

  ceres::Solver::Options options;
  options.max_num_iterations = max_iterations;
  options.function_tolerance = 1e-14;
  options.parameter_tolerance = 1e-12;
  options.gradient_tolerance = 1e-14;
  options.logging_type = ceres::SILENT;
  ceres::Solve(options, &problem, &s.summary);

  std::vector<double> weighted;
  ceres::CRSMatrix crs;
  problem.Evaluate(ceres::Problem::EvaluateOptions(), nullptr, &weighted, nullptr, &crs);
  s.weighted = Eigen::Map<const Eigen::VectorXd>(weighted.data(), rows);
  s.J = dense_jacobian(crs);
  return s;
}

FitReport report_of(const TwoParameterSolution& s, std::vector<FittedParameter> parameters) {
  FitReport report;
  report.parameters = std::move(parameters);
  report.initial_cost = s.summary.initial_cost;
  report.final_cost = s.summary.final_cost;
  report.iterations = static_cast<int>(s.summary.iterations.size());
  report.converged = s.summary.termination_type == ceres::CONVERGENCE;
  report.message = s.summary.message;
  set_goodness_of_fit(s.weighted.cwiseProduct(s.sigma), s.observed, report);
  return report;
}

double log_size_span(const std::vector<double>& x) {
  const auto [lo, hi] = std::minmax_element(x.begin(), x.end());
  const double span = x.empty() ? 0.0 : std::log(*hi / *lo);
  if (!(span > 0.0)) throw std::invalid_argument("effectiveness fit: needs at least 2 distinct sizes");
  return span;
}

}  // namespace

FitReport fit_power_law_effectiveness(const std::vector<double>& x, const std::vector<EffectivenessObservation>& data,
                                      EffectivenessGuess guess, int max_iterations) {
  const double lambda_max = std::log(kFCap) / log_size_span(x);
  const Bounds lambda_bounds{-lambda_max, lambda_max}, omega_bounds{kOmegaMin, kOmegaMax};
  const double omega0 = omega_bounds.clamp(guess.omega);
  const auto s = solve_two_parameter<PowerLawResidual>(x, data, guess.kappa * omega0, lambda_bounds, omega0,
                                                       omega_bounds, max_iterations);
  const double lambda = s.a, omega = s.b, kappa = lambda / omega;
  const bool lambda_hit = lambda_bounds.hit(lambda), omega_hit = omega_bounds.hit(omega);
  // kappa grows without limit toward the omega -> 0 limit, so omega at its lower bound is kappa's bound too.
  FitReport report = report_of(s, {{"kappa", kappa, 0.0, true, lambda_hit || omega_bounds.at_lower(omega)},
                                   {"omega", omega, 0.0, true, omega_hit},
                                   {"kappa_omega", lambda, 0.0, true, lambda_hit}});
  FittedParameter lambda_only = report.parameters[2], omega_in_lambda_fit = report.parameters[1];
  set_standard_errors(s.J, s.weighted, {&lambda_only, &omega_in_lambda_fit});
  report.parameters[2].standard_error = lambda_only.standard_error;
  // (kappa, omega) Jacobian by the chain rule through lambda = kappa omega: d/dkappa = omega d/dlambda,
  // d/domega|kappa = kappa d/dlambda + d/domega|lambda.
  Eigen::MatrixXd J(s.J.rows(), 2);
  J.col(0) = omega * s.J.col(0);
  J.col(1) = kappa * s.J.col(0) + s.J.col(1);
  set_standard_errors(J, s.weighted, {&report.parameters[0], &report.parameters[1]});
  return report;
}

FitReport fit_saturating_effectiveness(const std::vector<double>& x, const std::vector<EffectivenessObservation>& data,
                                       EffectivenessGuess guess, int max_iterations) {
  log_size_span(x);
  const Bounds kappa_bounds{0.0, kFCap - 1.0}, omega_bounds{0.0, kOmegaMax};
  const auto s = solve_two_parameter<SaturatingResidual>(x, data, guess.kappa, kappa_bounds, guess.omega, omega_bounds,
                                                         max_iterations);
  FitReport report = report_of(s, {{"kappa", s.a, 0.0, true, kappa_bounds.hit(s.a)},
                                   {"omega", s.b, 0.0, true, omega_bounds.hit(s.b)}});
  set_standard_errors(s.J, s.weighted, {&report.parameters[0], &report.parameters[1]});
  return report;
}

}  // namespace millkin::pbm
