#include "breakage/collision_energy.hpp"

namespace millkin::breakage {

bool parse_energy_definition(std::string_view name, EnergyDefinition& out) {
  if (name == "normal_kinetic") out = EnergyDefinition::NormalKinetic;
  else if (name == "elastic_work") out = EnergyDefinition::ElasticWork;
  else return false;
  return true;
}

std::string_view to_string(EnergyDefinition def) {
  return def == EnergyDefinition::NormalKinetic ? "normal_kinetic" : "elastic_work";
}

double specific_energy(const dem::ContactEvent& event, double particle_mass, EnergyDefinition def) {
  switch (def) {
    case EnergyDefinition::NormalKinetic:
      return 0.5 * event.m_eff * event.v_n * event.v_n / particle_mass;  // method.md §4.1
    case EnergyDefinition::ElasticWork:
      return event.elastic_work_max / particle_mass;
  }
  return 0.0;
}

}  // namespace millkin::breakage
