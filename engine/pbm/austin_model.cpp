#include "pbm/austin_model.hpp"

#include <memory>

namespace millkin::pbm {

Problem AustinModel::problem() const {
  std::shared_ptr<const EffectivenessFactor> F;
  if (kappa != 0.0) F = std::make_shared<PowerLawEffectiveness>(grid.representative_sizes(), kappa, omega, floor);
  if (F && bounds) F = std::make_shared<BoundedEffectiveness>(F, *bounds);
  return make_problem(grid, austin_rates(rate, grid), austin_breakage_matrix(distribution, grid), F, m0);
}

AustinParameterValues parameter_values(const AustinModel& m) {
  return {m.rate.A, m.rate.alpha, m.rate.mu, m.rate.Lambda, m.distribution.phi, m.distribution.gamma,
          m.distribution.beta, m.kappa, m.omega};
}

AustinModel with_parameter_values(AustinModel m, const AustinParameterValues& v) {
  m.rate.A = v[0];
  m.rate.alpha = v[1];
  m.rate.mu = v[2];
  m.rate.Lambda = v[3];
  m.distribution.phi = v[4];
  m.distribution.gamma = v[5];
  m.distribution.beta = v[6];
  m.kappa = v[7];
  m.omega = v[8];
  return m;
}

}  // namespace millkin::pbm
