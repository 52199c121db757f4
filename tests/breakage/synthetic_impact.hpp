#pragma once
// Hand-built impact records for the breakage tests: no DEM involved, every number known in closed form.
#include <cmath>
#include <cstdint>
#include <vector>

#include "dem/contact_event.hpp"

namespace millkin::breakage::testing {

// Compliance (1 − ν²)/E of soda-lime glass (E 63 GPa, ν 0.2), 1/Pa.
inline constexpr double kGlassCompliance = (1.0 - 0.2 * 0.2) / 6.3e10;

// A record with n particles of each listed class diameter (solid spheres of density rho), all of glass;
// ball, plate and walls rigid (compliance 0), so a particle takes the whole energy of a contact with them.
inline dem::ImpactRecord bed_of(const std::vector<double>& class_diameter, const std::vector<int>& count,
                                double rho = 2500.0) {
  dem::ImpactRecord r;
  r.class_diameter = class_diameter;
  r.class_compliance.assign(class_diameter.size(), kGlassCompliance);
  for (std::size_t c = 0; c < class_diameter.size(); ++c)
    for (int k = 0; k < count[c]; ++k) {
      const double d = class_diameter[c];
      r.particle_diameter.push_back(d);
      r.particle_mass.push_back(rho * 3.14159265358979323846 * d * d * d / 6.0);
      r.particle_class.push_back(static_cast<std::int32_t>(c));
    }
  r.ball_mass = 0.5;
  r.ball_impact_speed = 2.0;
  r.simulated_time = 1e-3;
  return r;
}

// An event of the given kind whose normal kinetic energy ½ m* v_n², per unit mass of particle a, is exactly w
// (the collision's whole energy: particle a's share of it depends on the partition).
inline dem::ContactEvent event_with_energy(const dem::ImpactRecord& r, dem::ContactKind kind, std::int32_t a,
                                           std::int32_t b, double w_for_a) {
  dem::ContactEvent e{};
  e.kind = kind;
  e.a = a;
  e.b = b;
  e.class_a = r.particle_class[a];
  e.class_b = b >= 0 ? r.particle_class[b] : dem::kNotAParticle;
  const double m_a = r.particle_mass[a];
  e.m_eff = b >= 0 ? m_a * r.particle_mass[b] / (m_a + r.particle_mass[b]) : m_a;
  e.v_n = std::sqrt(2.0 * w_for_a * m_a / e.m_eff);  // ½ m* v² / m_a = w
  e.elastic_work_max = 0.5 * w_for_a * m_a;         // half of it stored elastically
  e.duration = 1e-5;
  return e;
}

}  // namespace millkin::breakage::testing
