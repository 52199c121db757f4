#include "study/dem_runner.hpp"

#include <stdexcept>

namespace millkin::study {

// PLACEHOLDER until the DEM engine's programmatic impact API is merged: refuses rather than pretends.
ImpactRunner dem_impact_runner() {
  return [](const nlohmann::json&, const JobContext&) -> dem::ImpactRecord {
    throw std::logic_error("the DEM engine is not merged into this build yet");
  };
}

}  // namespace millkin::study
