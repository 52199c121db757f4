#pragma once
// ImpactRecord <-> JSON, column by column (one array per field), for records that cross a process
// boundary: dem-impact puts one in its summary when record.impact_record is set; the study's Slurm
// executor reads it back from each array task's output.
#include <nlohmann/json.hpp>

#include "dem/contact_event.hpp"

namespace millkin::dem {

nlohmann::json impact_record_to_json(const ImpactRecord& record);
// Throws std::invalid_argument naming the missing or inconsistent field.
ImpactRecord impact_record_from_json(const nlohmann::json& j);


}  // namespace millkin::dem
