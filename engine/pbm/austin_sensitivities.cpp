#include "pbm/austin_sensitivities.hpp"

#include <cmath>
#include <stdexcept>


namespace millkin::pbm {

namespace {

bool is_rate(AustinParameter p) { return p <= AustinParameter::Lambda; }
bool is_distribution(AustinParameter p) { return p >= AustinParameter::phi && p <= AustinParameter::beta; }

// dS_i/dp at the representative sizes (breakage_rate.hpp's form), 0 for the sink.
Eigen::VectorXd rate_derivative(const AustinRateParams& r, const SizeGrid& grid, AustinParameter p) {
  const auto n = static_cast<Eigen::Index>(grid.size());
  Eigen::VectorXd dS = Eigen::VectorXd::Zero(n);
  for (Eigen::Index i = 0; i + 1 < n; ++i) {
    const double x = grid.representative(static_cast<std::size_t>(i));
    const double power = std::pow(x / r.x0, r.alpha);
    const double ratio = r.mu > 0.0 ? std::pow(x / r.mu, r.Lambda) : 0.0;  // (x/mu)^Lambda; mu <= 0: no maximum
    const double S = r.A * power / (1.0 + ratio);
    switch (p) {
      case AustinParameter::A: dS[i] = power / (1.0 + ratio); break;
      case AustinParameter::alpha: dS[i] = S * std::log(x / r.x0); break;
      case AustinParameter::mu: dS[i] = r.mu > 0.0 ? S * r.Lambda * ratio / (r.mu * (1.0 + ratio)) : 0.0; break;
      case AustinParameter::Lambda: dS[i] = r.mu > 0.0 ? -S * ratio * std::log(x / r.mu) / (1.0 + ratio) : 0.0; break;
      default: throw std::logic_error("rate_derivative: not a rate parameter");
    }
  }
  return dS;
}

// db/dp of austin_breakage_matrix: dB_ij - dB_{i+1,j} with B = phi_j y^gamma + (1 - phi_j) y^beta, y = u_i/u_{j+1}.
Eigen::MatrixXd distribution_derivative(const AustinDistributionParams& d, const SizeGrid& grid, AustinParameter p) {
  const auto n = static_cast<Eigen::Index>(grid.size());
  Eigen::MatrixXd db = Eigen::MatrixXd::Zero(n, n);
  for (Eigen::Index j = 0; j + 1 < n; ++j) {
    const double phi = austin_phi(d, grid, static_cast<std::size_t>(j));
    const double dphi_dphi1 = d.delta == 0.0 ? 1.0 : std::pow(grid.upper(0) / grid.upper(static_cast<std::size_t>(j)), d.delta);
    const double u_below = grid.upper(static_cast<std::size_t>(j + 1));
    auto dB = [&](Eigen::Index i) {  // dB_{i,j}/dp; B_{N+1,j} = 0
      if (i >= n) return 0.0;
      const double y = grid.upper(static_cast<std::size_t>(i)) / u_below;
      switch (p) {
        case AustinParameter::phi: return dphi_dphi1 * (std::pow(y, d.gamma) - std::pow(y, d.beta));
        case AustinParameter::gamma: return phi * std::pow(y, d.gamma) * std::log(y);
        case AustinParameter::beta: return (1.0 - phi) * std::pow(y, d.beta) * std::log(y);
        default: throw std::logic_error("distribution_derivative: not a distribution parameter");
      }
    };
    for (Eigen::Index i = j + 1; i < n; ++i) db(i, j) = dB(i) - dB(i + 1);
  }
  return db;
}

}  // namespace

AustinRhsDerivatives::AustinRhsDerivatives(const AustinModel& model, const Problem& problem,
                                           std::vector<AustinParameter> parameters)
    : problem_(problem),
      parameters_(std::move(parameters)),
      values_(parameter_values(model)),
      weights_(model.grid.representative_sizes(), 1.0, model.omega, model.floor),
      kappa_(model.kappa),
      floor_(model.floor) {
  for (const AustinParameter p : parameters_) {
    dS_.push_back(is_rate(p) ? rate_derivative(model.rate, model.grid, p) : Eigen::VectorXd());
    db_.push_back(is_distribution(p) ? distribution_derivative(model.distribution, model.grid, p) : Eigen::MatrixXd());
  }
  const auto& x = model.grid.representative_sizes();
  centred_log_x_.resize(static_cast<Eigen::Index>(x.size()));
  for (std::size_t i = 0; i < x.size(); ++i) centred_log_x_[static_cast<Eigen::Index>(i)] = std::log(x[i]);
  centred_log_x_.array() -= centred_log_x_.mean();
}

std::vector<double> AustinRhsDerivatives::scales() const {
  std::vector<double> out;
  for (const AustinParameter p : parameters_) {
    const double v = std::abs(values_[static_cast<std::size_t>(p)]);
    out.push_back(v > 0.0 ? v : 1.0);
  }
  return out;
}

void AustinRhsDerivatives::evaluate(const Eigen::VectorXd& m, const JacobianInner& state, Eigen::MatrixXd& dg,
                                    Eigen::MatrixXd& dbg) const {
  const Eigen::Index n = m.size();
  const Eigen::VectorXd& F = state.F;
  dg.setZero(n, static_cast<Eigen::Index>(parameters_.size()));
  dbg.setZero(n, static_cast<Eigen::Index>(parameters_.size()));
  // Which classes pass a change of F through: not clipped by a bound (the floor is handled per parameter).
  const BoundedEffectiveness* bounded = as_bounded(problem_.F.get());
  for (std::size_t j = 0; j < parameters_.size(); ++j) {
    const AustinParameter p = parameters_[j];
    auto dg_j = dg.col(static_cast<Eigen::Index>(j));
    if (is_rate(p)) {
      dg_j = dS_[j].cwiseProduct(F).cwiseProduct(m);
    } else if (is_distribution(p)) {
      km_ = state.k.cwiseProduct(m);
      dbg.col(static_cast<Eigen::Index>(j)).noalias() = db_[j].triangularView<Eigen::StrictlyLower>() * km_;
    } else {
      s_ = weights_.weighted_sums(m);
      if (p == AustinParameter::kappa) {
        // F_i = max(s_i, floor)^kappa: d/dkappa = F_i ln max(s_i, floor), floor or not (F_i = 1 at kappa = 0).
        dg_j = F.array() * s_.array().max(floor_).log();
      } else {
        // ds_i/domega = sum_q ln(x_q/x_i) W_iq m_q = [W (ln x o m)]_i - ln x_i s_i (centred ln x: same difference),
        // and kappa s_i^(kappa-1) = kappa F_i / s_i where F_i = s_i^kappa (s_i above the floor).
        const Eigen::VectorXd ds = weights_.weighted_sums(centred_log_x_.cwiseProduct(m)) - centred_log_x_.cwiseProduct(s_);
        dg_j = (s_.array() >= floor_).select(kappa_ * F.array() / s_.array() * ds.array(), 0.0);
      }
      if (bounded) dg_j = bounded->active(m).select(0.0, dg_j);
      dg_j = dg_j.cwiseProduct(problem_.S).cwiseProduct(m);
    }
  }
}

SensitivitySolution solve_austin_sensitivities(const AustinModel& model, const std::vector<double>& times,
                                               const std::vector<AustinParameter>& parameters,
                                               const SolverOptions& options, const SensitivityOptions& sensitivity) {
  const Problem problem = model.problem();
  const AustinRhsDerivatives derivatives(model, problem, parameters);
  return solve_cvode_sensitivities(problem, times, options, derivatives, sensitivity);
}

}  // namespace millkin::pbm
