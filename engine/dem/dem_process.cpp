#include "dem/dem_process.hpp"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "breakage/energy_accounting_spec.hpp"
#include "breakage/energy_balance.hpp"
#include "common/host_config.hpp"
#include "common/validation.hpp"
#include "dem/bed.hpp"
#include "dem/cost_estimate.hpp"
#include "dem/events.hpp"
#include "dem/impact.hpp"
#include "dem/impact_record_json.hpp"
#include "dem/scene.hpp"
#include "dem/time_step.hpp"

namespace millkin::dem {

namespace {

ResultArray array(std::string name, std::vector<double> values, std::string units, std::string description) {
  ResultArray a;
  a.name = std::move(name);
  a.shape = {values.size()};
  a.values = std::move(values);
  a.units = std::move(units);
  a.description = std::move(description);
  return a;
}

ResultArray class_spectra(const std::string& name, const Aggregates& ag, bool energy) {
  ResultArray a;
  a.name = name;
  const std::size_t bins = ag.classes.empty() ? 0 : (energy ? ag.classes[0].impact_energy : ag.classes[0].normal_force).counts.size();
  a.shape = {ag.classes.size(), bins};
  for (const auto& c : ag.classes) {
    const auto& h = energy ? c.impact_energy : c.normal_force;
    a.values.insert(a.values.end(), h.counts.begin(), h.counts.end());
  }
  a.units = std::string(1, '1');
  a.description = energy ? "stressings of a particle per class (rows) and log bin of its mass-specific impact energy " +
                               impact_energy_quantity(ag.accounting)
                         : "stressings of a particle per class (rows) and log bin of the maximum normal force";
  if (energy)
    a.attributes = {{"energy_definition", std::string(breakage::to_string(ag.accounting.definition))},
                    {"energy_partition", std::string(breakage::to_string(ag.accounting.partition))}};
  return a;
}

// Where the host allows no paths in specs (the server), naming one is refused before anything is read:
// not even whether the file exists is told.
void refuse_host_paths(const nlohmann::json& spec) {
  if (host_config()->spec_paths || !spec.is_object() || !spec.contains("bed") || !spec.at("bed").is_object()) return;
  const nlohmann::json& bed = spec.at("bed");
  FieldErrors e;
  if (bed.contains("from_file"))
    e.add("/bed/from_file", "names a file on the server, which a spec may not: give the size and mass or height of "
                            "the bed to generate (from_file is for millkin-run only)");
  if (bed.contains("cache_dir"))
    e.add("/bed/cache_dir", "names a directory on the server, which a spec may not: the server keeps settled beds in "
                            "its data directory (cache_dir is for millkin-run only)");
  e.throw_if_any();
}

// The bed file as a summary names it: relative to the data directory ("beds/bed-HASH.h5"), so that no
// response says where the server keeps its files; a path elsewhere only where specs may name paths.
std::string reported_bed_path(const std::string& path) {
  if (path.empty()) return path;
  namespace fs = std::filesystem;
  const fs::path inside = fs::absolute(path).lexically_normal().lexically_relative(fs::absolute(data_dir()).lexically_normal());
  if (!inside.empty() && *inside.begin() != "..") return inside.generic_string();
  return host_config()->spec_paths ? path : std::string();
}

}  // namespace

void validate_spec(const nlohmann::json& spec) {
  refuse_host_paths(spec);
  const Scene scene = parse_scene(spec);
  if (!scene.bed.from_file.empty() && !std::ifstream(scene.bed.from_file)) {
    FieldErrors e;
    e.add("/bed/from_file", "cannot be read: '" + scene.bed.from_file + "'");
    e.throw_if_any();
  }
  FieldErrors size;
  check_bed_size(scene, size);
  size.throw_if_any();
  choose_time_step(scene, scene_time_step_limit(scene));
}

nlohmann::json estimate_cost(const nlohmann::json& spec) { return to_json(estimate_impact_cost(parse_scene(spec))); }

ProcessResult run_process(const nlohmann::json& spec, const JobContext& ctx) {
  refuse_host_paths(spec);
  const Scene scene = parse_scene(spec);
  const ImpactResult r = run_impact(scene, ctx);
  ProcessResult out;
  nlohmann::json& s = out.summary;
  s["process"] = "dem-impact";
  s["particles"] = r.performance.particles;
  s["dt"] = r.dt;
  s["time_step_limit"] = {{"rayleigh_time", r.limit.rayleigh_time},
                          {"contact_time", r.limit.contact_time},
                          {"speed", r.limit.speed},
                          {"limit", r.limit.limit},
                          {"governed_by", r.limit.governed_by}};
  s["bed"] = {{"source", r.bed_source}, {"hash", r.bed_hash}, {"path", reported_bed_path(r.bed_path)}, {"at_rest", r.bed_at_rest}};
  s["end_reason"] = r.end_reason;
  s["simulated_time"] = r.record.simulated_time;
  s["steps"] = r.performance.steps;
  s["ball"] = {{"start", {r.ball_start[0], r.ball_start[1], r.ball_start[2]}},
               {"impact_speed", r.record.ball_impact_speed},
               {"final_velocity", {r.ball_final_velocity[0], r.ball_final_velocity[1], r.ball_final_velocity[2]}},
               {"mass", r.record.ball_mass}};
  s["performance"] = {{"wall_s", r.performance.wall_s},
                      {"steps", r.performance.steps},
                      {"particles", r.performance.particles},
                      {"threads", r.performance.threads},
                      {"particle_steps_per_s", r.performance.particle_steps_per_s}};
  s["history"] = {{"t", r.history.t}, {"ke", r.history.ke}, {"ball_z", r.history.ball_z}, {"ball_vz", r.history.ball_vz}};
  s["max_particle_ke"] = r.max_particle_ke;
  s["memory_bytes"] = r.memory_bytes;
  s["neighbor_rebuilds"] = r.neighbor_rebuilds;
  if (scene.record.events) {
    s["events"] = r.record.events.size();
    s["energy_balance"] = breakage::to_json(breakage::energy_balance(r.record, scene.energy));
    s["energy_balance"]["accounting"] = breakage::to_json(scene.energy);
  }
  if (r.aggregates) s["aggregates"] = to_json(*r.aggregates);
  if (scene.record.impact_record) s["impact_record"] = impact_record_to_json(r.record);

  out.arrays.push_back(array("dem/history/t", r.history.t, "s", "time of each history sample"));
  out.arrays.push_back(array("dem/history/ke", r.history.ke, "J", "particle kinetic energy, translational + rotational"));
  out.arrays.push_back(array("dem/history/ball_z", r.history.ball_z, "m", "ball centre height"));
  out.arrays.push_back(array("dem/history/ball_vz", r.history.ball_vz, "m/s", "ball vertical velocity"));
  if (scene.record.events && scene.record.event_table) out.arrays.push_back(events_table(r.record.events));
  if (r.aggregates && !r.aggregates->classes.empty()) {
    out.arrays.push_back(class_spectra("dem/spectra/impact_energy", *r.aggregates, true));
    out.arrays.push_back(array("dem/spectra/impact_energy_edges", r.aggregates->classes[0].impact_energy.edges(), "J/kg",
                               "bin edges of dem/spectra/impact_energy"));
    out.arrays.push_back(class_spectra("dem/spectra/normal_force", *r.aggregates, false));
    out.arrays.push_back(array("dem/spectra/normal_force_edges", r.aggregates->classes[0].normal_force.edges(), "N",
                               "bin edges of dem/spectra/normal_force"));
  }
  ctx.report(1.0, "done");
  return out;
}

std::string text_report(const ProcessResult& result) {
  const auto& s = result.summary;
  std::ostringstream o;
  o << "dem-impact: " << s.value("particles", 0) << " particles, dt " << s.value("dt", 0.0) << " s, "
    << s.value("steps", 0) << " steps, " << s.value("simulated_time", 0.0) << " s simulated (" << s.value("end_reason", "")
    << ")\n";
  if (s.contains("bed")) o << "bed: " << s["bed"].value("source", "") << " " << s["bed"].value("path", "") << "\n";
  if (s.contains("ball"))
    o << "ball: impact speed " << s["ball"].value("impact_speed", 0.0) << " m/s, final vz "
      << s["ball"]["final_velocity"][2].get<double>() << " m/s\n";
  if (s.contains("performance"))
    o << "performance: " << s["performance"].value("wall_s", 0.0) << " s wall, "
      << s["performance"].value("particle_steps_per_s", 0.0) << " particle-steps/s on "
      << s["performance"].value("threads", 1) << " thread(s)\n";
  if (s.contains("aggregates")) {
    o << "collisions:";
    for (const auto& [k, v] : s["aggregates"]["collisions"].items()) o << " " << k << " " << v;
    o << "\nenergy dissipated " << s["aggregates"].value("energy_dissipated_J", 0.0) << " J\n";
  }
  if (s.contains("energy_balance")) {
    const auto& e = s["energy_balance"];
    const auto& a = e["attributed_energy_J"];
    o << "energy balance (" << e["accounting"].value("definition", "") << " shared by " << e["accounting"].value("partition", "")
      << "): collisions " << e.value("collision_energy_J", 0.0) << " J; particles " << a.value("particles", 0.0)
      << ", ball " << a.value("ball", 0.0) << ", plate " << a.value("plate", 0.0) << ", walls " << a.value("walls", 0.0)
      << " J (attributed / collisions " << e.value("attributed_over_collision", 0.0) << ")\n";
  }
  return o.str();
}

}  // namespace millkin::dem
