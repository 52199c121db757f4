#include "breakage/energy_balance.hpp"

#include <algorithm>
#include <limits>

namespace millkin::breakage {

namespace {

double& body_part(EnergyBalance& b, dem::ContactKind kind, bool first_body) {
  using dem::ContactKind;
  if (first_body) return kind == ContactKind::BallPlate ? b.ball : b.particles;
  switch (kind) {
    case ContactKind::BallParticle: return b.ball;
    case ContactKind::ParticleParticle: return b.particles;
    case ContactKind::ParticlePlate: return b.plate;
    case ContactKind::ParticleWall: return b.walls;
    case ContactKind::BallPlate: return b.plate;
  }
  return b.particles;
}

double share_of(double part, double whole) { return whole > 0.0 ? part / whole : 0.0; }

}  // namespace

EnergyBalance energy_balance(const dem::ImpactRecord& record, const EnergyAccounting& accounting) {
  double ball_arrives = std::numeric_limits<double>::infinity();
  for (const auto& e : record.events)
    if (e.kind == dem::ContactKind::BallParticle) ball_arrives = std::min(ball_arrives, e.t_first);

  EnergyBalance b;
  double work = 0.0, dissipated = 0.0, pre_energy = 0.0, pre_work = 0.0, pre_dissipated = 0.0;
  for (const auto& e : record.events) {
    const double energy = collision_energy(e, accounting.definition);
    const EventCompliances c = event_compliances(record, e);
    b.collision_energy += energy;
    body_part(b, e.kind, true) += energy_share(accounting.partition, c.a, c.b) * energy;
    body_part(b, e.kind, false) += energy_share(accounting.partition, c.b, c.a) * energy;
    work += e.elastic_work_max;
    dissipated += e.energy_dissipated;
    if (e.t_first < ball_arrives) {
      b.pre_existing_events += 1.0;
      pre_energy += energy;
      pre_work += e.elastic_work_max;
      pre_dissipated += e.energy_dissipated;
    }
  }
  b.pre_existing_collision_share = share_of(pre_energy, b.collision_energy);
  b.pre_existing_elastic_work_share = share_of(pre_work, work);
  b.pre_existing_dissipated_share = share_of(pre_dissipated, dissipated);
  return b;
}

nlohmann::json to_json(const EnergyBalance& b) {
  return {{"collision_energy_J", b.collision_energy},
          {"attributed_energy_J", {{"particles", b.particles}, {"ball", b.ball}, {"plate", b.plate}, {"walls", b.walls}}},
          {"attributed_over_collision", share_of(b.attributed(), b.collision_energy)},
          {"pre_existing_contacts",
           {{"events", b.pre_existing_events},
            {"collision_energy_share", b.pre_existing_collision_share},
            {"elastic_work_share", b.pre_existing_elastic_work_share},
            {"dissipated_share", b.pre_existing_dissipated_share}}}};
}

void EnergyBalanceMean::add(const EnergyBalance& b) {
  ++n_;
  sum_.collision_energy += b.collision_energy;
  sum_.particles += b.particles;
  sum_.ball += b.ball;
  sum_.plate += b.plate;
  sum_.walls += b.walls;
  sum_.pre_existing_events += b.pre_existing_events;
  sum_.pre_existing_collision_share += b.pre_existing_collision_share;
  sum_.pre_existing_elastic_work_share += b.pre_existing_elastic_work_share;
  sum_.pre_existing_dissipated_share += b.pre_existing_dissipated_share;
}

EnergyBalance EnergyBalanceMean::mean() const {
  EnergyBalance m = sum_;
  if (n_ == 0) return m;
  const double k = 1.0 / static_cast<double>(n_);
  for (double* f : {&m.collision_energy, &m.particles, &m.ball, &m.plate, &m.walls, &m.pre_existing_events,
                    &m.pre_existing_collision_share, &m.pre_existing_elastic_work_share, &m.pre_existing_dissipated_share})
    *f *= k;
  return m;
}

}  // namespace millkin::breakage
