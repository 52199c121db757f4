#include "breakage/impact_breakage_rate.hpp"

#include <stdexcept>
#include <string>

namespace millkin::breakage {

bool parse_rate_form(std::string_view name, RateForm& out) {
  if (name == "rate") out = RateForm::Rate;
  else if (name == "probability") out = RateForm::Probability;
  else return false;
  return true;
}

std::string_view to_string(RateForm form) { return form == RateForm::Rate ? "rate" : "probability"; }

namespace {

void check_record(const dem::ImpactRecord& r) {
  const std::size_t n = r.particle_class.size();
  if (r.particle_diameter.size() != n || r.particle_mass.size() != n)
    throw std::invalid_argument("ImpactRecord: particle_diameter, particle_mass and particle_class differ in length");
  for (std::size_t p = 0; p < n; ++p) {
    const auto c = r.particle_class[p];
    if (c < 0 || static_cast<std::size_t>(c) >= r.class_diameter.size())
      throw std::invalid_argument("ImpactRecord: particle " + std::to_string(p) + " has class " + std::to_string(c) +
                                  " outside [0, " + std::to_string(r.class_diameter.size()) + ")");
  }
}

bool is_particle(const dem::ImpactRecord& r, std::int32_t index) {
  return index >= 0 && static_cast<std::size_t>(index) < r.particle_class.size();
}

}  // namespace

ImpactBreakage impact_breakage(const dem::ImpactRecord& record, const BreakageModel& model) {
  check_record(record);
  const std::size_t n_classes = record.class_diameter.size();
  const std::size_t n_particles = record.particle_class.size();
  ImpactBreakage out;
  out.k.assign(n_classes, 0.0);
  out.particles.assign(n_classes, 0);
  out.stress_events.assign(n_classes, 0.0);
  out.energy.assign(n_classes, 0.0);
  out.excess_energy.assign(n_classes, 0.0);
  for (std::size_t p = 0; p < n_particles; ++p) ++out.particles[record.particle_class[p]];

  // Σ_c (W_{c,p} − W_min(x_p))⁺ per particle; both forms start from it.
  std::vector<double> particle_excess(n_particles, 0.0);
  auto stress = [&](const dem::ContactEvent& e, std::int32_t p, double share) {
    if (!is_particle(record, p)) return;
    const double m_p = record.particle_mass[p];
    const double x_p = record.particle_diameter[p];
    const double w = specific_energy(e, m_p, share, model.energy.definition);
    const double excess = excess_energy(model.material, x_p, w);
    const auto cls = record.particle_class[p];
    particle_excess[p] += excess;
    out.stress_events[cls] += 1.0;
    out.energy[cls] += w * m_p;
    out.excess_energy[cls] += excess;
  };
  for (const auto& e : record.events) {
    if (!model.contacts.counts(e.kind)) continue;
    const EventCompliances c = event_compliances(record, e);
    stress(e, e.a, energy_share(model.energy.partition, c.a, c.b));
    if (e.kind == dem::ContactKind::ParticleParticle) stress(e, e.b, energy_share(model.energy.partition, c.b, c.a));
  }

  if (model.form == RateForm::Rate) {
    for (std::size_t i = 0; i < n_classes; ++i)
      if (out.particles[i] > 0)
        out.k[i] = model.material.f_mat * record.class_diameter[i] * out.excess_energy[i] / out.particles[i];
  } else {
    std::vector<double> class_mass(n_classes, 0.0);
    for (std::size_t p = 0; p < n_particles; ++p) {
      const auto cls = record.particle_class[p];
      const double m_p = record.particle_mass[p];
      class_mass[cls] += m_p;
      out.k[cls] += m_p * breakage_probability_from_excess(model.material, record.particle_diameter[p], particle_excess[p]);
    }
    for (std::size_t i = 0; i < n_classes; ++i)
      if (class_mass[i] > 0.0) out.k[i] /= class_mass[i];
  }
  return out;
}

}  // namespace millkin::breakage
