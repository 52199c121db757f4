#pragma once
// The energy of one collision and the mass-specific energy it delivers to one of its particles
// (method.md §4.1): E_c, shared between the two bodies (energy_partition.hpp), divided by m_p.
#include <array>
#include <string_view>

#include "breakage/energy_partition.hpp"
#include "common/registry.hpp"
#include "dem/contact_event.hpp"

namespace millkin::breakage {

enum class EnergyDefinition {
  NormalKinetic,  // default: E_c = ½ m* v_n², normal kinetic energy of the pair in its CM frame at first touch
  ElasticWork,    // option: elastic work stored at maximum overlap (also counts slow compressions)
};

struct EnergyDefinitionEntry {
  std::string_view name;  // "energy": name or {"definition": name}
  EnergyDefinition key;
  double (*energy)(const dem::ContactEvent& event);  // E_c in J
};

inline constexpr std::array<EnergyDefinitionEntry, 2> kEnergyDefinitionEntries{{
    {"normal_kinetic", EnergyDefinition::NormalKinetic,
     [](const dem::ContactEvent& e) { return 0.5 * e.m_eff * e.v_n * e.v_n; }},
    {"elastic_work", EnergyDefinition::ElasticWork, [](const dem::ContactEvent& e) { return e.elastic_work_max; }},
}};

inline constexpr Registry<EnergyDefinitionEntry> kEnergyDefinitions{kEnergyDefinitionEntries};

inline constexpr std::array<SchemaEnum, 4> kEnergyDefinitionSchemaEnums{{
    {"dem-impact.schema.json", "/properties/energy/oneOf/0/enum", ""},
    {"dem-impact.schema.json", "/properties/energy/oneOf/1/properties/definition/enum", ""},
    {"study.schema.json", "/properties/breakage/properties/energy/oneOf/0/enum", ""},
    {"study.schema.json", "/properties/breakage/properties/energy/oneOf/1/properties/definition/enum", ""},
}};

// A name of the registry; returns false for anything else.
inline bool parse_energy_definition(std::string_view name, EnergyDefinition& out) { return kEnergyDefinitions.parse(name, out); }
inline std::string_view to_string(EnergyDefinition def) { return kEnergyDefinitions.of(def).name; }

// What a collision's energy is and how it is shared: both together name the accounting in use.
struct EnergyAccounting {
  EnergyDefinition definition = EnergyDefinition::NormalKinetic;
  EnergyPartition partition = EnergyPartition::Compliance;
  bool operator==(const EnergyAccounting&) const = default;
};

// E_c in J: the pair's energy, before it is shared.
inline double collision_energy(const dem::ContactEvent& event, EnergyDefinition def) {
  return kEnergyDefinitions.of(def).energy(event);
}

// The two bodies of an event, as the record knows them: each one's compliance (1/Pa).
struct EventCompliances {
  double a = 0.0;  // particle a (the ball for BallPlate)
  double b = 0.0;  // particle b, or the ball, plate or wall a touched
};
// Throws std::invalid_argument if the record carries no compliances (an old or hand-made record).
EventCompliances event_compliances(const dem::ImpactRecord& record, const dem::ContactEvent& event);

// W_{c,p} in J/kg for particle p (the event's a or b) of mass particle_mass:
// share_p · E_c / m_p, with share_p from the two compliances.
double specific_energy(const dem::ContactEvent& event, double particle_mass, double share, EnergyDefinition def);

}  // namespace millkin::breakage
