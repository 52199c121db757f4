#include "pbm/fit_effectiveness.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include <ceres/ceres.h>
#include <ceres/manifold.h>

#include "pbm/fit_bounds.hpp"
#include "pbm/fit_statistics.hpp"

namespace millkin::pbm {

namespace {

// What the model value of one observation needs: ln(x_q / x_i) for every q, the bed, the observed F_i.
struct ObservationTerms {
  std::vector<double> log_ratio;
  std::vector<double> m;
  std::size_t i;
  double F;
};

// s_i = sum_q (x_q/x_i)^omega_q m_q with omega_q = omega_coarser for q < i, omega_finer for q > i (both power laws).
template <typename T>
T weighted_sum(const ObservationTerms& t, const T& omega_coarser, const T& omega_finer) {
  T s(0.0);
  for (std::size_t q = 0; q < t.m.size(); ++q)
    if (t.m[q] != 0.0) s += exp((q < t.i ? omega_coarser : omega_finer) * t.log_ratio[q]) * t.m[q];
  return s;
}

// Each form's F_i(p) at one observation; false where the form is undefined there.
// Power law in (lambda, omega) (method.md §2.2 with kappa = lambda / omega):
// F = exp(lambda ln(s) / omega), s = sum_q exp(omega ln(x_q/x_i)) m_q.
// p = (lambda, omega).
struct PowerLawModel {
  static constexpr int kParameters = 2;
  template <typename T>
  static bool value(const ObservationTerms& t, const T* p, T& F) {
    const T s = weighted_sum(t, p[1], p[1]);
    if (!(s > T(0.0))) return false;
    F = exp(p[0] * log(s) / p[1]);
    return true;
  }
};

// Split power law in (lambda_a, lambda_d, tau) with kappa = 1/tau, omega_a = lambda_a tau, omega_d = lambda_d tau
// (effectiveness_factor.hpp): F = exp(ln(s) / tau), s = sum_{q<i} exp(lambda_a tau ln(x_q/x_i)) m_q + m_i +
// sum_{q>i} exp(lambda_d tau ln(x_q/x_i)) m_q; tau -> 0 is its two-exponent limit.
struct SplitPowerLawModel {
  static constexpr int kParameters = 3;
  template <typename T>
  static bool value(const ObservationTerms& t, const T* p, T& F) {
    const T s = weighted_sum(t, p[0] * p[2], p[1] * p[2]);
    if (!(s > T(0.0))) return false;
    F = exp(log(s) / p[2]);
    return true;
  }
};

// Saturating cushioning (method.md §2.2): F = 1 / (1 + kappa sum_{q>i} exp(omega ln(x_q/x_i)) m_q).
// p = (kappa, omega).
struct SaturatingModel {
  static constexpr int kParameters = 2;
  template <typename T>
  static bool value(const ObservationTerms& t, const T* p, T& F) {
    T finer(0.0);
    for (std::size_t q = t.i + 1; q < t.m.size(); ++q)
      if (t.m[q] != 0.0) finer += exp(p[1] * t.log_ratio[q]) * t.m[q];
    const T denominator = T(1.0) + p[0] * finer;
    if (!(denominator > T(0.0))) return false;
    F = T(1.0) / denominator;
    return true;
  }
};

// All residuals at once, whitened: L^-1 r with C = L L^T the observations' covariance and r = F_model - F (or
// ln F_model - ln F), so that their sum of squares is the generalised least-squares cost r^T C^-1 r.
template <typename Model>
struct WhitenedResiduals {
  std::vector<ObservationTerms> terms;
  Eigen::MatrixXd whitening;  // L^-1, lower triangular
  ResidualScale scale = ResidualScale::F;
  template <typename T>
  bool operator()(const T* p, T* residual) const {
    std::vector<T> raw(terms.size());
    for (std::size_t k = 0; k < terms.size(); ++k) {
      if (!Model::value(terms[k], p, raw[k])) return false;
      // Every form's F is > 0 where it is defined (an exp, or 1 over a positive denominator).
      if (scale == ResidualScale::LnF) raw[k] = log(raw[k]) - T(std::log(terms[k].F));
      else raw[k] -= T(terms[k].F);
    }
    for (Eigen::Index a = 0; a < whitening.rows(); ++a) {
      T r(0.0);
      for (Eigen::Index b = 0; b <= a; ++b)
        if (whitening(a, b) != 0.0) r += whitening(a, b) * raw[static_cast<std::size_t>(b)];
      residual[a] = r;
    }
    return true;
  }
};

struct Bounds {
  double lower, upper;
  double clamp(double v) const { return std::clamp(v, lower, upper); }
  bool at_lower(double v) const { return on_bound(v, lower); }
  bool hit(double v) const { return on_bound(v, lower) || on_bound(v, upper); }
};

// The optimum of a fit over one parameter vector p with its whitened residuals and their Jacobian.
struct FitSolution {
  std::vector<double> p;
  Eigen::MatrixXd J;   // d(whitened residual)/dp
  Eigen::VectorXd whitened, raw, observed;  // raw = F_model - F on either scale
  double initial_cost = 0.0, final_cost = 0.0;
  int iterations = 0;  // both solves, where a parameter was held on its bound
  bool converged = false;
  std::string message;
};

void check_observations(const std::vector<double>& x, const std::vector<EffectivenessObservation>& data,
                        ResidualScale scale) {
  if (data.size() < 2) throw std::invalid_argument("effectiveness fit: at least 2 observations");
  if (data.size() > kMaxObservations)
    throw std::invalid_argument("effectiveness fit: at most " + std::to_string(kMaxObservations) + " observations, got " +
                                std::to_string(data.size()));
  for (double xi : x)
    if (!(xi > 0.0)) throw std::invalid_argument("effectiveness fit: sizes must be > 0");
  for (const auto& d : data) {
    if (d.composition.size() != x.size()) throw std::invalid_argument("effectiveness fit: each composition needs N values");
    if (d.class_index >= x.size()) throw std::invalid_argument("effectiveness fit: class index out of range");
    if (!(d.sigma > 0.0) || !std::isfinite(d.sigma)) throw std::invalid_argument("effectiveness fit: sigma must be > 0");
    if (scale == ResidualScale::LnF && !(d.F > 0.0 && std::isfinite(d.F)))
      throw std::invalid_argument("effectiveness fit: an observed F must be > 0 (and finite) to fit ln F");
    double shared_variance = 0.0;
    for (std::size_t a = 0; a < d.shared.size(); ++a) {
      if (!(d.shared[a].sigma >= 0.0) || !std::isfinite(d.shared[a].sigma))
        throw std::invalid_argument("effectiveness fit: a shared error's sigma must be >= 0");
      for (std::size_t b = 0; b < a; ++b)
        if (d.shared[a].source == d.shared[b].source)
          throw std::invalid_argument("effectiveness fit: an observation names the shared source " +
                                      std::to_string(d.shared[a].source) + " twice");
      shared_variance += d.shared[a].sigma * d.shared[a].sigma;
    }
    // Strictly below: each observation keeps an error of its own, so the covariance is positive definite.
    if (!(shared_variance < d.sigma * d.sigma))
      throw std::invalid_argument("effectiveness fit: the shared parts of an observation's error must be below its sigma");
  }
}

// C_aa = sigma_a², C_ab = sum over common sources of shared_a shared_b.
Eigen::MatrixXd observation_covariance(const std::vector<EffectivenessObservation>& data) {
  const auto n = static_cast<Eigen::Index>(data.size());
  Eigen::MatrixXd C = Eigen::MatrixXd::Zero(n, n);
  for (Eigen::Index a = 0; a < n; ++a) {
    const auto& da = data[static_cast<std::size_t>(a)];
    C(a, a) = da.sigma * da.sigma;
    for (Eigen::Index b = 0; b < a; ++b)
      for (const auto& sa : da.shared)
        for (const auto& sb : data[static_cast<std::size_t>(b)].shared)
          if (sa.source == sb.source) {
            C(a, b) += sa.sigma * sb.sigma;
            C(b, a) = C(a, b);
          }
  }
  return C;
}

Eigen::MatrixXd dense_jacobian(const ceres::CRSMatrix& crs) {
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(crs.num_rows, crs.num_cols);
  for (int r = 0; r < crs.num_rows; ++r)
    for (int k = crs.rows[r]; k < crs.rows[r + 1]; ++k) J(r, crs.cols[k]) = crs.values[k];
  return J;
}

// The one Ceres set-up every form shares: the whitened residuals of Model over the parameter vector p
// (Model::kParameters entries), each in its bounds, starting from p0 clamped into them.
template <typename Model>
FitSolution solve_parameters(const std::vector<double>& x, const std::vector<EffectivenessObservation>& data,
                             const std::vector<double>& p0, const std::vector<Bounds>& bounds, int max_iterations,
                             ResidualScale scale) {
  check_observations(x, data, scale);
  constexpr int P = Model::kParameters;
  FitSolution s;
  s.p.resize(P);
  for (int k = 0; k < P; ++k) s.p[k] = bounds[k].clamp(p0[k]);
  const auto rows = static_cast<Eigen::Index>(data.size());
  const Eigen::LLT<Eigen::MatrixXd> llt(observation_covariance(data));
  if (llt.info() != Eigen::Success)
    throw std::invalid_argument("effectiveness fit: the observations' covariance is not positive definite");
  auto* residuals = new WhitenedResiduals<Model>{
      {}, llt.matrixL().solve(Eigen::MatrixXd::Identity(rows, rows)), scale};
  s.observed.resize(rows);
  for (std::size_t k = 0; k < data.size(); ++k) {
    const auto& d = data[k];
    ObservationTerms t{{}, d.composition, d.class_index, d.F};
    for (double xq : x) t.log_ratio.push_back(std::log(xq / x[d.class_index]));
    residuals->terms.push_back(std::move(t));
    s.observed[static_cast<Eigen::Index>(k)] = d.F;
  }
  const WhitenedResiduals<Model>& model = *residuals;
  ceres::Problem problem;
  problem.AddResidualBlock(
      new ceres::AutoDiffCostFunction<WhitenedResiduals<Model>, ceres::DYNAMIC, P>(residuals, static_cast<int>(rows)),
      nullptr, s.p.data());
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
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  s.initial_cost = summary.initial_cost;
  s.final_cost = summary.final_cost;
  s.iterations = static_cast<int>(summary.iterations.size());
  s.converged = summary.termination_type == ceres::CONVERGENCE;
  s.message = summary.message;

  // A parameter on its bound with the cost falling outward is held there and the others solved again
  // (fit_bounds.hpp: the power law's omega -> 0 limit, the split form's tau -> 0; by up to 0.2 of the free
  // parameters' SE on the study example otherwise).
  std::vector<double> gradient;
  problem.Evaluate(ceres::Problem::EvaluateOptions(), nullptr, nullptr, &gradient, nullptr);
  std::vector<int> held;
  for (int k = 0; k < P; ++k)
    if (held_by_bound(s.p[k], bounds[k].lower, bounds[k].upper, gradient[k])) held.push_back(k);
  if (!held.empty()) {
    for (int k : held) s.p[k] = on_bound(s.p[k], bounds[k].lower) ? bounds[k].lower : bounds[k].upper;
    if (static_cast<int>(held.size()) == P) problem.SetParameterBlockConstant(s.p.data());
    else problem.SetManifold(s.p.data(), new ceres::SubsetManifold(P, held));
    ceres::Solver::Summary polished;
    ceres::Solve(options, &problem, &polished);
    s.iterations += static_cast<int>(polished.iterations.size());
    s.final_cost = polished.final_cost;
    s.converged = polished.termination_type == ceres::CONVERGENCE;
    s.message = polished.message;
    // The Jacobian below is over every parameter, as the SEs' chain rules expect.
    if (static_cast<int>(held.size()) == P) problem.SetParameterBlockVariable(s.p.data());
    else problem.SetManifold(s.p.data(), nullptr);
  }

  std::vector<double> whitened;
  ceres::CRSMatrix crs;
  problem.Evaluate(ceres::Problem::EvaluateOptions(), nullptr, &whitened, nullptr, &crs);
  s.whitened = Eigen::Map<const Eigen::VectorXd>(whitened.data(), rows);
  s.J = dense_jacobian(crs);
  s.raw.resize(rows);
  for (Eigen::Index k = 0; k < rows; ++k) {
    double F = 0.0;
    Model::value(model.terms[static_cast<std::size_t>(k)], s.p.data(), F);
    s.raw[k] = F - s.observed[k];
  }
  return s;
}

FitReport report_of(const FitSolution& s, std::vector<FittedParameter> parameters) {
  FitReport report;
  report.parameters = std::move(parameters);
  report.initial_cost = s.initial_cost;
  report.final_cost = s.final_cost;
  report.iterations = s.iterations;
  report.converged = s.converged;
  report.message = s.message;
  set_goodness_of_fit(s.raw, s.observed, report);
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
                                      EffectivenessGuess guess, int max_iterations, ResidualScale residuals) {
  const double lambda_max = std::log(kFCap) / log_size_span(x);
  const Bounds lambda_bounds{-lambda_max, lambda_max}, omega_bounds{kOmegaMin, kOmegaMax};
  const double omega0 = omega_bounds.clamp(guess.omega);
  const auto s = solve_parameters<PowerLawModel>(x, data, {guess.kappa * omega0, omega0}, {lambda_bounds, omega_bounds},
                                                    max_iterations, residuals);
  const double lambda = s.p[0], omega = s.p[1], kappa = lambda / omega;
  const bool lambda_hit = lambda_bounds.hit(lambda), omega_hit = omega_bounds.hit(omega);
  // kappa grows without limit toward the omega -> 0 limit, so omega at its lower bound is kappa's bound too.
  FitReport report = report_of(s, {{"kappa", kappa, 0.0, true, lambda_hit || omega_bounds.at_lower(omega)},
                                   {"omega", omega, 0.0, true, omega_hit},
                                   {"kappa_omega", lambda, 0.0, true, lambda_hit}});
  FittedParameter lambda_only = report.parameters[2], omega_in_lambda_fit = report.parameters[1];
  set_standard_errors(s.J, s.whitened, {&lambda_only, &omega_in_lambda_fit});
  report.parameters[2].standard_error = lambda_only.standard_error;
  // (kappa, omega) Jacobian by the chain rule through lambda = kappa omega: d/dkappa = omega d/dlambda,
  // d/domega|kappa = kappa d/dlambda + d/domega|lambda.
  Eigen::MatrixXd J(s.J.rows(), 2);
  J.col(0) = omega * s.J.col(0);
  J.col(1) = kappa * s.J.col(0) + s.J.col(1);
  set_standard_errors(J, s.whitened, {&report.parameters[0], &report.parameters[1]});
  return report;
}

FitReport fit_saturating_effectiveness(const std::vector<double>& x, const std::vector<EffectivenessObservation>& data,
                                       EffectivenessGuess guess, int max_iterations, ResidualScale residuals) {
  log_size_span(x);
  const Bounds kappa_bounds{0.0, kFCap - 1.0}, omega_bounds{0.0, kOmegaMax};
  const auto s = solve_parameters<SaturatingModel>(x, data, {guess.kappa, guess.omega}, {kappa_bounds, omega_bounds},
                                                      max_iterations, residuals);
  FitReport report = report_of(s, {{"kappa", s.p[0], 0.0, true, kappa_bounds.hit(s.p[0])},
                                   {"omega", s.p[1], 0.0, true, omega_bounds.hit(s.p[1])}});
  set_standard_errors(s.J, s.whitened, {&report.parameters[0], &report.parameters[1]});
  return report;
}

FitReport fit_split_power_law_effectiveness(const std::vector<double>& x,
                                            const std::vector<EffectivenessObservation>& data,
                                            SplitPowerLawGuess guess, int max_iterations, ResidualScale residuals) {
  const double lambda_max = std::log(kFCap) / log_size_span(x);
  const Bounds lambda_bounds{-lambda_max, lambda_max}, tau_bounds{kTauMin, kTauMax};
  const double tau0 = guess.kappa > 0.0 ? tau_bounds.clamp(1.0 / guess.kappa) : kTauMax;
  const auto s = solve_parameters<SplitPowerLawModel>(
      x, data, {guess.kappa * guess.omega_a, guess.kappa * guess.omega_d, tau0}, {lambda_bounds, lambda_bounds, tau_bounds},
      max_iterations, residuals);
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
  if (limit) set_standard_errors(s.J.leftCols(2), s.whitened, {&la, &ld});
  else set_standard_errors(s.J, s.whitened, {&la, &ld, &t});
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
  set_standard_errors(J, s.whitened, {&report.parameters[0], &report.parameters[1], &report.parameters[2]});
  return report;
}

}  // namespace millkin::pbm
