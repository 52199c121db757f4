#include "study/dem_scene.hpp"

#include <cmath>
#include <stdexcept>

#include "dem/contact/effective_properties.hpp"
#include "dem/scene.hpp"

namespace millkin::study {

std::vector<int> present_classes(const BedSpec& bed) {
  std::vector<int> p;
  for (std::size_t i = 0; i < bed.mass_fractions.size(); ++i)
    if (bed.mass_fractions[i] > 0.0) p.push_back(static_cast<int>(i));
  return p;
}

std::uint64_t derived_seed(std::uint64_t base, std::size_t bed, std::size_t replicate) {
  // splitmix64 of the three, kept below 2^62 so every JSON reader takes it as an integer.
  std::uint64_t z = base * 0x9E3779B97F4A7C15ull + (bed + 1) * 0xBF58476D1CE4E5B9ull + (replicate + 1) * 0x94D049BB133111EBull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return (z ^ (z >> 31)) >> 2;
}

namespace {
nlohmann::json material(const MaterialProperties& m, double e_scale) {
  return {{"youngs_modulus", m.youngs_modulus * e_scale}, {"poisson_ratio", m.poisson_ratio}, {"density", m.density}};
}
}  // namespace

nlohmann::json settle_settings(const Fidelity& f) {
  return {{"stiffness_scale", f.settle_stiffness_scale},
          {"rest_speed", f.settle_rest_speed},
          {"contact_fraction_scale", f.settle_contact_fraction_scale}};
}

nlohmann::json dem_scene_for(const StudySpec& spec, const BedSpec& bed, std::size_t bed_index, std::size_t replicate) {
  const DemSettings& d = spec.dem;
  const Fidelity& f = d.fidelity;
  const double lateral = d.lateral_size * f.lateral_scale;
  nlohmann::json classes = nlohmann::json::array();
  for (int i : present_classes(bed))
    classes.push_back({{"diameter", spec.class_diameters[i]}, {"material", "particle"}, {"mass_fraction", bed.mass_fractions[i]}});
  nlohmann::json bed_json = {{"size", {lateral, lateral}}, {"plate_material", "plate"},
                             {"seed", derived_seed(d.seed, bed_index, replicate / f.impacts_per_packing)},
                             {"settle", settle_settings(f)}};
  if (!d.bed_cache_dir.empty()) bed_json["cache_dir"] = d.bed_cache_dir;
  // Same height as the given lateral size: the bed mass scales with the area.
  if (d.target == BedTarget::SameMass) bed_json["mass"] = d.bed_mass * f.lateral_scale * f.lateral_scale;
  else bed_json["height"] = d.bed_height;
  nlohmann::json ball = {{"diameter", d.ball_diameter}, {"material", "ball"}, {"speed", d.impact_speed},
                         {"impact_seed", derived_seed(d.seed + 1, bed_index, replicate)}};
  if (d.random_impact_point) ball["point"] = "random";
  else ball["point"] = {0.5 * lateral, 0.5 * lateral};
  // Softening applies to every body, so the particle/ball stiffness ratio stays as given.
  nlohmann::json scene = {
      {"materials",
       {{"particle", material(d.particle, f.youngs_modulus_scale)},
        {"ball", material(d.ball, f.youngs_modulus_scale)},
        {"plate", material(d.plate, f.youngs_modulus_scale)}}},
      {"interaction_default", {{"restitution", d.restitution}, {"friction", d.friction}, {"rolling_friction", d.rolling_friction}}},
      {"classes", classes},
      {"bed", bed_json},
      {"ball", ball},
      {"time_step", {{"rayleigh_fraction", dem::kDefaultRayleighFraction * f.dt_fraction},
                     {"contact_fraction", dem::kDefaultContactFraction * f.dt_fraction}}},
      {"record", {{"events", true}, {"event_table", false}, {"aggregates", false}, {"history_every", 100000000}}},
      {"neighbor", {{"skin", kStudyNeighborSkin}}},
  };
  if (d.max_time > 0.0) scene["end"] = {{"max_time", d.max_time}};
  return scene;
}

void to_study_classes(dem::ImpactRecord& r, const std::vector<int>& present, const StudySpec& spec) {
  auto map = [&](std::int32_t& c) {
    if (c == dem::kNotAParticle) return;
    if (c < 0 || static_cast<std::size_t>(c) >= present.size())
      throw std::runtime_error("impact record: class " + std::to_string(c) + " not in the bed's " +
                               std::to_string(present.size()) + " classes");
    c = present[c];
  };
  for (auto& c : r.particle_class) map(c);
  for (auto& e : r.events) map(e.class_a), map(e.class_b);
  r.class_diameter = spec.class_diameters;
  const auto compliance = [](const MaterialProperties& m) { return dem::normal_compliance(m.youngs_modulus, m.poisson_ratio); };
  r.class_compliance.assign(spec.class_diameters.size(), compliance(spec.dem.particle));
  r.ball_compliance = compliance(spec.dem.ball);
  r.plate_compliance = r.wall_compliance = compliance(spec.dem.plate);  // the study's box has no walls
}

}  // namespace millkin::study
