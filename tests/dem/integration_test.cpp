// Slower checks (label integration): a settled bed of 1,000+ particles stays at rest for 1e5 steps, and
// 200k particles fit in memory (bytes per particle stated).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>

#include "dem/bed.hpp"
#include "dem/scene.hpp"
#include "dem/time_step.hpp"

namespace millkin::dem {
namespace {

Scene soft_bed_scene() {
  return parse_scene(nlohmann::json::parse(R"({
    "materials": {"glass": {"youngs_modulus": 1e6, "poisson_ratio": 0.2, "density": 2500},
                  "steel": {"youngs_modulus": 1e6, "poisson_ratio": 0.3, "density": 7800}},
    "interaction_default": {"restitution": 0.5, "friction": 0.5, "rolling_friction": 0.02},
    "classes": [{"diameter": 0.002, "material": "glass", "count": 1200}],
    "bed": {"size": [0.024, 0.024], "seed": 5, "plate_material": "steel", "cache": false,
            "settle": {"rest_speed": 0.0001, "max_time": 5.0}},
    "ball": {"diameter": 0.01, "material": "steel", "speed": 1.0}
  })"));
}

TEST(SettledBed, StaysAtRestFor1e5Steps) {
  const Scene s = soft_bed_scene();
  const double dt = choose_time_step(s, scene_time_step_limit(s));
  const SettleResult settled = settle_bed(s, insert_random(s), dt, {});
  ASSERT_TRUE(settled.at_rest) << "rms speed " << settled.rms_speed;
  Simulation sim(make_simulation_config(s, dt, false), make_particles(s, settled.bed), Ball{});
  // A stored bed keeps positions only: the tangential springs start from zero and re-develop within a
  // few contact times, with sub-percent slips. Creep is measured after that.
  sim.run(20000);
  const Particles start = sim.particles();
  double mean_z0 = 0.0;
  for (const double z : start.z) mean_z0 += z / static_cast<double>(start.size());
  sim.run(100000);
  const Particles& p = sim.particles();
  double max_move = 0.0, mean_z = 0.0, top = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double dx = p.x[i] - start.x[i] - s.bed.Lx * std::round((p.x[i] - start.x[i]) / s.bed.Lx);
    const double dy = p.y[i] - start.y[i] - s.bed.Ly * std::round((p.y[i] - start.y[i]) / s.bed.Ly);
    const double dz = p.z[i] - start.z[i];
    max_move = std::max(max_move, std::sqrt(dx * dx + dy * dy + dz * dz));
    mean_z += p.z[i] / static_cast<double>(p.size());
    top = std::max(top, p.z[i]);
  }
  const double d = 0.002;
  std::printf("1e5 steps (%.3f s): max displacement %.3g d, mean height change %.3g d\n", sim.time(), max_move / d,
              (mean_z - mean_z0) / d);
  EXPECT_LT(max_move, 0.01 * d) << "no particle creeps more than 1% of a diameter";
  EXPECT_LT(std::fabs(mean_z - mean_z0), 0.0005 * d) << "the bed does not sink or rise";
  EXPECT_LT(top, settled.bed.top()) << "no escapes";
  for (const double z : p.z) EXPECT_GT(z, 0.0);
  EXPECT_LT(std::sqrt(2.0 * sim.particle_kinetic_energy() / (1200 * start.mass[0])), 0.0001);
}

long rss_kib() {
  std::ifstream f("/proc/self/status");
  std::string key;
  long value = 0;
  while (f >> key) {
    if (key == "VmRSS:") {
      f >> value;
      return value;
    }
    f.ignore(1 << 12, '\n');
  }
  return 0;
}

TEST(Memory, TwoHundredThousandParticlesFitAndStep) {
  Scene s = soft_bed_scene();
  const int nx = 100, ny = 100, nz = 20;  // 200,000 particles on a loose lattice
  const double spacing = 0.00205;
  s.bed.Lx = s.bed.Ly = nx * spacing;
  BedParticles b;
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        b.x.push_back((i + 0.5) * spacing);
        b.y.push_back((j + 0.5) * spacing);
        b.z.push_back(0.001 + k * spacing);
        b.radius.push_back(0.001);
        b.klass.push_back(0);
      }
  const long before = rss_kib();
  const double dt = choose_time_step(s, scene_time_step_limit(s));
  Simulation sim(make_simulation_config(s, dt, true), make_particles(s, b), Ball{});
  sim.run(5);
  const long after = rss_kib();
  const double per_particle = static_cast<double>(sim.bytes()) / static_cast<double>(b.size());
  std::printf("200k particles: %.0f bytes/particle held by the simulation (events on), RSS +%.0f bytes/particle\n",
              per_particle, 1024.0 * static_cast<double>(after - before) / static_cast<double>(b.size()));
  EXPECT_EQ(sim.particles().size(), 200000u);
  // 801 bytes per particle when measured (24 Dec 2026, two threads; 1,354 when every particle held springs and
  // 64-byte event tracks for all six boundaries: a periodic bed without a ball holds the plate's only, tracks are
  // 40 B). One thread holds no per-slot reaction shares: 650 (25 Dec 2026, OMP_NUM_THREADS=1).
  EXPECT_LT(per_particle, 1100.0);
}

}  // namespace
}  // namespace millkin::dem
