#include "dem/setup.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>

namespace millkin::dem {

double BedParticles::top() const {
  double t = 0.0;
  for (std::size_t i = 0; i < size(); ++i) t = std::max(t, z[i] + radius[i]);
  return t;
}

namespace {
// Spreads the low 21 bits of v so that two zero bits separate each (for a 3-D Morton key).
std::uint64_t spread_bits(std::uint64_t v) {
  v &= 0x1fffff;
  v = (v | v << 32) & 0x1f00000000ffffull;
  v = (v | v << 16) & 0x1f0000ff0000ffull;
  v = (v | v << 8) & 0x100f00f00f00f00full;
  v = (v | v << 4) & 0x10c30c30c30c30c3ull;
  v = (v | v << 2) & 0x1249249249249249ull;
  return v;
}
}  // namespace

BedParticles spatially_sorted(const BedParticles& b, double cell) {
  const std::size_t n = b.size();
  if (n == 0 || !(cell > 0.0)) return b;
  double lo[3] = {b.x[0], b.y[0], b.z[0]};
  for (std::size_t i = 0; i < n; ++i) lo[0] = std::min(lo[0], b.x[i]), lo[1] = std::min(lo[1], b.y[i]), lo[2] = std::min(lo[2], b.z[i]);
  std::vector<std::uint64_t> key(n);
  for (std::size_t i = 0; i < n; ++i) {
    auto c = [&](double v, double l) { return static_cast<std::uint64_t>(std::max(0.0, std::floor((v - l) / cell))); };
    key[i] = spread_bits(c(b.x[i], lo[0])) | spread_bits(c(b.y[i], lo[1])) << 1 | spread_bits(c(b.z[i], lo[2])) << 2;
  }
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t c) { return key[a] < key[c]; });
  BedParticles s;
  for (const auto i : order) {
    s.x.push_back(b.x[i]);
    s.y.push_back(b.y[i]);
    s.z.push_back(b.z[i]);
    s.radius.push_back(b.radius[i]);
    s.klass.push_back(b.klass[i]);
  }
  return s;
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
