#pragma once
// How one collision's energy is shared between its two bodies (method.md §4.1, corrected Dec 2026).
// Default: in proportion to compliance c = (1 − ν²)/E, as the stiffness-based assignment of the
// commercial codes does, so each collision's energy is counted once however many particles take part.
// Two equal spheres head-on at relative speed v then each get v²/8 per unit mass — exactly what one of
// them gets from a rigid plate at v/2 — and a particle struck by a far stiffer body gets it all.
#include <string_view>

namespace millkin::breakage {

enum class EnergyPartition {
  Compliance,  // default: share_p = c_p / (c_p + c_q)
  Equal,       // option: half each
  WholePair,   // comparison only: each partner charged the whole energy (double-counts particle pairs
               // against ball and plate contacts, and against the rigid-target calibration of W_min, f_Mat)
};

// "compliance" | "equal" | "whole_pair"; returns false for anything else.
bool parse_energy_partition(std::string_view name, EnergyPartition& out);
std::string_view to_string(EnergyPartition partition);

// The share of a collision's energy that body p takes from its contact with body q, given both
// compliances (≥ 0). Two rigid bodies share equally.
inline double energy_share(EnergyPartition partition, double compliance_p, double compliance_q) {
  switch (partition) {
    case EnergyPartition::Compliance: {
      const double sum = compliance_p + compliance_q;
      return sum > 0.0 ? compliance_p / sum : 0.5;
    }
    case EnergyPartition::Equal: return 0.5;
    case EnergyPartition::WholePair: return 1.0;
  }
  return 0.0;
}

}  // namespace millkin::breakage
