// One thread against two on a ball impact with many contacts (issue 10 §6): final positions and every
// field of every recorded contact event.
//
// What holds: the same bits. A particle's force is summed in one order that the neighbour list alone fixes
// (its row in slot order, plus its partners' reactions summed in ascending slot, then plate, walls, ball;
// simulation.hpp), so the thread count cannot change it. One thread adds each reaction at once, two store
// them and gather: this test is also what shows the two paths add the same numbers in the same order.
// Before that order was fixed (each thread summed into its own buffer, buffers added in thread order) this
// test measured 9,314 of 9,600 coordinates different (2.1e-12 relative) and event fields up to 7.8e-7
// apart; it asserted 1e-10 and 1e-5 then.
// Checked here: every coordinate and every event field exactly equal (a stricter form of the issue's
// 1e-12 relative), so any change of summation order, a race or a lost contribution fails.
//
// A lattice bed of 3,200 spheres (radii spread 3 %, so the
// contacts are not symmetric) overlapping their neighbours by up to 1 % of a diameter, a steel ball at
// 2 m/s, friction and rolling resistance on, events recorded; 1,500 steps. The thread count is set
// explicitly (the engine's default would give one thread below 4,000 particles).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <nlohmann/json.hpp>

#include "dem/impact.hpp"
#include "dem/scene.hpp"
#include "dem/setup.hpp"
#include "dem/time_step.hpp"

namespace millkin::dem {
namespace {

struct ImpactRun {
  Particles p;
  std::vector<ContactEvent> events;
};

ImpactRun impact_on_lattice(int threads, int steps) {
  const Scene s = parse_scene(nlohmann::json::parse(R"({
    "materials": {"glass": {"youngs_modulus": 1e6, "poisson_ratio": 0.2, "density": 2500},
                  "steel": {"youngs_modulus": 1e7, "poisson_ratio": 0.3, "density": 7800}},
    "interaction_default": {"restitution": 0.5, "friction": 0.5, "rolling_friction": 0.02},
    "classes": [{"diameter": 0.002, "material": "glass", "count": 3200}],
    "bed": {"size": [0.0396, 0.0396], "seed": 5, "plate_material": "steel", "cache": false},
    "ball": {"diameter": 0.01, "material": "steel", "speed": 2.0, "point": [0.0198, 0.0198]}
  })"));
  BedParticles b;
  const int nx = 20, ny = 20, nz = 8;
  const double spacing = 0.00198;
  unsigned state = 12345u;  // a fixed LCG: the same radii in every run
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        state = state * 1664525u + 1013904223u;
        const double r = 0.001 * (0.97 + 0.03 * static_cast<double>(state >> 8) / 16777216.0);
        b.x.push_back((i + 0.5) * spacing);
        b.y.push_back((j + 0.5) * spacing);
        b.z.push_back(0.001 + k * spacing);
        b.radius.push_back(r);
        b.klass.push_back(0);
      }
  const double dt = choose_time_step(s, scene_time_step_limit(s));
  SimulationConfig c = make_simulation_config(s, dt, true);
  c.threads = threads;
  Simulation sim(c, make_particles(s, b), place_ball(s, b));
  EXPECT_EQ(sim.threads(), threads);
  sim.run(steps);
  return {sim.particles(), sim.events(true)};
}

TEST(Threads, OneAndTwoThreadsAgreeOnPositionsAndEveryEventField) {
  const int steps = 1500;
  const ImpactRun one = impact_on_lattice(1, steps), two = impact_on_lattice(2, steps);
  ASSERT_EQ(one.p.size(), two.p.size());
  double worst_x = 0.0;
  std::size_t differ_x = 0;
  for (std::size_t i = 0; i < one.p.size(); ++i)
    for (const auto v : {&Particles::x, &Particles::y, &Particles::z}) {
      const double a = (one.p.*v)[i], b = (two.p.*v)[i];
      worst_x = std::max(worst_x, std::fabs(a - b) / std::max(std::fabs(a), 1e-3));
      differ_x += a != b;
    }
  ASSERT_EQ(one.events.size(), two.events.size());
  std::size_t ball_events = 0, differ_e = 0;
  double worst_e = 0.0, worst_field[8] = {0, 0, 0, 0, 0, 0, 0, 0};
  auto rel = [](double a, double b) { return a == b ? 0.0 : std::fabs(a - b) / std::max(std::fabs(a), std::fabs(b)); };
  for (std::size_t k = 0; k < one.events.size(); ++k) {
    const ContactEvent &a = one.events[k], &b = two.events[k];
    ball_events += a.kind == ContactKind::BallParticle;
    EXPECT_EQ(a.kind, b.kind) << k;
    EXPECT_EQ(a.a, b.a) << k;
    EXPECT_EQ(a.b, b.b) << k;
    EXPECT_EQ(a.class_a, b.class_a) << k;
    EXPECT_EQ(a.class_b, b.class_b) << k;
    EXPECT_EQ(a.t_first, b.t_first) << k;
    EXPECT_EQ(a.duration, b.duration) << k;
    EXPECT_EQ(a.m_eff, b.m_eff) << k;
    int q = 0;
    for (const auto f : {&ContactEvent::t_first, &ContactEvent::duration, &ContactEvent::v_n, &ContactEvent::m_eff,
                         &ContactEvent::f_n_max, &ContactEvent::overlap_max, &ContactEvent::elastic_work_max,
                         &ContactEvent::energy_dissipated}) {
      worst_field[q] = std::max(worst_field[q], rel(a.*f, b.*f));
      worst_e = std::max(worst_e, rel(a.*f, b.*f));
      differ_e += a.*f != b.*f;
      ++q;
    }
  }
  std::printf("%zu events (%zu ball-particle); positions: %zu of %zu differ, worst %.3g relative; "
              "event fields: %zu differ, worst %.3g relative\n",
              one.events.size(), ball_events, differ_x, 3 * one.p.size(), worst_x, differ_e, worst_e);
  std::printf("worst relative difference by field: t_first %.2g, duration %.2g, v_n %.2g, m_eff %.2g, f_n_max %.2g, "
              "overlap_max %.2g, elastic_work_max %.2g, energy_dissipated %.2g\n",
              worst_field[0], worst_field[1], worst_field[2], worst_field[3], worst_field[4], worst_field[5],
              worst_field[6], worst_field[7]);
  EXPECT_GT(ball_events, 20u) << "the ball must hit the bed for the test to mean anything";
  EXPECT_EQ(differ_x, 0u) << "worst " << worst_x << " relative";
  EXPECT_EQ(differ_e, 0u) << "worst " << worst_e << " relative";
}

}  // namespace
}  // namespace millkin::dem
