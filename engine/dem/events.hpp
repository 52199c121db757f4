#pragma once
// Contact events of one impact (method.md §3.4): the ImpactRecord handed to breakage, and the events as
// a table. The per-contact bookkeeping while the simulation runs is in contact_track.hpp.
#include <string>
#include <vector>

#include "common/process_result.hpp"
#include "dem/contact_event.hpp"
#include "dem/scene.hpp"
#include "dem/simulation.hpp"

namespace millkin::dem {

inline constexpr int kContactKinds = 5;

// Events so far (open contacts closed at the current time) with the particles they refer to.
ImpactRecord make_impact_record(const Simulation& sim, const Scene& scene, double ball_impact_speed);

// Columns: kind, a, b, class_a, class_b, t_first, duration, v_n, m_eff, f_n_max, overlap_max,
// elastic_work_max, energy_dissipated (kind as its enum value).
ResultArray events_table(const std::vector<ContactEvent>& events);
std::vector<std::string> events_table_columns();

}  // namespace millkin::dem
