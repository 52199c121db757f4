#pragma once
// Mass-specific energy a contact event delivers to one of its particles (method.md §4.1).
#include <string_view>

#include "dem/contact_event.hpp"

namespace millkin::breakage {

enum class EnergyDefinition {
  NormalKinetic,  // default: W = ½ m* v_n² / m_p, normal kinetic energy of the pair in its CM frame
  ElasticWork,    // option: elastic work stored at maximum overlap / m_p (also counts slow compressions)
};

// "normal_kinetic" | "elastic_work"; returns false for anything else.
bool parse_energy_definition(std::string_view name, EnergyDefinition& out);
std::string_view to_string(EnergyDefinition def);

// W_{c,p} in J/kg for particle p of mass particle_mass stressed by event c.
double specific_energy(const dem::ContactEvent& event, double particle_mass, EnergyDefinition def);

}  // namespace millkin::breakage
