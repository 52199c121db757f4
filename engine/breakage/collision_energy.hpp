#pragma once
// The energy of one collision and the mass-specific energy it delivers to one of its particles
// (method.md §4.1): E_c, shared between the two bodies (energy_partition.hpp), divided by m_p.
#include <string_view>

#include "breakage/energy_partition.hpp"
#include "dem/contact_event.hpp"

namespace millkin::breakage {

enum class EnergyDefinition {
  NormalKinetic,  // default: E_c = ½ m* v_n², normal kinetic energy of the pair in its CM frame at first touch
  ElasticWork,    // option: elastic work stored at maximum overlap (also counts slow compressions)
};

// "normal_kinetic" | "elastic_work"; returns false for anything else.
bool parse_energy_definition(std::string_view name, EnergyDefinition& out);
std::string_view to_string(EnergyDefinition def);

// What a collision's energy is and how it is shared: both together name the accounting in use.
struct EnergyAccounting {
  EnergyDefinition definition = EnergyDefinition::NormalKinetic;
  EnergyPartition partition = EnergyPartition::Compliance;
};

// E_c in J: the pair's energy, before it is shared.
double collision_energy(const dem::ContactEvent& event, EnergyDefinition def);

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
