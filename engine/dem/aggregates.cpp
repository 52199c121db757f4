#include "dem/aggregates.hpp"

#include <cmath>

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

Aggregates aggregate_events(const ImpactRecord& r, int bins_per_decade) {
  Aggregates a;
  const std::size_t nc = r.class_diameter.size();
  a.classes = std::vector<ClassAggregate>(nc);
  for (auto& c : a.classes) {
    c.impact_energy = LogHistogram(1e-8, 1e4, bins_per_decade);
    c.normal_force = LogHistogram(1e-6, 1e6, bins_per_decade);
  }
  a.pair_counts.assign(nc * nc, 0);
  a.simulated_time = r.simulated_time;
  auto side = [&](std::int32_t p, const ContactEvent& e, double share) {
    if (p == kNotAParticle) return;
    ClassAggregate& c = a.classes[static_cast<std::size_t>(r.particle_class[static_cast<std::size_t>(p)])];
    const double W = mass_specific_impact_energy(e.m_eff, e.v_n, r.particle_mass[static_cast<std::size_t>(p)]);
    ++c.collisions_by_kind[static_cast<std::size_t>(e.kind)];
    c.impact_energy.add(W);
    c.normal_force.add(e.f_n_max);
    c.impact_energy_sum += W;
    c.energy_dissipated += share * e.energy_dissipated;
  };
  for (const auto& e : r.events) {
    ++a.by_kind[static_cast<std::size_t>(e.kind)];
    a.energy_dissipated += e.energy_dissipated;
    const bool pp = e.kind == ContactKind::ParticleParticle;
    side(e.a, e, pp ? 0.5 : 1.0);
    side(e.b, e, 0.5);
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
  for (const auto& c : a.classes) {
    nlohmann::json cj;
    for (int k = 0; k < kContactKinds; ++k) cj["collisions"][contact_kind_name(static_cast<ContactKind>(k))] = c.collisions_by_kind[static_cast<std::size_t>(k)];
    cj["impact_energy_sum_J_per_kg"] = c.impact_energy_sum;
    cj["energy_dissipated_J"] = c.energy_dissipated;
    j["classes"].push_back(cj);
  }
  return j;
}

}  // namespace millkin::dem
