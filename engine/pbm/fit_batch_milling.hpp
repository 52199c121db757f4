#pragma once
// The inverse problem of batch milling: Austin S (A, alpha, mu, Lambda), Austin B (phi, gamma, beta) and
// the power-law effectiveness (kappa, omega) back-calculated from measured PSD-versus-time data.
// Residuals: the modelled minus the measured cumulative passing at every sieve u_2..u_N and every time > 0
// (P(u_1) = 1 carries no information). Each residual evaluation solves the PBM (exact when kappa = 0,
// CVODE otherwise); the Jacobian is Ceres' central difference.
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "pbm/bounded_effectiveness.hpp"
#include "pbm/breakage_distribution.hpp"
#include "pbm/breakage_rate.hpp"
#include "pbm/fit_report.hpp"
#include "pbm/problem.hpp"
#include "pbm/solver.hpp"

namespace millkin::pbm {

// The parametric model the fit varies: Austin S and B on a grid with a power-law F (kappa = 0: LTINV).
struct AustinModel {
  SizeGrid grid;
  AustinRateParams rate;
  AustinDistributionParams distribution;
  double kappa = 0.0;
  double omega = 0.0;
  double floor = kDefaultFloor;
  Eigen::VectorXd m0;
  std::optional<EffectivenessBounds> bounds{};  // on F, kept through the fit (bounded_effectiveness.hpp)

  Problem problem() const;  // throws std::invalid_argument when the parameters give no valid model
};

struct BatchMillingData {
  std::vector<double> times;  // strictly increasing, > 0
  Eigen::MatrixXd m;          // m(i, t): measured mass fraction of class i at times[t]
};

// Names accepted in `free`: A, alpha, mu, Lambda, phi, gamma, beta, kappa, omega.
inline const std::vector<std::string>& batch_milling_parameter_names() {
  static const std::vector<std::string> names = {"A", "alpha", "mu", "Lambda", "phi", "gamma", "beta", "kappa", "omega"};
  return names;
}

struct BatchMillingFit {
  FitReport report;
  AustinModel model;  // the initial model with the fitted values
};

// Throws std::invalid_argument on inconsistent data or unknown parameter names.
BatchMillingFit fit_batch_milling(const AustinModel& initial, const BatchMillingData& data,
                                  const std::vector<std::string>& free, const SolverOptions& solver = {},
                                  int max_iterations = 100);

}  // namespace millkin::pbm
