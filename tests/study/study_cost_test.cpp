// The study's cost model (study/study_cost.hpp) against the study it estimates, run on the real DEM: every
// bed's impacts and packings, particles and each drop's steps must lie inside the estimated ranges.
#include <unistd.h>

#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <mutex>

#include <gtest/gtest.h>

#include "dem/impact.hpp"
#include "dem/scene.hpp"
#include "study/dem_scene.hpp"
#include "study/impact_cache.hpp"
#include "study/local_impact_executor.hpp"
#include "study/study_cost.hpp"
#include "study/study_runner.hpp"
#include "study/study_spec.hpp"

namespace millkin::study {
namespace {

TEST(StudyCost, TheRunFallsInsideTheEstimatedRanges) {
  std::ifstream in(std::string(MILLKIN_SOURCE_DIR) + "/examples/study-slurm-tiny.json");
  nlohmann::json json = nlohmann::json::parse(in);
  json["executor"] = {{"kind", "local"}, {"workers", 1}};
  const StudySpec spec = parse_study_spec(json);
  const StudyCost cost = estimate_study_cost(spec);
  ASSERT_EQ(cost.beds.size(), spec.beds.size());

  // The real DEM, with what each drop cost: its particles and steps, by bed name (task ids are "BED/rep-R").
  std::mutex mutex;
  std::map<std::string, std::vector<std::pair<std::int64_t, std::int64_t>>> drops;
  LocalImpactExecutor executor(
      [&](const nlohmann::json& scene, const JobContext& ctx) {
        const dem::ImpactResult r = dem::run_impact(dem::parse_scene(scene), ctx);
        std::lock_guard lock(mutex);
        drops[scene.dump()].push_back({r.performance.particles, r.performance.steps});
        return r.record;
      },
      1);
  const std::clock_t cpu0 = std::clock();
  const StudyOutcome out = run_study(spec, executor, JobContext());
  const double cpu_s = double(std::clock() - cpu0) / CLOCKS_PER_SEC;
  ASSERT_EQ(out.beds.size(), cost.beds.size());

  std::int64_t impacts = 0;
  for (std::size_t b = 0; b < cost.beds.size(); ++b) {
    const BedCost& c = cost.beds[b];
    const auto replicates = static_cast<std::int64_t>(out.beds[b].replicates());
    const auto packings = static_cast<std::int64_t>(out.beds[b].packings());
    EXPECT_GE(replicates, c.impacts.at_least) << c.name;
    EXPECT_LE(replicates, c.impacts.at_most) << c.name;
    EXPECT_GE(packings, c.packings.at_least) << c.name;
    EXPECT_LE(packings, c.packings.at_most) << c.name;
    impacts += replicates;
  }
  EXPECT_GE(impacts, cost.impacts.at_least);
  EXPECT_LE(impacts, cost.impacts.at_most);

  // Each drop: the particles and the step range of its bed's estimate (replicate 0's scene stands for all).
  std::size_t checked = 0;
  for (std::size_t b = 0; b < cost.beds.size(); ++b) {
    const BedCost& c = cost.beds[b];
    for (std::size_t r = 0; r < out.beds[b].replicates(); ++r) {
      const auto it = drops.find(dem_scene_for(spec, spec.beds[b], b, r).dump());
      ASSERT_NE(it, drops.end()) << c.name << " replicate " << r;
      for (const auto& [particles, steps] : it->second) {
        EXPECT_EQ(particles, c.particles) << c.name;
        EXPECT_GE(steps, c.per_impact.impact_steps.at_least) << c.name;
        EXPECT_LE(steps, c.per_impact.impact_steps.at_most) << c.name;
        ++checked;
      }
    }
  }
  EXPECT_EQ(checked, static_cast<std::size_t>(impacts));
  EXPECT_LT(0.0, cost.cpu_seconds.at_least);
  // Not asserted (the rates are one core of the benchmark machine, a cached packing skips its settling):
  // the measured CPU time beside the estimate, for docs/server.md.
  RecordProperty("cpu_seconds", std::to_string(cpu_s) + " measured, estimated [" + std::to_string(cost.cpu_seconds.at_least) +
                                    ", " + std::to_string(cost.cpu_seconds.at_most) + "]");
  RecordProperty("impacts", std::to_string(impacts) + " in [" + std::to_string(cost.impacts.at_least) + ", " +
                                std::to_string(cost.impacts.at_most) + "]");
  std::cout << to_json(cost).dump() << "\n";
  EXPECT_LE(cost.cpu_seconds.at_least, cost.cpu_seconds.at_most);
}

// Impacts a stopped run of the study left in the impact cache cost no drop; the DEM is not run here (the
// cached records are stand-ins: the estimate only asks whether a replicate's record is there).
TEST(StudyCost, ImpactsAlreadyInTheImpactCacheCostNothing) {
  const auto dir = std::filesystem::temp_directory_path() / ("millkin-cost-impacts-" + std::to_string(::getpid()));
  ::setenv("MILLKIN_DATA_DIR", dir.c_str(), 1);
  std::ifstream in(std::string(MILLKIN_SOURCE_DIR) + "/examples/study-slurm-tiny.json");
  nlohmann::json json = nlohmann::json::parse(in);
  json["executor"] = {{"kind", "local"}, {"workers", 1}};
  const StudySpec spec = parse_study_spec(json);
  const StudyCost before = estimate_study_cost(spec);
  ASSERT_EQ(before.beds.at(0).cached_impacts, 0);
  const ImpactCache cache(impact_cache_dir(spec));
  for (std::size_t r = 0; r < 2; ++r) cache.store(dem_scene_for(spec, spec.beds[0], 0, r), dem::ImpactRecord{});
  const StudyCost after = estimate_study_cost(spec);
  EXPECT_EQ(after.beds[0].cached_impacts, 2);
  EXPECT_EQ(after.beds.at(1).cached_impacts, 0);
  const BedCost& b = before.beds[0];
  const double drop_s = double(b.particles) * double(b.per_impact.impact_steps.at_most) / b.per_impact.particle_steps_per_s;
  EXPECT_NEAR(before.cpu_seconds.at_most - after.cpu_seconds.at_most, 2.0 * drop_s, 1e-9 * before.cpu_seconds.at_most);
  // Without reuse (a timing run), or on Slurm (its tasks run elsewhere), every impact is counted.
  json["dem"]["reuse_impacts"] = false;
  EXPECT_EQ(estimate_study_cost(parse_study_spec(json)).beds[0].cached_impacts, 0);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace millkin::study
