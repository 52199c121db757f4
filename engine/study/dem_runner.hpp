#pragma once
// The in-process impact runner: one dem-impact scene through the DEM engine, its ImpactRecord back.
#include "study/impact_executor.hpp"

namespace millkin::study {

ImpactRunner dem_impact_runner();

}  // namespace millkin::study
