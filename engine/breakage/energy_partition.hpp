#pragma once
// How one collision's energy is shared between its two bodies (method.md §4.1, corrected Dec 2026).
// Default: in proportion to compliance c = (1 − ν²)/E, as the stiffness-based assignment of the
// commercial codes does, so each collision's energy is counted once however many particles take part.
// Two equal spheres head-on at relative speed v then each get v²/8 per unit mass — exactly what one of
// them gets from a rigid plate at v/2 — and a particle struck by a far stiffer body gets it all.
#include <array>
#include <string_view>

#include "common/registry.hpp"

namespace millkin::breakage {

enum class EnergyPartition {
  Compliance,  // default: share_p = c_p / (c_p + c_q)
  Equal,       // option: half each
  WholePair,   // comparison only: each partner charged the whole energy (double-counts particle pairs
               // against ball and plate contacts, and against the rigid-target calibration of W_min, f_Mat)
};

struct EnergyPartitionEntry {
  std::string_view name;  // "energy": {"partition": name}
  EnergyPartition key;
  // The share of a collision's energy that body p takes from its contact with body q, given both
  // compliances (>= 0).
  double (*share)(double compliance_p, double compliance_q);
};

inline constexpr std::array<EnergyPartitionEntry, 3> kEnergyPartitionEntries{{
    {"compliance", EnergyPartition::Compliance,
     [](double p, double q) {
       const double sum = p + q;
       return sum > 0.0 ? p / sum : 0.5;  // two rigid bodies share equally
     }},
    {"equal", EnergyPartition::Equal, [](double, double) { return 0.5; }},
    {"whole_pair", EnergyPartition::WholePair, [](double, double) { return 1.0; }},
}};

inline constexpr Registry<EnergyPartitionEntry> kEnergyPartitions{kEnergyPartitionEntries};

inline constexpr std::array<SchemaEnum, 2> kEnergyPartitionSchemaEnums{{
    {"dem-impact.schema.json", "/properties/energy/oneOf/1/properties/partition/enum", ""},
    {"study.schema.json", "/properties/breakage/properties/energy/oneOf/1/properties/partition/enum", ""},
}};

// A name of the registry; returns false for anything else.
inline bool parse_energy_partition(std::string_view name, EnergyPartition& out) { return kEnergyPartitions.parse(name, out); }
inline std::string_view to_string(EnergyPartition partition) { return kEnergyPartitions.of(partition).name; }

inline double energy_share(EnergyPartition partition, double compliance_p, double compliance_q) {
  return kEnergyPartitions.of(partition).share(compliance_p, compliance_q);
}

}  // namespace millkin::breakage
