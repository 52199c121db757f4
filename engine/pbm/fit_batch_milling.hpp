#pragma once
// The inverse problem of batch milling: Austin S (A, alpha, mu, Lambda), Austin B (phi, gamma, beta) and
// the power-law effectiveness (kappa, omega) back-calculated from measured PSD-versus-time data.
// Residuals: the modelled minus the measured cumulative passing at every sieve u_2..u_N and every time > 0
// (P(u_1) = 1 carries no information). Each residual evaluation solves the PBM (exact when kappa = 0,
// CVODE otherwise) at tolerances tightened to rtol 1e-10, atol 1e-14; the Jacobian is dP/dp from CVODES forward
// sensitivities at the same tolerances (or Ceres' central differences, FitJacobian).
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "pbm/austin_model.hpp"
#include "pbm/fit_report.hpp"
#include "pbm/solver.hpp"

namespace millkin::pbm {

struct BatchMillingData {
  std::vector<double> times;  // strictly increasing, > 0
  Eigen::MatrixXd m;          // m(i, t): measured mass fraction of class i at times[t]
};

// How the fit gets the Jacobian of its residuals. Sensitivities (default): CVODES forward sensitivities of
// m(t), one solve per Jacobian (austin_sensitivities.hpp). CentralDifferences: Ceres' central differences,
// two full solves per free parameter per Jacobian (the method before issue 12; kept to compare with).
enum class FitJacobian { Sensitivities, CentralDifferences };

// What the fit cost: Ceres' evaluations (a Jacobian evaluation by central differences is 2 x (free parameters)
// + 1 solves, one by sensitivities one sensitivity solve) and the PBM solves they made, the final evaluation
// for the standard errors included.
struct FitEffort {
  int residual_evaluations = 0;  // Ceres' counts
  int jacobian_evaluations = 0;
  long solves = 0;               // plain PBM solves
  long sensitivity_solves = 0;   // CVODES solves with sensitivities
  long solve_steps = 0, sensitivity_solve_steps = 0;  // their CVODE steps, summed (0 for an exact solve)
};

struct BatchMillingFit {
  FitReport report;
  AustinModel model;  // the initial model with the fitted values
  FitEffort effort;
};

// Throws std::invalid_argument on inconsistent data or unknown parameter names.
BatchMillingFit fit_batch_milling(const AustinModel& initial, const BatchMillingData& data,
                                  const std::vector<std::string>& free, const SolverOptions& solver = {},
                                  int max_iterations = 100, FitJacobian jacobian = FitJacobian::Sensitivities);

}  // namespace millkin::pbm
