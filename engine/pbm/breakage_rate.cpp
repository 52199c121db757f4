#include "pbm/breakage_rate.hpp"

#include <cmath>
#include <stdexcept>

namespace millkin::pbm {

double austin_specific_rate(const AustinRateParams& p, double x) {
  const double power = p.A * std::pow(x / p.x0, p.alpha);
  if (!(p.mu > 0.0)) return power;
  return power / (1.0 + std::pow(x / p.mu, p.Lambda));
}

Eigen::VectorXd austin_rates(const AustinRateParams& p, const SizeGrid& grid) {
  const auto n = static_cast<Eigen::Index>(grid.size());
  Eigen::VectorXd S(n);
  for (Eigen::Index i = 0; i + 1 < n; ++i) S[i] = austin_specific_rate(p, grid.representative(i));
  S[n - 1] = 0.0;
  return S;
}

Eigen::VectorXd tabulated_rates(const std::vector<double>& table, const SizeGrid& grid) {
  const std::size_t n = grid.size();
  if (table.size() != n && table.size() + 1 != n)
    throw std::invalid_argument("breakage rate table needs N or N-1 values");
  if (table.size() == n && table.back() != 0.0) throw std::invalid_argument("breakage rate of the sink must be 0");
  Eigen::VectorXd S = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(n));
  for (std::size_t i = 0; i < table.size(); ++i) {
    if (!(table[i] >= 0.0) || !std::isfinite(table[i]))
      throw std::invalid_argument("breakage rates must be finite and >= 0");
    S[static_cast<Eigen::Index>(i)] = table[i];
  }
  return S;
}

}  // namespace millkin::pbm
