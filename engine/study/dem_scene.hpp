#pragma once
// The dem-impact scene of one replicate of one bed, from the study's shared DEM settings. Only the
// classes the bed holds enter the scene (so a coarse mono bed is not stepped at the time step of a
// fine class it does not contain); scene class k is study class present_classes(bed)[k], and
// to_study_classes() maps a record back.
#include <cstdint>
#include <vector>

#include <nlohmann/json.hpp>

#include "dem/contact_event.hpp"
#include "study/study_spec.hpp"

namespace millkin::study {

// Study class indices with mass > 0, coarse to fine.
std::vector<int> present_classes(const BedSpec& bed);

// A seed for (base, bed, index): distinct, reproducible, independent of run order. Replicate r of bed b
// packs with index r / impacts_per_packing (so that many replicates share a settled, cached bed) and
// aims the ball with index r.
std::uint64_t derived_seed(std::uint64_t base, std::size_t bed, std::size_t index);

// The Verlet skin of the study's scenes, as a fraction of the smallest diameter (the engine's default is
// 0.1). A study's impact throws fines at up to ~3x the ball's speed, so with 0.1 rebuilding the list took
// 40 % of a paper-scale impact's time (perf). 0.25 takes that impact to 0.78x its CPU, the example
// study's draft run to 0.95x; no physics changes, only which non-touching pairs the list holds
// (docs/study.md "The study's neighbour skin").
inline constexpr double kStudyNeighborSkin = 0.25;

nlohmann::json dem_scene_for(const StudySpec& spec, const BedSpec& bed, std::size_t bed_index, std::size_t replicate);

// The DEM's bed.settle block for a fidelity: what the scenes settle with, and what a result reports of it.
nlohmann::json settle_settings(const Fidelity& f);

// Rewrites the classes of a record made from dem_scene_for(bed) into study class indices; class_diameter
// becomes the study's list, and the compliances those of the study's real, unsoftened materials (the
// energy partition must not depend on a numerical device; method.md §4.1).
void to_study_classes(dem::ImpactRecord& record, const std::vector<int>& present, const StudySpec& spec);

}  // namespace millkin::study
