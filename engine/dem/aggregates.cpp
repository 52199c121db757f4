#include "dem/aggregates.hpp"

#include <cmath>

#include "breakage/energy_accounting_spec.hpp"
#include "dem/events.hpp"

namespace millkin::dem {

LogHistogram::LogHistogram(double lo_, double hi_, int per_decade) : lo(lo_), hi(hi_), bins_per_decade(per_decade) {
  counts.assign(static_cast<std::size_t>(std::lround(std::log10(hi / lo) * per_decade)), 0.0);
}

void LogHistogram::add(double v, double w) {
  if (!(v >= lo)) {
    underflow += w;
    return;
  }
  const auto k = static_cast<std::size_t>(std::floor(std::log10(v / lo) * bins_per_decade));
  if (k >= counts.size()) overflow += w;
  else counts[k] += w;
}

std::vector<double> LogHistogram::edges() const {
  std::vector<double> e;
  for (std::size_t k = 0; k <= counts.size(); ++k) e.push_back(lo * std::pow(10.0, static_cast<double>(k) / bins_per_decade));
  return e;
}

double LogHistogram::total() const {
  double t = underflow + overflow;
  for (const double c : counts) t += c;
  return t;
}

std::string impact_energy_quantity(const breakage::EnergyAccounting& accounting) {
  return std::string("W = share_p E_c / m_p (E_c ").append(breakage::to_string(accounting.definition))
      .append(", shared by ").append(breakage::to_string(accounting.partition)).append(")");
}

Aggregates aggregate_events(const ImpactRecord& r, int bins_per_decade, const breakage::EnergyAccounting& accounting) {
  Aggregates a;
  a.accounting = accounting;
  const std::size_t nc = r.class_diameter.size();
  a.classes = std::vector<ClassAggregate>(nc);
  for (auto& c : a.classes) {
    c.impact_energy = LogHistogram(kImpactEnergyLow, kImpactEnergyHigh, bins_per_decade);
    c.normal_force = LogHistogram(kNormalForceLow, kNormalForceHigh, bins_per_decade);
  }
  a.pair_counts.assign(nc * nc, 0);
  a.simulated_time = r.simulated_time;
  // Particle p of event e, given `share` of its collision energy; `dissipated` is its part of the dissipation.
  auto side = [&](std::int32_t p, const ContactEvent& e, double share, double dissipated) {
    if (p == kNotAParticle) return;
    const double m_p = r.particle_mass[static_cast<std::size_t>(p)];
    ClassAggregate& c = a.classes[static_cast<std::size_t>(r.particle_class[static_cast<std::size_t>(p)])];
    const double W = breakage::specific_energy(e, m_p, share, accounting.definition);
    ++c.collisions_by_kind[static_cast<std::size_t>(e.kind)];
    ++c.stressings;
    c.impact_energy.add(W);
    c.normal_force.add(e.f_n_max);
    c.impact_energy_sum += W;
    c.energy_dissipated += dissipated * e.energy_dissipated;
  };
  for (const auto& e : r.events) {
    ++a.by_kind[static_cast<std::size_t>(e.kind)];
    a.energy_dissipated += e.energy_dissipated;
    const bool pp = e.kind == ContactKind::ParticleParticle;
    if (e.kind != ContactKind::BallPlate) {
      const breakage::EventCompliances cmp = breakage::event_compliances(r, e);
      side(e.a, e, breakage::energy_share(accounting.partition, cmp.a, cmp.b), pp ? 0.5 : 1.0);
      if (pp) side(e.b, e, breakage::energy_share(accounting.partition, cmp.b, cmp.a), 0.5);
    }
    if (pp) {
      const auto ca = static_cast<std::size_t>(e.class_a), cb = static_cast<std::size_t>(e.class_b);
      ++a.pair_counts[ca * nc + cb];
      if (ca != cb) ++a.pair_counts[cb * nc + ca];
    }
  }
  a.energy_rate = r.simulated_time > 0.0 ? a.energy_dissipated / r.simulated_time : 0.0;
  return a;
}

nlohmann::json to_json(const Aggregates& a) {
  nlohmann::json j;
  for (int k = 0; k < kContactKinds; ++k) j["collisions"][contact_kind_name(static_cast<ContactKind>(k))] = a.by_kind[static_cast<std::size_t>(k)];
  j["particle_pair_collisions"] = a.pair_counts;
  j["energy_dissipated_J"] = a.energy_dissipated;
  j["energy_rate_W"] = a.energy_rate;
  j["impact_energy"] = {{"accounting", breakage::to_json(a.accounting)}, {"quantity", impact_energy_quantity(a.accounting)},
                        {"units", "J/kg"}};
  for (const auto& c : a.classes) {
    nlohmann::json cj;
    for (int k = 0; k < kContactKinds; ++k) cj["collisions"][contact_kind_name(static_cast<ContactKind>(k))] = c.collisions_by_kind[static_cast<std::size_t>(k)];
    cj["stressings"] = c.stressings;
    cj["impact_energy_sum_J_per_kg"] = c.impact_energy_sum;
    cj["impact_energy_mean_J_per_kg"] = c.stressings > 0 ? nlohmann::json(c.impact_energy_sum / static_cast<double>(c.stressings)) : nlohmann::json(nullptr);
    // Stressings outside the spectra's bins (dem/spectra/*): below the first edge, at or above the last.
    cj["impact_energy_outside"] = {{"below", c.impact_energy.underflow}, {"above", c.impact_energy.overflow}};
    cj["normal_force_outside"] = {{"below", c.normal_force.underflow}, {"above", c.normal_force.overflow}};
    cj["energy_dissipated_J"] = c.energy_dissipated;
    j["classes"].push_back(cj);
  }
  return j;
}

}  // namespace millkin::dem
