#include "pbm/fit_statistics.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace millkin::pbm {

const FittedParameter& FitReport::parameter(const std::string& name) const {
  for (const auto& p : parameters)
    if (p.name == name) return p;
  throw std::out_of_range("fit report has no parameter " + name);
}

void set_standard_errors(const Eigen::MatrixXd& J, const Eigen::VectorXd& weighted_residuals,
                         const std::vector<FittedParameter*>& free_parameters) {
  const auto p = static_cast<Eigen::Index>(free_parameters.size());
  const Eigen::Index n = weighted_residuals.size();
  for (auto* fp : free_parameters) fp->standard_error = std::numeric_limits<double>::infinity();
  if (p == 0 || n <= p || J.cols() != p) return;
  const double residual_variance = weighted_residuals.squaredNorm() / static_cast<double>(n - p);
  const Eigen::MatrixXd JtJ = J.transpose() * J;
  const Eigen::FullPivLU<Eigen::MatrixXd> lu(JtJ);
  if (!lu.isInvertible()) return;
  const Eigen::MatrixXd covariance = lu.inverse() * residual_variance;
  for (Eigen::Index k = 0; k < p; ++k)
    if (covariance(k, k) >= 0.0) free_parameters[static_cast<std::size_t>(k)]->standard_error = std::sqrt(covariance(k, k));
}

void set_goodness_of_fit(const Eigen::VectorXd& residuals, const Eigen::VectorXd& observed, FitReport& report) {
  const Eigen::Index n = residuals.size();
  report.residual_count = static_cast<std::size_t>(n);
  if (n == 0) return;
  const double ssr = residuals.squaredNorm();
  report.rmse = std::sqrt(ssr / static_cast<double>(n));
  const double sst = (observed.array() - observed.mean()).square().sum();
  report.r_squared = sst > 0.0 ? 1.0 - ssr / sst : (ssr == 0.0 ? 1.0 : 0.0);
}

}  // namespace millkin::pbm
