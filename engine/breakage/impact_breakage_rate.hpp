#pragma once
// Specific breakage rate per size class from the contact log of one ball impact (method.md §4.2).
#include <string_view>
#include <vector>

#include "breakage/collision_energy.hpp"
#include "breakage/contact_selection.hpp"
#include "breakage/vogel_peukert.hpp"
#include "dem/contact_event.hpp"

namespace millkin::breakage {

enum class RateForm {
  Rate,         // default: k_i = f_Mat x_i Σ_{c,p∈i} (W_{c,p} − W_min(x_p))⁺ / N_i
  Probability,  // option: mass-weighted mean over p ∈ i of P_p = 1 − exp(−f_Mat x_p Σ_c (W_{c,p} − W_min)⁺)
};

// "rate" | "probability"; returns false for anything else.
bool parse_rate_form(std::string_view name, RateForm& out);
std::string_view to_string(RateForm form);

struct BreakageModel {
  BreakageMaterial material;
  EnergyAccounting energy;  // normal kinetic energy, shared by compliance (method.md §4.1)
  ContactSelection contacts = ContactSelection::all();
  RateForm form = RateForm::Rate;
};

// Per class (index = class of the record): the breakage rate of this impact and what it came from.
struct ImpactBreakage {
  std::vector<double> k;              // per ball impact, dimensionless; 0 where the class is empty
  std::vector<int> particles;         // N_i
  std::vector<double> stress_events;  // counted (selected-kind) stressings of particles of class i
  std::vector<double> energy;         // J, Σ_{c,p∈i} W_{c,p} m_p over the selected events
  std::vector<double> excess_energy;  // J/kg, Σ_{c,p∈i} (W_{c,p} − W_min(x_p))⁺
};

// Both particles of a particle–particle contact are stressed, each with its share of the collision's
// energy (model.energy.partition), its own mass m_p and size x_p.
// x_i is the record's nominal class diameter; x_p the particle's own diameter.
ImpactBreakage impact_breakage(const dem::ImpactRecord& record, const BreakageModel& model);

}  // namespace millkin::breakage
