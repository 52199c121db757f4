#pragma once
// What a study will cost before it runs, from the dem-impact cost model (dem/cost_estimate.hpp) of each
// bed's scene: every bed runs between its fewest and most impacts (the stopping rule's whole packings, at
// least kMinPackings of them, at most max_replicates), each packing is settled once and each impact is one
// drop. CPU seconds = sum over beds of packings to settle x settling + impacts x one drop, at the DEM's
// measured one-core rate; a packing whose settled bed is in the cache costs no settling, an impact whose
// record is in the impact cache (a local study's, study/impact_cache.hpp) no drop. The study spreads
// them over its workers. The PBM comparison (milliseconds) is not counted.
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "dem/cost_estimate.hpp"
#include "study/study_spec.hpp"

namespace millkin::study {

struct SecondsRange {
  double at_least = 0.0;
  double at_most = 0.0;
};

struct BedCost {
  std::string name;
  std::int64_t particles = 0;
  double memory_bytes = 0.0;
  dem::StepRange impacts, packings;
  std::int64_t cached_packings = 0;  // of the most packings: settled beds already in the cache, not settled again
  std::int64_t cached_impacts = 0;   // of the most impacts: records already in the impact cache, not simulated again
  dem::ImpactCost per_impact;  // the dem-impact model of its first replicate: settling and one drop
  SecondsRange cpu_seconds;
};

struct StudyCost {
  std::vector<BedCost> beds;
  dem::StepRange impacts, packings;
  SecondsRange cpu_seconds;
  double peak_memory_bytes = 0.0;  // the largest bed's; workers run beds at once
  std::size_t workers = 1;
};

StudyCost estimate_study_cost(const StudySpec& spec);
nlohmann::json to_json(const StudyCost& cost);
// The registry's hook (engine/processes.cpp): parses the spec, then estimates it.
nlohmann::json estimate_cost(const nlohmann::json& spec);

}  // namespace millkin::study
