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

// s_i = sum_q (x_q/x_i)^omega_q m_q with omega_q = omega_coarser for q < i, omega_finer for q > i (both power laws).
template <typename T>
T weighted_sum(const ObservationTerms& t, const T& omega_coarser, const T& omega_finer) {
  T s(0.0);
  for (std::size_t q = 0; q < t.m.size(); ++q)
    if (t.m[q] != 0.0) s += exp((q < t.i ? omega_coarser : omega_finer) * t.log_ratio[q]) * t.m[q];
  return s;
}

// Power law in (lambda, omega) (method.md §2.2 with kappa = lambda / omega):
// F = exp(lambda ln(s) / omega), s = sum_q exp(omega ln(x_q/x_i)) m_q.
// p = (lambda, omega).
struct PowerLawResidual {
  static constexpr int kParameters = 2;
  ObservationTerms t;
  template <typename T>
  bool operator()(const T* p, T* residual) const {
    const T s = weighted_sum(t, p[1], p[1]);
    if (!(s > T(0.0))) return false;
    residual[0] = (exp(p[0] * log(s) / p[1]) - t.F) / t.sigma;
    return true;
  }
};

// Split power law in (lambda_a, lambda_d, tau) with kappa = 1/tau, omega_a = lambda_a tau, omega_d = lambda_d tau
// (effectiveness_factor.hpp): F = exp(ln(s) / tau), s = sum_{q<i} exp(lambda_a tau ln(x_q/x_i)) m_q + m_i +
// sum_{q>i} exp(lambda_d tau ln(x_q/x_i)) m_q; tau -> 0 is its two-exponent limit.
struct SplitPowerLawResidual {
  static constexpr int kParameters = 3;
  ObservationTerms t;
  template <typename T>
  bool operator()(const T* p, T* residual) const {
    const T s = weighted_sum(t, p[0] * p[2], p[1] * p[2]);
    if (!(s > T(0.0))) return false;
    residual[0] = (exp(log(s) / p[2]) - t.F) / t.sigma;
    return true;
  }
};

