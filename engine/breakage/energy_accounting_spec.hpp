#pragma once
// The "energy" setting of a spec (study breakage, dem-impact), read the same way everywhere:
//   "energy": {"definition": D, "partition": P}   or the shorthand   "energy": D   (shared by compliance)
// D a name of kEnergyDefinitions (collision_energy.hpp), P of kEnergyPartitions (energy_partition.hpp).
// Default: normal_kinetic shared by compliance (method.md §4.1).
#include <string>

#include <nlohmann/json.hpp>

#include "breakage/collision_energy.hpp"
#include "common/validation.hpp"

namespace millkin::breakage {

// `value` is the setting at JSON pointer `pointer` (nullptr: absent, the default). Each bad field is added
// to errors with its pointer and the allowed values.
EnergyAccounting parse_energy_accounting(const nlohmann::json* value, const std::string& pointer, FieldErrors& errors);

// {"definition": …, "partition": …}, as reports and results name it.
nlohmann::json to_json(const EnergyAccounting& accounting);

}  // namespace millkin::breakage
