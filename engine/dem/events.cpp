#include "dem/events.hpp"

#include "dem/contact/effective_properties.hpp"

namespace millkin::dem {

ImpactRecord make_impact_record(const Simulation& sim, const Scene& scene, double ball_impact_speed) {
  ImpactRecord r;
  r.events = sim.events(true);
  const Particles& p = sim.particles();
  r.particle_diameter.resize(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) r.particle_diameter[i] = 2.0 * p.radius[i];
  r.particle_mass = p.mass;
  r.particle_class = p.klass;
  auto compliance = [&](int material) {
    const MaterialProps& m = scene.materials.at(static_cast<std::size_t>(material)).props;
    return normal_compliance(m.E, m.nu);
  };
  for (const auto& c : scene.classes) {
    r.class_diameter.push_back(c.diameter);
    r.class_compliance.push_back(compliance(c.material));
  }
  r.ball_compliance = compliance(scene.ball.material);
  r.plate_compliance = compliance(scene.bed.plate_material);
  r.wall_compliance = compliance(scene.bed.wall_material);
  r.ball_mass = sim.ball().present ? sim.ball().mass : 0.0;
  r.ball_impact_speed = ball_impact_speed;
  r.simulated_time = sim.time();
  return r;
}

std::vector<std::string> events_table_columns() {
  return {"kind", "a", "b", "class_a", "class_b", "t_first", "duration", "v_n", "m_eff", "f_n_max", "overlap_max",
          "elastic_work_max", "energy_dissipated"};
}

ResultArray events_table(const std::vector<ContactEvent>& events) {
  ResultArray a;
  a.name = "dem/events";
  a.shape = {events.size(), 13};
  a.units = "kind,1,1,1,1,s,s,m/s,kg,N,m,J,J";
  std::string cols;
  for (const auto& c : events_table_columns()) cols += (cols.empty() ? "" : ",") + c;
  a.description = "one row per contact from first touch to separation; columns " + cols +
                  "; kind 0 ball-particle, 1 particle-particle, 2 particle-plate, 3 particle-wall, 4 ball-plate";
  a.values.reserve(events.size() * 13);
  for (const auto& e : events) {
    const double row[13] = {static_cast<double>(e.kind), static_cast<double>(e.a), static_cast<double>(e.b),
                            static_cast<double>(e.class_a), static_cast<double>(e.class_b), e.t_first, e.duration,
                            e.v_n, e.m_eff, e.f_n_max, e.overlap_max, e.elastic_work_max, e.energy_dissipated};
    a.values.insert(a.values.end(), row, row + 13);
  }
  return a;
}

}  // namespace millkin::dem
