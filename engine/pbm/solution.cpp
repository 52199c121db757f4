#include "pbm/solution.hpp"

#include <cmath>

namespace millkin::pbm {

Eigen::VectorXd cumulative_passing(const Eigen::VectorXd& m) {
  const Eigen::Index n = m.size();
  Eigen::VectorXd P(n);
  double finer = 0.0;
  for (Eigen::Index i = n - 1; i >= 0; --i) {
    finer += m[i];
    P[i] = finer;
  }
  return P;
}

std::optional<double> characteristic_size(const SizeGrid& grid, const Eigen::VectorXd& m, double p) {
  const Eigen::VectorXd P = cumulative_passing(m);
  const Eigen::Index n = P.size();
  if (!(p > P[n - 1]) || !(p <= P[0])) return std::nullopt;
  // Find the class i with P(u_{i+1}) < p <= P(u_i): the size lies in [u_{i+1}, u_i].
  for (Eigen::Index i = n - 2; i >= 0; --i) {
    if (p <= P[i]) {
      const double lo = std::log(grid.upper(static_cast<std::size_t>(i + 1)));
      const double hi = std::log(grid.upper(static_cast<std::size_t>(i)));
      const double t = (p - P[i + 1]) / (P[i] - P[i + 1]);
      return std::exp(lo + t * (hi - lo));
    }
  }
  return std::nullopt;
}

}  // namespace millkin::pbm
