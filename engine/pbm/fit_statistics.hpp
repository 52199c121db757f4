#pragma once
// Standard errors and goodness of fit from the residuals and their Jacobian at a least-squares optimum.
// Kept apart from Ceres so that only the fitting .cpp files include it.
#include <vector>

#include <Eigen/Dense>

#include "pbm/fit_report.hpp"

namespace millkin::pbm {

// J: residual Jacobian (rows residuals, columns the free parameters, in the order of `free_parameters`).
// Sets standard_error = sqrt(diag((J^T J)^-1) * SSR / (n - p)); infinity where J^T J is singular or n <= p.
void set_standard_errors(const Eigen::MatrixXd& J, const Eigen::VectorXd& weighted_residuals,
                         const std::vector<FittedParameter*>& free_parameters);

// RMSE and R^2 of unweighted residuals against the observed values.
void set_goodness_of_fit(const Eigen::VectorXd& residuals, const Eigen::VectorXd& observed, FitReport& report);

}  // namespace millkin::pbm
