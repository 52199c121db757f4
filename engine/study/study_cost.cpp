#include "study/study_cost.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <optional>

#include "breakage/stopping_rule.hpp"
#include "dem/bed.hpp"
#include "dem/scene.hpp"
#include "study/dem_scene.hpp"
#include "study/impact_cache.hpp"
#include "study/pbm_comparison.hpp"

namespace millkin::study {

StudyCost estimate_study_cost(const StudySpec& given) {
  StudySpec spec = given;
  // A bed from the PBM's PSD gets its mass fractions from the LTINV run, as run_study does first.
  for (auto& bed : spec.beds)
    if (bed.from_pbm_time)
      bed.mass_fractions = map_psd_to_classes(spec.pbm->problem.grid, ltinv_psd_at(*spec.pbm, *bed.from_pbm_time),
                                              spec.class_diameters);
  const auto& rule = spec.replicates;
  const auto per_packing = static_cast<std::int64_t>(std::max(1, spec.dem.fidelity.impacts_per_packing));
  const auto max_impacts = static_cast<std::int64_t>(rule.max_replicates);
  // As run_rounds asks for them (bed_sweep.cpp): whole packings, at least kMinPackings, never beyond the maximum.
  const auto whole = [&](std::int64_t impacts) { return std::min(max_impacts, (impacts + per_packing - 1) / per_packing * per_packing); };
  const std::int64_t fewest = whole(std::max<std::int64_t>(static_cast<std::int64_t>(rule.min_replicates),
                                                           breakage::StoppingRule::kMinPackings * per_packing));
  const auto packings_of = [&](std::int64_t impacts) { return (impacts + per_packing - 1) / per_packing; };

  StudyCost out;
  out.workers = spec.executor.kind == ExecutorKind::Slurm ? static_cast<std::size_t>(std::max(1, spec.executor.slurm_job.max_concurrent))
                                    : spec.executor.workers;
  std::optional<ImpactCache> impacts_kept;
  if (spec.executor.kind == ExecutorKind::Local && spec.dem.reuse_impacts) impacts_kept.emplace(impact_cache_dir(spec));
  for (std::size_t b = 0; b < spec.beds.size(); ++b) {
    BedCost c;
    c.name = spec.beds[b].name;
    c.per_impact = dem::estimate_impact_cost(dem::parse_scene(dem_scene_for(spec, spec.beds[b], b, 0)));
    c.particles = c.per_impact.particles;
    c.memory_bytes = c.per_impact.memory_bytes;
    c.impacts = {fewest, std::max(fewest, max_impacts)};
    c.packings = {packings_of(c.impacts.at_least), packings_of(c.impacts.at_most)};
    // A packing whose settled bed is in the cache (an earlier study, or a run of this one) is not settled again.
    std::vector<bool> cached;
    for (std::int64_t p = 0; p < c.packings.at_most; ++p) {
      const dem::Scene scene = dem::parse_scene(dem_scene_for(spec, spec.beds[b], b, static_cast<std::size_t>(p * per_packing)));
      const std::string file = dem::bed_cache_dir(scene) + "/bed-" + dem::bed_hash(scene, c.per_impact.dt) + ".h5";
      std::error_code ec;
      cached.push_back(scene.bed.cache && std::filesystem::exists(file, ec));
    }
    const auto to_settle = [&](std::int64_t packings) {
      return packings - std::count(cached.begin(), cached.begin() + packings, true);
    };
    c.cached_packings = std::count(cached.begin(), cached.end(), true);
    // An impact a local study has simulated with this build already (a stopped run of this study) is read back.
    std::vector<bool> kept;
    if (impacts_kept)
      for (std::int64_t r = 0; r < c.impacts.at_most; ++r) {
        std::error_code ec;
        kept.push_back(std::filesystem::exists(impacts_kept->path_of(dem_scene_for(spec, spec.beds[b], b, static_cast<std::size_t>(r))), ec));
      }
    const auto to_drop = [&](std::int64_t impacts) {
      return impacts - (kept.empty() ? 0 : std::count(kept.begin(), kept.begin() + impacts, true));
    };
    c.cached_impacts = std::count(kept.begin(), kept.end(), true);
    const double n = static_cast<double>(c.particles), rate = c.per_impact.particle_steps_per_s;
    const auto seconds = [&](std::int64_t packings, std::int64_t settle, std::int64_t impacts, std::int64_t drop) {
      return n * (double(packings) * double(settle) + double(impacts) * double(drop)) / rate;
    };
    c.cpu_seconds = {seconds(to_settle(c.packings.at_least), c.per_impact.settle_steps.at_least,
                             to_drop(c.impacts.at_least), c.per_impact.impact_steps.at_least),
                     seconds(to_settle(c.packings.at_most), c.per_impact.settle_steps.at_most,
                             to_drop(c.impacts.at_most), c.per_impact.impact_steps.at_most)};
    out.impacts.at_least += c.impacts.at_least;
    out.impacts.at_most += c.impacts.at_most;
    out.packings.at_least += c.packings.at_least;
    out.packings.at_most += c.packings.at_most;
    out.cpu_seconds.at_least += c.cpu_seconds.at_least;
    out.cpu_seconds.at_most += c.cpu_seconds.at_most;
    out.peak_memory_bytes = std::max(out.peak_memory_bytes, c.memory_bytes);
    out.beds.push_back(std::move(c));
  }
  return out;
}

nlohmann::json to_json(const StudyCost& c) {
  auto range = [](const auto& r) { return nlohmann::json{{"at_least", r.at_least}, {"at_most", r.at_most}}; };
  nlohmann::json beds = nlohmann::json::array();
  for (const auto& b : c.beds)
    beds.push_back({{"name", b.name},
                    {"particles", b.particles},
                    {"memory_bytes", b.memory_bytes},
                    {"impacts", range(b.impacts)},
                    {"packings", range(b.packings)},
                    {"cached_packings", b.cached_packings},
                    {"cached_impacts", b.cached_impacts},
                    {"dt_s", b.per_impact.dt},
                    {"settle_steps_per_packing", range(b.per_impact.settle_steps)},
                    {"impact_steps_per_impact", range(b.per_impact.impact_steps)},
                    {"cpu_seconds", range(b.cpu_seconds)}});
  return {{"beds", beds},
          {"impacts", range(c.impacts)},
          {"packings", range(c.packings)},
          {"cpu_seconds", range(c.cpu_seconds)},
          {"workers", c.workers},
          {"peak_memory_bytes", c.peak_memory_bytes},
          {"note", "per bed: packings x settling + impacts x one drop (the dem-impact cost model); the stopping rule "
                   "ends a bed between the bounds; packings whose settled bed is already in the cache (cached_packings) are not settled again, impacts already in "
                   "the impact cache (cached_impacts) not simulated again, and cost nothing here; wall "
                   "time is about cpu_seconds / workers; the PBM comparison is not counted"}};
}

nlohmann::json estimate_cost(const nlohmann::json& spec) { return to_json(estimate_study_cost(parse_study_spec(spec))); }

}  // namespace millkin::study
