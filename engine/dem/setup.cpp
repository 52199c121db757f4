#include "dem/setup.hpp"

#include <algorithm>

namespace millkin::dem {

double BedParticles::top() const {
  double t = 0.0;
  for (std::size_t i = 0; i < size(); ++i) t = std::max(t, z[i] + radius[i]);
  return t;
}

Particles make_particles(const Scene& scene, const BedParticles& bed) {
  Particles p;
  p.resize(bed.size());
  for (std::size_t i = 0; i < bed.size(); ++i) {
    const int c = bed.klass[i];
    const int m = scene.classes[static_cast<std::size_t>(c)].material;
    p.x[i] = bed.x[i];
    p.y[i] = bed.y[i];
    p.z[i] = bed.z[i];
    p.klass[i] = c;
    p.material[i] = m;
    p.set_body(i, bed.radius[i], scene.materials[static_cast<std::size_t>(m)].props.rho);
  }
  return p;
}

SimulationConfig make_simulation_config(const Scene& scene, double dt, bool record_events) {
  SimulationConfig c;
  c.box = Box{scene.bed.Lx, scene.bed.Ly, scene.bed.periodic};
  c.plate_material = scene.bed.plate_material;
  c.wall_material = scene.bed.wall_material;
  for (int k = 0; k < 3; ++k) c.gravity[k] = scene.gravity[static_cast<std::size_t>(k)];
  c.dt = dt;
  c.skin = scene.skin_fraction * scene.min_diameter();
  c.record_events = record_events;
  c.table = make_contact_table(scene);
  return c;
}

}  // namespace millkin::dem
