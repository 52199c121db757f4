#include "study/dem_runner.hpp"

#include "dem/impact.hpp"
#include "dem/scene.hpp"

namespace millkin::study {

ImpactRunner dem_impact_runner() {
  return [](const nlohmann::json& scene_json, const JobContext& ctx) {
    const dem::Scene scene = dem::parse_scene(scene_json);
    return dem::run_impact(scene, ctx).record;  // prepares (or reuses from the cache) the bed, then drops the ball
  };
}

}  // namespace millkin::study