// Saturating cushioning (method.md §2.2): F = 1 / (1 + kappa sum_{q>i} exp(omega ln(x_q/x_i)) m_q).
// p = (kappa, omega).
struct SaturatingResidual {
  static constexpr int kParameters = 2;
  ObservationTerms t;
  template <typename T>
  bool operator()(const T* p, T* residual) const {
    T finer(0.0);
    for (std::size_t q = t.i + 1; q < t.m.size(); ++q)
      if (t.m[q] != 0.0) finer += exp(p[1] * t.log_ratio[q]) * t.m[q];
    const T denominator = T(1.0) + p[0] * finer;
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

// The optimum of a fit over one parameter vector p with its weighted residuals and their Jacobian.
struct FitSolution {
  std::vector<double> p;
  Eigen::MatrixXd J;   // d(weighted residual)/dp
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

// The one Ceres set-up every form shares: Residual(ObservationTerms) per observation over the parameter vector
// p (Residual::kParameters entries), each in its bounds, starting from p0 clamped into them.
template <typename Residual>
FitSolution solve_parameters(const std::vector<double>& x, const std::vector<EffectivenessObservation>& data,
                             const std::vector<double>& p0, const std::vector<Bounds>& bounds, int max_iterations) {
  check_observations(x, data);
  constexpr int P = Residual::kParameters;
  FitSolution s{std::vector<double>(P), {}, {}, {}, {}, {}};
  for (int k = 0; k < P; ++k) s.p[k] = bounds[k].clamp(p0[k]);
  const auto rows = static_cast<Eigen::Index>(data.size());
  s.observed.resize(rows);
  s.sigma.resize(rows);
  ceres::Problem problem;
  for (std::size_t k = 0; k < data.size(); ++k) {
    const auto& d = data[k];
    ObservationTerms t{{}, d.composition, d.class_index, d.F, d.sigma};
    for (double xq : x) t.log_ratio.push_back(std::log(xq / x[d.class_index]));
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<Residual, 1, P>(new Residual{std::move(t)}), nullptr,
                             s.p.data());
    s.observed[static_cast<Eigen::Index>(k)] = d.F;
    s.sigma[static_cast<Eigen::Index>(k)] = d.sigma;
  }
  for (int k = 0; k < P; ++k) {
    problem.SetParameterLowerBound(s.p.data(), k, bounds[k].lower);
    problem.SetParameterUpperBound(s.p.data(), k, bounds[k].upper);
  }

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

FitReport report_of(const FitSolution& s, std::vector<FittedParameter> parameters) {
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
  const auto s = solve_parameters<PowerLawResidual>(x, data, {guess.kappa * omega0, omega0}, {lambda_bounds, omega_bounds},
                                                    max_iterations);
  const double lambda = s.p[0], omega = s.p[1], kappa = lambda / omega;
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
  const auto s = solve_parameters<SaturatingResidual>(x, data, {guess.kappa, guess.omega}, {kappa_bounds, omega_bounds},
                                                      max_iterations);
  FitReport report = report_of(s, {{"kappa", s.p[0], 0.0, true, kappa_bounds.hit(s.p[0])},
                                   {"omega", s.p[1], 0.0, true, omega_bounds.hit(s.p[1])}});
  set_standard_errors(s.J, s.weighted, {&report.parameters[0], &report.parameters[1]});
  return report;
}

FitReport fit_split_power_law_effectiveness(const std::vector<double>& x,
                                            const std::vector<EffectivenessObservation>& data,
                                            SplitPowerLawGuess guess, int max_iterations) {
  const double lambda_max = std::log(kFCap) / log_size_span(x);
  const Bounds lambda_bounds{-lambda_max, lambda_max}, tau_bounds{kTauMin, kTauMax};
  const double tau0 = guess.kappa > 0.0 ? tau_bounds.clamp(1.0 / guess.kappa) : kTauMax;
  const auto s = solve_parameters<SplitPowerLawResidual>(
      x, data, {guess.kappa * guess.omega_a, guess.kappa * guess.omega_d, tau0}, {lambda_bounds, lambda_bounds, tau_bounds},
      max_iterations);
  const double lambda_a = s.p[0], lambda_d = s.p[1], tau = s.p[2];
  const double kappa = 1.0 / tau, omega_a = lambda_a * tau, omega_d = lambda_d * tau;
  const bool a_hit = lambda_bounds.hit(lambda_a), d_hit = lambda_bounds.hit(lambda_d);
  // tau at kTauMin is the two-exponent limit: kappa as large, omega_a and omega_d as small as the bound allows.
  const bool limit = tau_bounds.at_lower(tau);
  FitReport report = report_of(s, {{"kappa", kappa, 0.0, true, tau_bounds.hit(tau)},
                                   {"omega_a", omega_a, 0.0, true, a_hit || limit},
                                   {"omega_d", omega_d, 0.0, true, d_hit || limit},
                                   {"kappa_omega_a", lambda_a, 0.0, true, a_hit},
                                   {"kappa_omega_d", lambda_d, 0.0, true, d_hit}});
  // (lambda_a, lambda_d) SEs from the fit's own parameters. In the limit (tau at kTauMin) F hardly depends on
  // tau, its column is ~0 and J^T J near singular: the SEs are then those of the limit form (tau fixed), kappa's
  // is infinite and omega = lambda tau carries tau times lambda's SE.
  FittedParameter la = report.parameters[3], ld = report.parameters[4], t{"tau", tau, 0.0, true, false};
  if (limit) set_standard_errors(s.J.leftCols(2), s.weighted, {&la, &ld});
  else set_standard_errors(s.J, s.weighted, {&la, &ld, &t});
  report.parameters[3].standard_error = la.standard_error;
  report.parameters[4].standard_error = ld.standard_error;
  if (limit) {
    report.parameters[0].standard_error = std::numeric_limits<double>::infinity();
    report.parameters[1].standard_error = tau * la.standard_error;
    report.parameters[2].standard_error = tau * ld.standard_error;
    return report;
  }
  // (kappa, omega_a, omega_d) by the chain rule through lambda_a = kappa omega_a, lambda_d = kappa omega_d,
  // tau = 1/kappa.
  Eigen::MatrixXd J(s.J.rows(), 3);
  J.col(0) = omega_a * s.J.col(0) + omega_d * s.J.col(1) - s.J.col(2) / (kappa * kappa);
  J.col(1) = kappa * s.J.col(0);
  J.col(2) = kappa * s.J.col(1);
  set_standard_errors(J, s.weighted, {&report.parameters[0], &report.parameters[1], &report.parameters[2]});
  return report;
}

}  // namespace millkin::pbm
