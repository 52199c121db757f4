#include "dem/contact/contact_table.hpp"

#include "dem/contact/contact_models.hpp"
#include "dem/contact/effective_properties.hpp"
#include "dem/contact/linear_normal.hpp"
#include "dem/contact/tangential_laws.hpp"
#include "dem/contact/viscous_damping.hpp"

namespace millkin::dem {

ContactTable::ContactTable(NormalModel model, const std::vector<MaterialProps>& materials,
                           const std::vector<PairProps>& props, LinearModelParams linear, bool clip_normal_force)
    : model_(model), n_(static_cast<int>(materials.size())), clip_(clip_normal_force) {
  const TangentialLawEntry& tangential = kTangentialLaws.of(kContactModels.of(model).tangential);
  pairs_.resize(static_cast<std::size_t>(n_ * n_));
  for (int a = 0; a < n_; ++a)
    for (int b = 0; b < n_; ++b) {
      const MaterialProps& ma = materials[static_cast<std::size_t>(a)];
      const MaterialProps& mb = materials[static_cast<std::size_t>(b)];
      const PairProps& p = props[static_cast<std::size_t>(a * n_ + b)];
      PairCoefficients& c = pairs_[static_cast<std::size_t>(a * n_ + b)];
      c.E_star = effective_modulus(ma.E, ma.nu, mb.E, mb.nu);
      c.beta = damping_beta(p.restitution);
      c.k_n = linear.k_n;
      c.zeta = linear_damping_ratio(p.restitution);
      tangential.resolve(ma, mb, linear, c);
      c.mu_s = p.friction;
      c.mu_r = p.rolling_friction;
      c.restitution = p.restitution;
      any_friction_ = any_friction_ || c.mu_s > 0.0;
      any_rolling_ = any_rolling_ || c.mu_r > 0.0;
    }
}

}  // namespace millkin::dem
