#include "dem/impact_record_json.hpp"

#include <array>
#include <stdexcept>
#include <string>

namespace millkin::dem {

namespace {

constexpr std::array<ContactKind, 5> kKinds = {ContactKind::BallParticle, ContactKind::ParticleParticle,
                                               ContactKind::ParticlePlate, ContactKind::ParticleWall,
                                               ContactKind::BallPlate};

ContactKind kind_from_name(const std::string& name) {
  for (auto k : kKinds)
    if (name == contact_kind_name(k)) return k;
  throw std::invalid_argument("impact record: unknown contact kind '" + name + "'");
}

template <class T>
std::vector<T> column(const nlohmann::json& j, const char* name, std::size_t expected_size, bool check_size) {
  if (!j.contains(name) || !j.at(name).is_array())
    throw std::invalid_argument(std::string("impact record: missing array '") + name + "'");
  auto v = j.at(name).get<std::vector<T>>();
  if (check_size && v.size() != expected_size)
    throw std::invalid_argument(std::string("impact record: '") + name + "' has " + std::to_string(v.size()) +
                                " entries, expected " + std::to_string(expected_size));
  return v;
}
}  // namespace

nlohmann::json impact_record_to_json(const ImpactRecord& r) {
  nlohmann::json ev;
  std::vector<std::string> kind;
  std::vector<std::int32_t> a, b, ca, cb;
  std::vector<double> t, dur, vn, meff, fmax, omax, wel, ediss;
  for (const auto& e : r.events) {
    kind.emplace_back(contact_kind_name(e.kind));
    a.push_back(e.a), b.push_back(e.b), ca.push_back(e.class_a), cb.push_back(e.class_b);
    t.push_back(e.t_first), dur.push_back(e.duration), vn.push_back(e.v_n), meff.push_back(e.m_eff);
    fmax.push_back(e.f_n_max), omax.push_back(e.overlap_max), wel.push_back(e.elastic_work_max);
    ediss.push_back(e.energy_dissipated);
  }
  ev = {{"kind", kind},     {"a", a},         {"b", b},          {"class_a", ca},
        {"class_b", cb},    {"t_first", t},   {"duration", dur}, {"v_n", vn},
        {"m_eff", meff},    {"f_n_max", fmax}, {"overlap_max", omax}, {"elastic_work_max", wel},
        {"energy_dissipated", ediss}};
  return {{"events", ev},
          {"particle_diameter", r.particle_diameter},
          {"particle_mass", r.particle_mass},
          {"particle_class", r.particle_class},
          {"class_diameter", r.class_diameter},
          {"class_compliance", r.class_compliance},
          {"ball_compliance", r.ball_compliance},
          {"plate_compliance", r.plate_compliance},
          {"wall_compliance", r.wall_compliance},
          {"ball_mass", r.ball_mass},
          {"ball_impact_speed", r.ball_impact_speed},
          {"simulated_time", r.simulated_time}};
}

ImpactRecord impact_record_from_json(const nlohmann::json& j) {
  if (!j.is_object()) throw std::invalid_argument("impact record: not a JSON object");
  ImpactRecord r;
  r.particle_class = column<std::int32_t>(j, "particle_class", 0, false);
  const std::size_t np = r.particle_class.size();
  r.particle_diameter = column<double>(j, "particle_diameter", np, true);
  r.particle_mass = column<double>(j, "particle_mass", np, true);
  r.class_diameter = column<double>(j, "class_diameter", 0, false);
  // Optional: a study sets the compliances of its own real materials on every record it collects.
  if (j.contains("class_compliance") && !j.at("class_compliance").empty())
    r.class_compliance = column<double>(j, "class_compliance", r.class_diameter.size(), true);
  r.ball_compliance = j.value("ball_compliance", 0.0);
  r.plate_compliance = j.value("plate_compliance", 0.0);
  r.wall_compliance = j.value("wall_compliance", 0.0);
  r.ball_mass = j.value("ball_mass", 0.0);
  r.ball_impact_speed = j.value("ball_impact_speed", 0.0);
  r.simulated_time = j.value("simulated_time", 0.0);
  if (!j.contains("events")) throw std::invalid_argument("impact record: missing 'events'");
  const auto& ev = j.at("events");
  const auto kind = column<std::string>(ev, "kind", 0, false);
  const std::size_t ne = kind.size();
  const auto a = column<std::int32_t>(ev, "a", ne, true), b = column<std::int32_t>(ev, "b", ne, true);
  const auto ca = column<std::int32_t>(ev, "class_a", ne, true), cb = column<std::int32_t>(ev, "class_b", ne, true);
  const auto t = column<double>(ev, "t_first", ne, true), dur = column<double>(ev, "duration", ne, true);
  const auto vn = column<double>(ev, "v_n", ne, true), meff = column<double>(ev, "m_eff", ne, true);
  const auto fmax = column<double>(ev, "f_n_max", ne, true), omax = column<double>(ev, "overlap_max", ne, true);
  const auto wel = column<double>(ev, "elastic_work_max", ne, true);
  const auto ediss = column<double>(ev, "energy_dissipated", ne, true);
  r.events.resize(ne);
  for (std::size_t k = 0; k < ne; ++k)
    r.events[k] = {kind_from_name(kind[k]), a[k], b[k], ca[k], cb[k], t[k], dur[k], vn[k], meff[k], fmax[k], omax[k],
                   wel[k], ediss[k]};
  return r;
}

}  // namespace millkin::dem
