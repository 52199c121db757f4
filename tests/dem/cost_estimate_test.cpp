// The dem-impact cost estimate (issue 11, finding 4) against the run it estimates: the same particle
// count and time step, and the settling and impact steps the engine takes inside the estimated ranges.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "dem/bed.hpp"
#include "dem/cost_estimate.hpp"
#include "dem/impact.hpp"
#include "dem/scene.hpp"
#include "dem/time_step.hpp"

namespace millkin::dem {
namespace {

Scene scene_for_estimate() {
  return parse_scene(nlohmann::json::parse(R"({
    "materials": {"glass": {"youngs_modulus": 1e7, "poisson_ratio": 0.2, "density": 2500},
                  "steel": {"youngs_modulus": 1e7, "poisson_ratio": 0.3, "density": 7800}},
    "interaction_default": {"restitution": 0.5, "friction": 0.5},
    "classes": [{"diameter": 0.002, "material": "glass", "mass_fraction": 1.0}],
    "bed": {"size": [0.016, 0.016], "height": 0.004, "seed": 5, "plate_material": "steel", "cache": false},
    "ball": {"diameter": 0.006, "material": "steel", "speed": 1.0},
    "end": {"max_time": 0.02},
    "record": {"history_every": 50}
  })"));
}

TEST(CostEstimate, TheRunFallsInsideTheEstimatedRanges) {
  const Scene s = scene_for_estimate();
  const ImpactCost cost = estimate_impact_cost(s);
  const double dt = choose_time_step(s, scene_time_step_limit(s));
  EXPECT_EQ(cost.dt, dt);
  const BedParticles loose = insert_random(s);
  EXPECT_EQ(cost.particles, static_cast<std::int64_t>(loose.size()));
  const SettleResult settled = settle_bed(s, loose, dt, {});
  EXPECT_GE(settled.steps, cost.settle_steps.at_least);
  EXPECT_LE(settled.steps, cost.settle_steps.at_most);
  const ImpactResult impact = run_impact(s, settled.bed, dt, {});
  EXPECT_GE(impact.performance.steps, cost.impact_steps.at_least);
  EXPECT_LE(impact.performance.steps, cost.impact_steps.at_most);
  EXPECT_LE(cost.cpu_seconds.at_least, cost.cpu_seconds.at_most);
  EXPECT_FALSE(cost.bed_is_given);
  RecordProperty("settle_steps", std::to_string(settled.steps) + " in [" + std::to_string(cost.settle_steps.at_least) +
                                     ", " + std::to_string(cost.settle_steps.at_most) + "]");
  RecordProperty("impact_steps", std::to_string(impact.performance.steps) + " in [" +
                                     std::to_string(cost.impact_steps.at_least) + ", " +
                                     std::to_string(cost.impact_steps.at_most) + "]");
}

TEST(CostEstimate, MeasuredRatesInterpolateBetweenTheBenchmarkedSizes) {
  EXPECT_EQ(measured_particle_steps_per_s(100), 1.07e7);
  EXPECT_EQ(measured_particle_steps_per_s(198000), 6.04e6);
  EXPECT_EQ(measured_particle_steps_per_s(2'000'000), 6.04e6);
  const double mid = measured_particle_steps_per_s(30000);
  EXPECT_LT(mid, 1.05e7);
  EXPECT_GT(mid, 7.0e6);
}

}  // namespace
}  // namespace millkin::dem
