#include "breakage/collision_energy.hpp"

#include <stdexcept>
#include <string>

namespace millkin::breakage {

namespace {
double particle_compliance(const dem::ImpactRecord& r, std::int32_t p) {
  const auto cls = static_cast<std::size_t>(r.particle_class.at(static_cast<std::size_t>(p)));
  if (cls >= r.class_compliance.size())
    throw std::invalid_argument("impact record: no compliance for class " + std::to_string(cls) +
                                " (the record predates the energy partition; rerun the impact)");
  return r.class_compliance[cls];
}
}  // namespace

EventCompliances event_compliances(const dem::ImpactRecord& r, const dem::ContactEvent& e) {
  using dem::ContactKind;
  switch (e.kind) {
    case ContactKind::BallParticle: return {particle_compliance(r, e.a), r.ball_compliance};
    case ContactKind::ParticleParticle: return {particle_compliance(r, e.a), particle_compliance(r, e.b)};
    case ContactKind::ParticlePlate: return {particle_compliance(r, e.a), r.plate_compliance};
    case ContactKind::ParticleWall: return {particle_compliance(r, e.a), r.wall_compliance};
    case ContactKind::BallPlate: return {r.ball_compliance, r.plate_compliance};
  }
  return {};
}

double specific_energy(const dem::ContactEvent& event, double particle_mass, double share, EnergyDefinition def) {
  return share * collision_energy(event, def) / particle_mass;
}

}  // namespace millkin::breakage
