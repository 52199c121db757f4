// Extremes of issue 3: real glass stiffness with the automatic time step, 10 m/s impacts, a bed of one
// particle.
#include <gtest/gtest.h>

#include <cmath>

#include "dem/impact.hpp"
#include "dem/scene.hpp"
#include "dem/time_step.hpp"

namespace millkin::dem {
namespace {

nlohmann::json stiff_scene() {
  return nlohmann::json::parse(R"({
    "materials": {"glass": {"youngs_modulus": 7e10, "poisson_ratio": 0.22, "density": 2500},
                  "steel": {"youngs_modulus": 2.1e11, "poisson_ratio": 0.3, "density": 7800}},
    "interaction_default": {"restitution": 0.7, "friction": 0.4},
    "classes": [{"diameter": 0.002, "material": "glass", "count": 1}],
    "bed": {"size": [0.03, 0.03], "plate_material": "steel", "cache": false},
    "ball": {"diameter": 0.02, "material": "steel", "speed": 10.0},
    "end": {"max_time": 0.004},
    "record": {"history_every": 20}
  })");
}

// A single layer of particles resting on the plate, not touching each other: settled by construction.
BedParticles layer(const Scene& s, int n_side, double spacing) {
  BedParticles b;
  const double r = 0.5 * s.classes[0].diameter;
  for (int i = 0; i < n_side; ++i)
    for (int j = 0; j < n_side; ++j) {
      b.x.push_back((i + 0.5) * spacing);
      b.y.push_back((j + 0.5) * spacing);
      b.z.push_back(r);
      b.radius.push_back(r);
      b.klass.push_back(0);
    }
  return b;
}

TEST(Extremes, RealGlassAt10MetresPerSecondWithAutomaticStep) {
  const Scene s = parse_scene(stiff_scene());
  const TimeStepLimit L = scene_time_step_limit(s);
  const double dt = choose_time_step(s, L);
  EXPECT_EQ(dt, L.limit);
  EXPECT_LT(dt, 1e-7);  // real stiffness: a short step, as method.md §3.2 says
  const BedParticles bed = layer(s, 10, 0.003);
  const ImpactResult r = run_impact(s, bed, dt);
  const auto& ev = r.record.events;
  ASSERT_FALSE(ev.empty());
  double f_ball = 0.0, overlap_rel = 0.0;
  int ball_hits = 0;
  for (const auto& e : ev) {
    if (e.kind == ContactKind::BallParticle) ++ball_hits, f_ball = std::max(f_ball, e.f_n_max);
    if (e.a >= 0) overlap_rel = std::max(overlap_rel, e.overlap_max / (0.5 * s.classes[0].diameter));
  }
  EXPECT_GE(ball_hits, 1);
  EXPECT_NEAR(r.record.ball_impact_speed, 10.0, 0.05);
  // Physically large: the ball's 1.6 J stored in one glass-steel Hertz contact would need delta ~ 0.33 r.
  // A blown-up step would go far past it (or through the plate).
  EXPECT_LT(overlap_rel, 0.4);
  EXPECT_GT(r.ball_final_velocity[2], 0.0) << "the ball rebounds";
  // Energy can only be lost: final ball + particle kinetic energy below the ball's impact energy.
  const double ke_ball_end = 0.5 * r.record.ball_mass *
                             (std::pow(r.ball_final_velocity[0], 2) + std::pow(r.ball_final_velocity[1], 2) +
                              std::pow(r.ball_final_velocity[2], 2));
  EXPECT_LT(ke_ball_end + r.history.ke.back(), 0.5 * r.record.ball_mass * 100.0);
  for (const double v : r.history.ke) EXPECT_TRUE(std::isfinite(v));
}

TEST(Extremes, BedOfOneParticle) {
  Scene s = parse_scene(stiff_scene());
  s.ball.speed = 2.0;
  s.end.max_time = 0.003;
  const double dt = choose_time_step(s, scene_time_step_limit(s));
  BedParticles bed = layer(s, 1, 0.03);
  bed.x[0] = bed.y[0] = 0.015;
  const ImpactResult r = run_impact(s, bed, dt);
  ASSERT_EQ(r.record.particle_mass.size(), 1u);
  int ball_particle = 0, particle_plate = 0;
  for (const auto& e : r.record.events) {
    ball_particle += e.kind == ContactKind::BallParticle;
    particle_plate += e.kind == ContactKind::ParticlePlate;
  }
  EXPECT_EQ(ball_particle, 1);
  EXPECT_GE(particle_plate, 1);
  // A ball far heavier than the particle: W = 1/2 m* v^2 / m_p close to 1/2 v^2 (method.md §4.1).
  for (const auto& e : r.record.events)
    if (e.kind == ContactKind::BallParticle) {
      const double W = 0.5 * e.m_eff * e.v_n * e.v_n / r.record.particle_mass[0];
      EXPECT_NEAR(W / (0.5 * 2.0 * 2.0), 1.0, 0.01);
    }
  EXPECT_GT(r.ball_final_velocity[2], 0.0);
}

}  // namespace
}  // namespace millkin::dem
