#include "pbm/breakage_distribution.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace millkin::pbm {

double austin_cumulative_breakage(double phi, double gamma, double beta, double y) {
  return phi * std::pow(y, gamma) + (1.0 - phi) * std::pow(y, beta);
}

double austin_phi(const AustinDistributionParams& p, const SizeGrid& grid, std::size_t j) {
  if (p.delta == 0.0) return p.phi;
  return p.phi * std::pow(grid.upper(0) / grid.upper(j), p.delta);
}

Eigen::MatrixXd austin_breakage_matrix(const AustinDistributionParams& p, const SizeGrid& grid) {
  const auto n = static_cast<Eigen::Index>(grid.size());
  Eigen::MatrixXd b = Eigen::MatrixXd::Zero(n, n);
  for (Eigen::Index j = 0; j + 1 < n; ++j) {
    const double phi = austin_phi(p, grid, static_cast<std::size_t>(j));
    if (!(phi >= 0.0 && phi <= 1.0)) {
      std::ostringstream msg;
      msg << "non-normalised phi_" << j << " = " << phi << " leaves [0, 1]";
      throw std::invalid_argument(msg.str());
    }
    const double u_below = grid.upper(static_cast<std::size_t>(j + 1));
    auto B = [&](Eigen::Index i) {  // B_{i,j}; B_{N+1,j} = 0
      return i >= n ? 0.0 : austin_cumulative_breakage(phi, p.gamma, p.beta, grid.upper(static_cast<std::size_t>(i)) / u_below);
    };
    for (Eigen::Index i = j + 1; i < n; ++i) b(i, j) = B(i) - B(i + 1);
  }
  return b;
}

std::vector<std::string> breakage_matrix_problems(const Eigen::MatrixXd& b) {
  std::vector<std::string> problems;
  const Eigen::Index n = b.rows();
  if (b.cols() != n) {
    problems.push_back("b must be square");
    return problems;
  }
  for (Eigen::Index j = 0; j < n; ++j) {
    double sum = 0.0;
    for (Eigen::Index i = 0; i < n; ++i) {
      const double v = b(i, j);
      // The entry's name is built only for a problem (a stream per entry was most of make_problem's cost).
      auto where = [&] { return "b[" + std::to_string(i) + "][" + std::to_string(j) + "]"; };
      if (!std::isfinite(v) || v < 0.0) problems.push_back(where() + " must be finite and >= 0");
      else if (i <= j && v != 0.0) problems.push_back(where() + " must be 0 (nothing breaks into a coarser or the same class)");
      if (i > j) sum += v;
    }
    if (j + 1 < n && std::isfinite(sum) && std::abs(sum - 1.0) > kColumnSumTolerance) {
      std::ostringstream msg;
      msg.precision(17);
      msg << "column " << j << " sums to " << sum << ", must be 1 within " << kColumnSumTolerance;
      problems.push_back(msg.str());
    }
  }
  return problems;
}

}  // namespace millkin::pbm
