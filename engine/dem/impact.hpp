#pragma once
// The programmatic API of one ball impact (what dem_process and the study call):
//   Scene scene = parse_scene(json) or scene_for_bed(base, diameters, fractions, material);
//   ImpactResult r = run_impact(scene, ctx);          // prepares or reuses the bed, runs the impact
//   r.record (ImpactRecord for breakage), r.aggregates, r.history, r.performance.
// To run several impacts on one bed without touching the cache: prepare_bed() once, then
// run_impact(scene, bed, dt, ctx) for each speed or impact point.
#include <optional>
#include <string>
#include <vector>

#include "common/job_context.hpp"
#include "dem/aggregates.hpp"
#include "dem/bed.hpp"
#include "dem/contact_event.hpp"
#include "dem/scene.hpp"
#include "dem/time_step.hpp"

namespace millkin::dem {

struct History {
  std::vector<double> t, ke, ball_z, ball_vz;  // s, J (particles, translational + rotational), m, m/s
};

struct Performance {
  double wall_s = 0.0;               // stepping loop only
  std::int64_t steps = 0;
  std::size_t particles = 0;
  int threads = 1;
  double particle_steps_per_s = 0.0;
};

struct ImpactResult {
  ImpactRecord record;
  std::optional<Aggregates> aggregates;
  History history;
  Performance performance;
  TimeStepLimit limit;
  double dt = 0.0;
  std::string bed_source, bed_hash, bed_path;
  bool bed_at_rest = true;
  std::string end_reason;
  double ball_start[3] = {0, 0, 0};
  double ball_final_velocity[3] = {0, 0, 0};
  double max_particle_ke = 0.0;      // J
  std::size_t memory_bytes = 0;
  std::int64_t neighbor_rebuilds = 0;
};

// Where the ball starts and how fast: the scene's exact state, or above the bed top at the impact point
// (random from impact_seed when none) with the speed it must have at first touch.
Ball place_ball(const Scene& scene, const BedParticles& bed);

ImpactResult run_impact(const Scene& scene, const JobContext& ctx = {});
ImpactResult run_impact(const Scene& scene, const BedParticles& bed, double dt, const JobContext& ctx = {});

}  // namespace millkin::dem
