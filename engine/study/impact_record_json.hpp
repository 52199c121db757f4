#pragma once
// ImpactRecord <-> JSON, column by column (one array per field), for records that cross a process
// boundary: Slurm array tasks write them, the study collects them.
#include <nlohmann/json.hpp>

#include "dem/contact_event.hpp"

namespace millkin::study {

nlohmann::json impact_record_to_json(const dem::ImpactRecord& record);
// Throws std::invalid_argument naming the missing or inconsistent field.
dem::ImpactRecord impact_record_from_json(const nlohmann::json& j);

const char* contact_kind_name(dem::ContactKind kind);  // "ball_particle", …, "ball_plate"

}  // namespace millkin::study
