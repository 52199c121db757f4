#include "dem/impact.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <random>

#include "dem/events.hpp"
#include "dem/simulation.hpp"

namespace millkin::dem {

Ball place_ball(const Scene& s, const BedParticles& bed) {
  Ball b;
  b.present = true;
  b.material = s.ball.material;
  b.set_body(0.5 * s.ball.diameter, s.materials[static_cast<std::size_t>(s.ball.material)].props.rho);
  if (s.ball.position && s.ball.velocity) {
    for (int k = 0; k < 3; ++k) b.x[k] = (*s.ball.position)[static_cast<std::size_t>(k)], b.v[k] = (*s.ball.velocity)[static_cast<std::size_t>(k)];
    return b;
  }
  double px, py;
  if (s.ball.point) {
    px = (*s.ball.point)[0];
    py = (*s.ball.point)[1];
  } else {
    std::mt19937_64 rng(s.ball.impact_seed);
    px = s.bed.Lx * (static_cast<double>(rng() >> 11) * 0x1.0p-53);
    py = s.bed.Ly * (static_cast<double>(rng() >> 11) * 0x1.0p-53);
  }
  // Height of the bed surface under the ball: highest particle the falling ball would meet.
  const double rb = b.radius;
  double top = 0.0;
  for (std::size_t i = 0; i < bed.size(); ++i) {
    double dx = bed.x[i] - px, dy = bed.y[i] - py;
    if (s.bed.periodic) dx -= s.bed.Lx * std::round(dx / s.bed.Lx), dy -= s.bed.Ly * std::round(dy / s.bed.Ly);
    const double reach = rb + bed.radius[i], h2 = dx * dx + dy * dy;
    if (h2 < reach * reach) top = std::max(top, bed.z[i] + std::sqrt(reach * reach - h2));
  }
  if (top == 0.0) top = rb;  // nothing underneath: the plate
  const double gap = s.ball.gap >= 0.0 ? s.ball.gap : 0.5 * s.min_diameter();
  const double g = -s.gravity[2];
  b.x[0] = px;
  b.x[1] = py;
  b.x[2] = top + gap;
  // Speed at the start such that it is `speed` after falling through the gap.
  b.v[2] = -std::sqrt(std::max(0.0, s.ball.speed * s.ball.speed - 2.0 * g * gap));
  return b;
}

ImpactResult run_impact(const Scene& scene, const JobContext& ctx) {
  const TimeStepLimit limit = scene_time_step_limit(scene);
  const double dt = choose_time_step(scene, limit);
  PreparedBed bed = prepare_bed(scene, dt, ctx.sub(0.0, 0.5));
  ImpactResult r = run_impact(scene, bed.bed, dt, ctx.sub(0.5, 1.0));
  r.bed_source = bed.source;
  r.bed_hash = bed.hash;
  r.bed_path = bed.path;
  r.bed_at_rest = bed.at_rest;
  return r;
}

ImpactResult run_impact(const Scene& scene, const BedParticles& given_bed, double dt, const JobContext& ctx) {
  ImpactResult r;
  const BedParticles bed = spatially_sorted(given_bed, scene.min_diameter());
  double r_min = 0.0;
  if (bed.size()) r_min = *std::min_element(bed.radius.begin(), bed.radius.end());
  r.limit = bed_time_step_limit(scene, r_min);
  r.dt = dt;
  const bool record = scene.record.events;
  Ball ball = place_ball(scene, bed);
  for (int k = 0; k < 3; ++k) r.ball_start[k] = ball.x[k];
  Simulation sim(make_simulation_config(scene, dt, record), make_particles(scene, bed), ball);

  const double ball_ke0 = sim.ball_kinetic_energy();
  auto sample = [&] {
    const double ke = sim.particle_kinetic_energy();
    r.history.t.push_back(sim.time());
    r.history.ke.push_back(ke);
    r.history.ball_z.push_back(sim.ball().x[2]);
    r.history.ball_vz.push_back(sim.ball().v[2]);
    r.max_particle_ke = std::max(r.max_particle_ke, ke);
    return ke;
  };
  sample();
  const std::int64_t every = scene.record.history_every;
  const std::int64_t max_steps = scene.end.max_steps;
  double impact_speed = 0.0, impact_ke = ball_ke0;
  bool touched = false;
  const auto t0 = std::chrono::steady_clock::now();
  while (true) {
    sim.step();
    if (!touched && sim.ball_touching()) {
      touched = true;
      impact_speed = std::hypot(sim.ball().v[0], sim.ball().v[1], sim.ball().v[2]);
      impact_ke = sim.ball_kinetic_energy();
    }
    const std::int64_t n = sim.steps();
    double ke = -1.0;
    if (n % every == 0) ke = sample();
    if (max_steps > 0) {
      if (n >= max_steps) {
        r.end_reason = "max_steps";
        break;
      }
      if (n % 1000 == 0) ctx.report(static_cast<double>(n) / static_cast<double>(max_steps), "impact");
    } else {
      if (sim.time() >= scene.end.max_time) {
        r.end_reason = "max_time";
        break;
      }
      if (n % 100 == 0) {
        if (scene.end.at_rest && touched && !sim.ball_touching() &&
            (sim.ball().v[2] > 0.0 || sim.ball_kinetic_energy() < scene.end.ke_fraction * impact_ke)) {
          if (ke < 0.0) ke = sim.particle_kinetic_energy();
          if (ke < scene.end.ke_fraction * impact_ke) {
            r.end_reason = "ball rebounded, bed at rest";
            break;
          }
        }
        if (n % 1000 == 0) ctx.report(std::min(1.0, sim.time() / scene.end.max_time), "impact");
      }
    }
    ctx.throw_if_cancelled();  // every step: one relaxed load, and a step of a big bed is tens of ms
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (r.history.t.back() != sim.time()) sample();
  r.performance.wall_s = wall;
  r.performance.steps = sim.steps();
  r.performance.particles = sim.particles().size();
  r.performance.threads = sim.threads();
  r.performance.particle_steps_per_s =
      wall > 0.0 ? static_cast<double>(sim.steps()) * static_cast<double>(sim.particles().size()) / wall : 0.0;
  for (int k = 0; k < 3; ++k) r.ball_final_velocity[k] = sim.ball().v[k];
  r.memory_bytes = sim.bytes();
  r.neighbor_rebuilds = sim.neighbor_rebuilds();
  if (record) {
    r.record = make_impact_record(sim, scene, impact_speed);
    if (scene.record.aggregates) r.aggregates = aggregate_events(r.record, scene.record.bins_per_decade, scene.energy);
  } else {
    r.record = ImpactRecord{};
    r.record.ball_mass = sim.ball().mass;
    r.record.ball_impact_speed = impact_speed;
    r.record.simulated_time = sim.time();
  }
  return r;
}

}  // namespace millkin::dem
