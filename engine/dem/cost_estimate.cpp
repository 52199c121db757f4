#include "dem/cost_estimate.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

#include "dem/bed.hpp"
#include "dem/time_step.hpp"

namespace millkin::dem {

namespace {

// (particles, particle-steps/s), docs/dem.md "scaling", one thread, median of 3.
constexpr std::array<std::pair<double, double>, 6> kMeasuredRates = {{
    {880, 1.07e7}, {3520, 1.07e7}, {14080, 1.05e7}, {56320, 7.0e6}, {126720, 6.13e6}, {198000, 6.04e6}}};

std::int64_t ceil_steps(double t, double dt) { return dt > 0.0 ? static_cast<std::int64_t>(std::ceil(t / dt)) : 0; }

}  // namespace

double measured_particle_steps_per_s(std::int64_t particles) {
  const double n = static_cast<double>(std::max<std::int64_t>(particles, 1));
  if (n <= kMeasuredRates.front().first) return kMeasuredRates.front().second;
  if (n >= kMeasuredRates.back().first) return kMeasuredRates.back().second;  // flat beyond: a lower bound on cost
  for (std::size_t k = 1; k < kMeasuredRates.size(); ++k) {
    const auto [n1, r1] = kMeasuredRates[k];
    if (n > n1) continue;
    const auto [n0, r0] = kMeasuredRates[k - 1];
    const double w = std::log(n / n0) / std::log(n1 / n0);
    return r0 + w * (r1 - r0);
  }
  return kMeasuredRates.back().second;
}

ImpactCost estimate_impact_cost(const Scene& scene) {
  ImpactCost c;
  const BedEstimate bed = estimate_bed(scene);
  c.particles = bed.particles;
  c.memory_bytes = bed.memory_bytes;
  if (!scene.bed.particles.empty()) {  // an inline bed (or one from an earlier job, through the server) is its rows
    c.particles = static_cast<std::int64_t>(scene.bed.particles.size());
    c.memory_bytes = static_cast<double>(c.particles) * kBytesPerParticle;
  }
  const TimeStepLimit limit = scene_time_step_limit(scene);
  c.dt = choose_time_step(scene, limit);
  c.dt_governed_by = limit.governed_by;
  c.bed_is_given = !scene.bed.particles.empty() || !scene.bed.from_file.empty();

  if (!c.bed_is_given) {
    // As settle_bed runs it (settle_time_steps from the loose insertion box's height): a softened phase of
    // at least the fall from that height, at most settle.max_time of simulated time; then (when softened) a
    // relaxation of at least 2000 steps.
    const SettleSpec& st = scene.bed.settle;
    double volume = 0.0;
    const auto counts = class_counts(scene);
    for (std::size_t k = 0; k < counts.size(); ++k)
      volume += static_cast<double>(counts[k]) * std::numbers::pi / 6.0 * std::pow(scene.classes[k].diameter, 3);
    const double box = volume / (st.insertion_solid_fraction * scene.bed.Lx * scene.bed.Ly) + scene.max_diameter();
    const SettleTimeSteps dts = settle_time_steps(scene, c.dt, box);
    const double fall = std::sqrt(2.0 * box / scene.gravity_magnitude());
    const std::int64_t relax = st.stiffness_scale < 1.0 ? 2000 : 0;
    c.settle_steps = {ceil_steps(std::min(fall, st.max_time), dts.softened) + relax,
                      ceil_steps(st.max_time, dts.softened) + std::max(relax, ceil_steps(st.max_time, dts.relax))};
  }
  const std::int64_t impact_max =
      scene.end.max_steps > 0 ? scene.end.max_steps : ceil_steps(scene.end.max_time, c.dt);
  // The ball must at least reach the bed: its gap at its speed (a lower bound; at_rest ends it later).
  const double gap = scene.ball.gap >= 0.0 ? scene.ball.gap : 0.5 * scene.min_diameter();
  const std::int64_t impact_min =
      scene.end.max_steps > 0 ? scene.end.max_steps
                              : std::min(impact_max, ceil_steps(gap / std::max(scene.ball.speed, 1e-9), c.dt));
  c.impact_steps = {impact_min, impact_max};

  c.particle_steps_per_s = measured_particle_steps_per_s(c.particles);
  const double n = static_cast<double>(c.particles);
  auto seconds = [&](std::int64_t steps) { return static_cast<std::int64_t>(std::ceil(n * steps / c.particle_steps_per_s)); };
  c.cpu_seconds = {seconds(c.settle_steps.at_least + c.impact_steps.at_least),
                   seconds(c.settle_steps.at_most + c.impact_steps.at_most)};
  return c;
}

nlohmann::json to_json(const ImpactCost& c) {
  auto range = [](const StepRange& r) { return nlohmann::json{{"at_least", r.at_least}, {"at_most", r.at_most}}; };
  return {{"particles", c.particles},
          {"memory_bytes", c.memory_bytes},
          {"dt_s", c.dt},
          {"dt_governed_by", c.dt_governed_by},
          {"bed_is_given", c.bed_is_given},
          {"settle_steps", range(c.settle_steps)},
          {"impact_steps", range(c.impact_steps)},
          {"particle_steps_per_s", c.particle_steps_per_s},
          {"cpu_seconds", range(c.cpu_seconds)},
          {"note", "settling is skipped when the bed is in the cache; the impact ends between the bounds "
                   "(ball rebounded and bed at rest); rates: one core, bench/dem/run.sh scaling (docs/dem.md)"}};
}

}  // namespace millkin::dem
