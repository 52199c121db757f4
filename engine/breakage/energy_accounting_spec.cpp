#include "breakage/energy_accounting_spec.hpp"

namespace millkin::breakage {

namespace {

// "a, b, c": the names of a registry, as the messages list them.
template <class Family>
std::string listed(const Family& family) {
  std::string out;
  for (const auto& name : family.names()) out += (out.empty() ? "" : ", ") + name;
  return out;
}

void read_definition(const nlohmann::json& v, const std::string& pointer, EnergyAccounting& out, FieldErrors& errors) {
  if (!v.is_string() || !parse_energy_definition(v.get<std::string>(), out.definition))
    errors.add(pointer, "must be one of " + listed(kEnergyDefinitions));
}

}  // namespace

EnergyAccounting parse_energy_accounting(const nlohmann::json* value, const std::string& pointer, FieldErrors& errors) {
  EnergyAccounting a;
  if (!value) return a;
  if (value->is_string()) {
    read_definition(*value, pointer, a, errors);
    return a;
  }
  if (!value->is_object()) {
    errors.add(pointer, "must be an object {definition, partition} or one of " + listed(kEnergyDefinitions));
    return a;
  }
  for (const auto& [key, v] : value->items())
    if (key != "definition" && key != "partition") errors.add(pointer + "/" + key, "unknown field (allowed: definition, partition)");
  if (value->contains("definition")) read_definition(value->at("definition"), pointer + "/definition", a, errors);
  if (value->contains("partition")) {
    const auto& p = value->at("partition");
    if (!p.is_string() || !parse_energy_partition(p.get<std::string>(), a.partition))
      errors.add(pointer + "/partition", "must be one of " + listed(kEnergyPartitions));
  }
  return a;
}

nlohmann::json to_json(const EnergyAccounting& a) {
  return {{"definition", to_string(a.definition)}, {"partition", to_string(a.partition)}};
}

}  // namespace millkin::breakage
