#pragma once
// What every least-squares fit of the PBM reports: parameters with standard errors and goodness of fit.
// Standard errors: sqrt(diag((J^T J)^-1) * SSR / (n - p)) at the optimum, J the Jacobian of the (weighted)
// residuals with respect to the free parameters (the residual variance scales the covariance).
#include <string>
#include <vector>

namespace millkin::pbm {

struct FittedParameter {
  std::string name;
  double value = 0.0;
  double standard_error = 0.0;  // 0 for a fixed parameter; infinity when J^T J is singular
  bool free = true;
  bool at_bound = false;  // the optimum lies on a bound of the fit: the value is the bound's, not the data's
};

struct FitReport {
  std::vector<FittedParameter> parameters;
  std::size_t residual_count = 0;
  double rmse = 0.0;       // sqrt(mean of squared unweighted residuals)
  double r_squared = 0.0;  // 1 - SSR / SST of the unweighted data
  double initial_cost = 0.0, final_cost = 0.0;  // Ceres cost, 0.5 * sum of squared weighted residuals
  int iterations = 0;
  bool converged = false;
  std::string message;     // Ceres' termination message

  const FittedParameter& parameter(const std::string& name) const;
};

}  // namespace millkin::pbm
