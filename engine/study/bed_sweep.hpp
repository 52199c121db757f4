#pragma once
// The DEM sweep over beds with replicates until the stopping rule is met (method.md §4.2):
//   1. mono beds until the relative SE of their own k_i meets the reference rule (target/√2);
//   2. every other bed until the SE of F_i = k_i(bed)/k_i(mono) meets the rule for each class it holds.
// Each round submits the next replicates of every unfinished bed as one batch to the executor, so a
// parallel executor is kept busy; the order of results (and so the answer) does not depend on timing.
#include <functional>
#include <vector>

#include <nlohmann/json.hpp>

#include "breakage/energy_balance.hpp"
#include "breakage/impact_breakage_rate.hpp"
#include "breakage/mechanistic_effectiveness.hpp"
#include "breakage/stopping_rule.hpp"
#include "study/bed_analysis.hpp"
#include "study/impact_executor.hpp"
#include "study/study_spec.hpp"

namespace millkin::study {

// The dem-impact scene of replicate r of bed b (its packing seed and impact point follow from b and r),
// holding only the bed's present classes, in order (dem_scene.hpp).
using SceneBuilder = std::function<nlohmann::json(std::size_t bed, std::size_t replicate)>;

// An F from fewer particles of its class in some packing than this is mostly chance: the report flags it,
// and the PBM's default bound on F does not take its range from it.
inline constexpr int kFewParticles = 10;

struct BedResult {
  breakage::ClassRateStats k;  // grouped by packing: its SE treats the packing as the unit
  BedAnalysis analysis;
  breakage::EnergyBalanceMean energy_balance;  // where the collision energy went, mean over impacts
  std::vector<breakage::Estimate> F;  // per class; NaN where the bed holds none of the class
  // Per class, the fewest particles any replicate's packing held: a class given a mass fraction too small
  // for one particle has no F (NaN), and a handful of particles gives an F of little meaning.
  std::vector<int> fewest_particles;
  breakage::StopReason stop = breakage::StopReason::NotYet;
  std::size_t replicates() const { return k.impacts(); }
  std::size_t packings() const { return k.packings(); }
  BedResult(std::size_t classes) : k(classes), analysis(classes), fewest_particles(classes, -1) {}
};

// The beds, classes, breakage model, replicate rule and packing size come from the spec. Records come back
// in the scene's class numbering (dem_scene.hpp) and are mapped to the study's. Replicate r of a bed hits
// packing r / impacts_per_packing; rounds ask for whole packings and never stop before kMinPackings.
std::vector<BedResult> run_bed_sweep(const StudySpec& spec, const SceneBuilder& scene, ImpactExecutor& executor,
                                     const JobContext& ctx);

// Index of the mono bed of each class among beds (-1 where there is none).
std::vector<int> mono_bed_of_class(const std::vector<BedSpec>& beds, std::size_t classes);

}  // namespace millkin::study
