#include "dem/scene.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "breakage/energy_accounting_spec.hpp"
#include "common/spec_reader.hpp"
#include "common/validation.hpp"
#include "dem/contact/contact_models.hpp"

namespace millkin::dem {

namespace {

using nlohmann::json;

// Limits shared by several fields (api/schemas/dem-impact.schema.json states every limit too; the parity test
// in tests/contract checks that the two agree). Defaults are the members' initialisers in scene.hpp.
constexpr double kMaxCoordinate = 100.0;  // m: any position, box side or impact point
constexpr double kMaxVelocity = 1000.0;   // m/s, each component of the ball's velocity
constexpr double kMaxGravity = 1000.0;    // m/s^2
constexpr std::int64_t kMaxCount = 100000000;
constexpr double kDropGravity = 9.81;  // m/s^2: drop_height gives the speed of a free fall in standard gravity

using MaterialNames = std::map<std::string, int>;

// A material given by name at `ptr` (every material reference is required).
int material_index(const MaterialNames& names, const json* v, const std::string& ptr, FieldErrors& errors) {
  if (!v) {
    errors.add(ptr, "is required (a material name)");
    return 0;
  }
  if (!v->is_string()) {
    errors.add(ptr, "must be a material name");
    return 0;
  }
  const auto it = names.find(v->get<std::string>());
  if (it == names.end()) {
    errors.add(ptr, "unknown material '" + v->get<std::string>() + "'");
    return 0;
  }
  return it->second;
}

int read_material_name(SpecObject& r, const std::string& key, const MaterialNames& names) {
  const json* v = r.get(key);
  if (!v && !r.valid()) return 0;  // the object itself is reported
  return material_index(names, v, r.pointer_of(key), r.errors());
}

// materials: {"name": {youngs_modulus, poisson_ratio, density}}.
MaterialNames read_materials(SpecObject& root, Scene& s) {
  MaterialNames names;
  const json* m = root.get("materials");
  if (!m || !m->is_object() || m->empty()) {
    root.error("materials", "is required: an object of named materials {youngs_modulus, poisson_ratio, density}");
    return names;
  }
  for (const auto& [name, value] : m->items()) {
    SpecObject r(value, child_pointer(root.pointer_of("materials"), name), root.errors());
    MaterialSpec ms;
    ms.name = name;
    ms.props.E = r.number("youngs_modulus").range(1e3, 1e13).open_below().required().or_default(ms.props.E);
    ms.props.nu = r.number("poisson_ratio").range(-0.99, 0.5).or_default(kDefaultPoissonRatio);
    ms.props.rho = r.number("density").range(1.0, 1e5).open_below().required().or_default(ms.props.rho);
    r.finish();
    names[name] = static_cast<int>(s.materials.size());
    s.materials.push_back(ms);
  }
  return names;
}

PairProps read_pair(SpecObject& r) {
  PairProps p;
  p.restitution = r.number("restitution").range(0.0, 1.0).open_below().required().or_default(p.restitution);
  p.friction = r.number("friction").range(0.0, 10.0).or_default(p.friction);
  p.rolling_friction = r.number("rolling_friction").range(0.0, 1.0).or_default(p.rolling_friction);
  return p;
}

// interaction_default and interactions: one PairProps per material pair (n x n, symmetric), empty where
// neither gives one.
struct PairTable {
  std::vector<std::optional<PairProps>> given;
  std::optional<PairProps> fallback;
};

PairTable read_interactions(SpecObject& root, const MaterialNames& names, std::size_t nm) {
  PairTable t{std::vector<std::optional<PairProps>>(nm * nm), std::nullopt};
  if (root.has("interaction_default")) {  // when not an object, that is its one error (no missing pairs)
    SpecObject d = root.object("interaction_default");
    t.fallback = read_pair(d);
    d.finish();
  }
  const json* list = root.get("interactions");
  if (!list) return t;
  if (!list->is_array()) {
    root.error("interactions", "must be an array");
    return t;
  }
  for (std::size_t k = 0; k < list->size(); ++k) {
    SpecObject r((*list)[k], child_pointer(root.pointer_of("interactions"), k), root.errors());
    if (!r.valid()) continue;
    const json* mats = r.get("materials");
    std::size_t a = 0, b = 0;
    if (!mats || !mats->is_array() || mats->size() != 2) {
      r.error("materials", "must be an array of two material names");
    } else {
      const std::string p = r.pointer_of("materials");
      a = static_cast<std::size_t>(material_index(names, &(*mats)[0], child_pointer(p, 0), root.errors()));
      b = static_cast<std::size_t>(material_index(names, &(*mats)[1], child_pointer(p, 1), root.errors()));
    }
    const PairProps props = read_pair(r);
    r.finish();
    if (nm) t.given[a * nm + b] = t.given[b * nm + a] = props;
  }
  return t;
}

void read_classes(SpecObject& root, const MaterialNames& names, Scene& s) {
  const json* cl = root.get("classes");
  if (!cl || !cl->is_array() || cl->empty()) {
    root.error("classes", "is required: a non-empty array of particle classes");
    return;
  }
  int with_fraction = 0, with_count = 0;
  for (std::size_t k = 0; k < cl->size(); ++k) {
    SpecObject r((*cl)[k], child_pointer(root.pointer_of("classes"), k), root.errors());
    ClassSpec c;
    c.diameter = r.number("diameter").range(1e-6, 1.0).open_below().required().or_default(1e-3);
    c.spread = r.number("spread").range(0.0, 0.2).or_default(c.spread);
    c.material = read_material_name(r, "material", names);
    const bool f = r.has("mass_fraction"), n = r.has("count");
    if (r.valid() && f == n) root.errors().add(r.pointer(), "needs exactly one of mass_fraction or count");
    if (f) c.mass_fraction = r.number("mass_fraction").range(0.0, 1.0).or_default(1.0), ++with_fraction;
    if (n) c.count = r.integer("count").range(0, kMaxCount).or_default(1), ++with_count;
    r.finish();
    s.classes.push_back(c);
  }
  if (with_fraction && with_count) root.error("classes", "use mass_fraction for every class or count for every class");
}

// An inline settled bed: rows [x, y, z, radius, class] (SI, class 0-based), each checked by its pointer.
std::vector<std::array<double, 5>> read_particles(const json& rows, const std::string& ptr, std::size_t n_classes,
                                                  FieldErrors& errors) {
  std::vector<std::array<double, 5>> out;
  if (!rows.is_array() || rows.empty()) {
    errors.add(ptr, "must be a non-empty array of [x, y, z, radius, class] rows (SI, class 0-based)");
    return out;
  }
  const Interval position{-kMaxCoordinate, kMaxCoordinate}, radius{0.0, 1.0, true, false};
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const json& row = rows[k];
    const std::string p = child_pointer(ptr, k);
    const bool numbers = row.is_array() && row.size() == 5 &&
                         std::all_of(row.begin(), row.end(), [](const json& v) { return v.is_number(); });
    if (!numbers) {
      errors.add(p, "must be [x, y, z, radius, class]: five numbers");
      continue;
    }
    std::array<double, 5> r{};
    for (std::size_t c = 0; c < 5; ++c) r[c] = row[c].get<double>();
    bool ok = true;
    for (std::size_t c = 0; c < 3; ++c)
      if (!position.contains(r[c]))
        errors.add(child_pointer(p, c), "must be a position " + position.describe() + " m, got " + format_number(r[c])), ok = false;
    if (!radius.contains(r[3]))
      errors.add(child_pointer(p, 3), "radius must be " + radius.describe() + " m, got " + format_number(r[3])), ok = false;
    if (!row[4].is_number_integer() || r[4] < 0.0 || r[4] >= static_cast<double>(n_classes))
      errors.add(child_pointer(p, 4), "class must be an integer in [0, " + std::to_string(n_classes) + ")"), ok = false;
    if (ok) out.push_back(r);
  }
  return out;
}

SettleSpec read_settle(SpecObject& r) {
  SettleSpec st;
  st.max_time = r.number("max_time").range(0.0, 100.0).open_below().or_default(st.max_time);
  st.rest_speed = r.number("rest_speed").range(0.0, 10.0).open_below().or_default(st.rest_speed);
  // Random sequential insertion jams near 0.38 solid; above 0.35 it needs many retries.
  st.insertion_solid_fraction = r.number("insertion_solid_fraction").range(0.01, 0.35).or_default(st.insertion_solid_fraction);
  st.stiffness_scale = r.number("stiffness_scale").range(1e-4, 1.0).or_default(st.stiffness_scale);
  st.contact_fraction_scale =
      r.number("contact_fraction_scale").range(0.0, 10.0).open_below().or_default(st.contact_fraction_scale);
  r.finish();
  return st;
}

void read_bed(SpecObject& root, const MaterialNames& names, Scene& s) {
  SpecObject bed = root.required_object("bed");
  if (!bed.valid()) return;
  BedSpec& b = s.bed;
  if (const auto size = bed.numbers("size").range(1e-6, kMaxCoordinate).size(2).required().get())
    b.Lx = (*size)[0], b.Ly = (*size)[1];
  b.periodic = bed.text("boundaries").one_of({"periodic", "walls"}).or_default("periodic") == "periodic";
  b.from_file = bed.text("from_file").or_default("");
  if (const json* rows = bed.get("particles")) b.particles = read_particles(*rows, bed.pointer_of("particles"), s.classes.size(), bed.errors());
  if (!b.from_file.empty() && !b.particles.empty()) bed.error("particles", "give either particles or from_file, not both");
  const bool counts = !s.classes.empty() && s.classes[0].count >= 0;
  const bool given = !b.from_file.empty() || !b.particles.empty();
  if (!given && !counts && bed.has("mass") == bed.has("height"))
    bed.errors().add(bed.pointer(), "needs exactly one of mass or height (classes given by mass fraction)");
  b.mass = bed.number("mass").range(0.0, 1e4).open_below().or_default(b.mass);
  b.height = bed.number("height").range(0.0, 10.0).open_below().or_default(b.height);
  b.seed = static_cast<std::uint64_t>(bed.integer("seed").at_least(0).or_default(static_cast<std::int64_t>(b.seed)));
  b.plate_material = read_material_name(bed, "plate_material", names);
  b.wall_material = bed.has("wall_material") ? read_material_name(bed, "wall_material", names) : b.plate_material;
  if (SpecObject st = bed.object("settle"); st.valid()) b.settle = read_settle(st);
  b.cache_dir = bed.text("cache_dir").or_default("");
  b.cache = bed.boolean("cache").or_default(b.cache);
  bed.finish();
}

std::optional<std::array<double, 3>> vec3(const std::optional<std::vector<double>>& v) {
  if (!v) return std::nullopt;
  return std::array<double, 3>{(*v)[0], (*v)[1], (*v)[2]};
}

// The ball: where and how fast it meets the bed, either by speed (or drop height) and impact point, or as an
// exact initial state (position + velocity).
void read_ball(SpecObject& root, const MaterialNames& names, Scene& s) {
  SpecObject ball = root.required_object("ball");
  if (!ball.valid()) return;
  BallSpec& b = s.ball;
  b.diameter = ball.number("diameter").range(1e-6, 1.0).open_below().required().or_default(0.01);
  b.material = read_material_name(ball, "material", names);
  b.position = vec3(ball.numbers("position").range(-kMaxCoordinate, kMaxCoordinate).size(3).get());
  b.velocity = vec3(ball.numbers("velocity").range(-kMaxVelocity, kMaxVelocity).size(3).get());
  const bool exact = ball.has("position") || ball.has("velocity");
  const bool sp = ball.has("speed"), dh = ball.has("drop_height");
  if (exact) {
    if (!(ball.has("position") && ball.has("velocity"))) ball.errors().add(ball.pointer(), "position and velocity go together");
    if (sp || dh || ball.has("point")) ball.errors().add(ball.pointer(), "position/velocity exclude speed, drop_height and point");
  } else if (sp == dh) {
    ball.errors().add(ball.pointer(), "needs exactly one of speed or drop_height (or position + velocity)");
  }
  b.speed = ball.number("speed").range(0.0, 100.0).open_below().or_default(1.0);
  if (dh) b.speed = std::sqrt(2.0 * kDropGravity * ball.number("drop_height").range(0.0, 1000.0).open_below().or_default(0.05));
  if (exact && b.velocity) b.speed = std::hypot((*b.velocity)[0], (*b.velocity)[1], (*b.velocity)[2]);
  if (const json* pt = ball.get("point"); pt && pt->is_string() && pt->get<std::string>() == "random") {
    b.point.reset();
  } else if (pt) {
    if (const auto p = ball.numbers("point").range(-kMaxCoordinate, kMaxCoordinate).size(2).get())
      b.point = std::array<double, 2>{(*p)[0], (*p)[1]};
  } else if (!exact) {
    b.point = std::array<double, 2>{0.5 * s.bed.Lx, 0.5 * s.bed.Ly};
  }
  b.impact_seed = static_cast<std::uint64_t>(ball.integer("impact_seed").at_least(0).or_default(static_cast<std::int64_t>(b.impact_seed)));
  b.gap = ball.number("gap").range(0.0, 10.0).or_default(b.gap);
  ball.finish();
}

// gravity: a magnitude g (pointing down) or the vector.
void read_gravity(SpecObject& root, Scene& s) {
  const json* g = root.get("gravity");
  if (!g) return;
  if (g->is_number()) {
    if (const auto v = root.number("gravity").range(0.0, kMaxGravity).get()) s.gravity = {0.0, 0.0, -*v};
  } else if (const auto v = vec3(root.numbers("gravity").range(-kMaxGravity, kMaxGravity).size(3).get())) {
    s.gravity = *v;
  }
}

ContactModelSpec read_contact_model(SpecObject& r) {
  ContactModelSpec c;
  const auto type = r.text("type").one_of(kContactModels.names()).or_default(kContactModels.name_of(c.model));
  if (const ContactModelEntry* model = kContactModels.find(type)) c.model = model->key;
  const ContactModelEntry& model = kContactModels.of(c.model);
  // The law the model composes with; naming it is optional (older specs do not), another one is refused.
  r.text("tangential").one_of({kTangentialLaws.name_of(model.tangential)}).get();
  auto stiffness = r.number("stiffness").range(0.0, 1e12).open_below();
  if (model.needs_stiffness) stiffness.required();
  c.linear.k_n = stiffness.or_default(c.linear.k_n);
  c.linear.tangential_ratio = r.number("tangential_stiffness_ratio").range(0.0, 10.0).or_default(c.linear.tangential_ratio);
  c.clip_normal_force = r.boolean("clip_normal_force").or_default(c.clip_normal_force);
  r.finish();
  return c;
}

TimeStepSpec read_time_step(SpecObject& r) {
  TimeStepSpec t;
  t.dt = r.number("dt").range(0.0, 1.0).open_below().or_default(t.dt);
  t.check = r.boolean("check").or_default(t.check);
  t.rayleigh_fraction = r.number("rayleigh_fraction").range(0.0, 1.0).open_below().or_default(t.rayleigh_fraction);
  t.contact_fraction = r.number("contact_fraction").range(0.0, 1.0).open_below().or_default(t.contact_fraction);
  r.finish();
  return t;
}

EndSpec read_end(SpecObject& r) {
  EndSpec e;
  e.max_time = r.number("max_time").range(0.0, 100.0).open_below().or_default(e.max_time);
  e.max_steps = r.integer("max_steps").at_least(1).or_default(e.max_steps);
  e.at_rest = r.boolean("at_rest").or_default(e.at_rest);
  e.ke_fraction = r.number("ke_fraction").range(0.0, 1.0).open_below().or_default(e.ke_fraction);
  r.finish();
  return e;
}

RecordSpec read_record(SpecObject& r) {
  RecordSpec c;
  c.events = r.boolean("events").or_default(c.events);
  c.event_table = r.boolean("event_table").or_default(c.event_table);
  c.aggregates = r.boolean("aggregates").or_default(c.aggregates);
  c.history_every = static_cast<int>(r.integer("history_every").range(1, kMaxCount).or_default(c.history_every));
  c.bins_per_decade = static_cast<int>(r.integer("bins_per_decade").range(1, 100).or_default(c.bins_per_decade));
  c.impact_record = r.boolean("impact_record").or_default(c.impact_record);
  r.finish();
  if ((c.aggregates || c.event_table || c.impact_record) && !c.events)
    r.error("events", "must be true when aggregates, event_table or impact_record are asked for");
  return c;
}

// Every pair of materials that can meet needs its PairProps: listed, or the default.
void check_pairs(const PairTable& t, Scene& s, FieldErrors& errors) {
  const std::size_t nm = s.materials.size();
  std::set<int> used;
  for (const auto& c : s.classes) used.insert(c.material);
  used.insert(s.ball.material);
  used.insert(s.bed.plate_material);
  if (!s.bed.periodic) used.insert(s.bed.wall_material);
  s.pairs.assign(nm * nm, PairProps{});
  for (std::size_t a = 0; a < nm; ++a)
    for (std::size_t b = 0; b < nm; ++b) {
      if (t.given[a * nm + b]) s.pairs[a * nm + b] = *t.given[a * nm + b];
      else if (t.fallback) s.pairs[a * nm + b] = *t.fallback;
      else if (a <= b && used.count(static_cast<int>(a)) && used.count(static_cast<int>(b)))
        errors.add("/interactions", "no interaction for materials '" + s.materials[a].name + "' and '" +
                                        s.materials[b].name + "' (add one or an interaction_default)");
    }
}

// Cross-field checks, once the parts are known.
void check_classes_and_box(const Scene& s, FieldErrors& errors) {
  if (!s.classes.empty() && s.classes[0].mass_fraction >= 0.0) {
    double sum = 0.0;
    for (const auto& c : s.classes) sum += std::max(0.0, c.mass_fraction);
    if (std::fabs(sum - 1.0) > 1e-6) errors.add("/classes", "mass fractions must sum to 1, got " + format_number(sum));
  }
  if (s.bed.Lx > 0.0 && !s.classes.empty()) {
    // Minimum image must be unique: the box must be wider than two contact ranges.
    const double need_p = 2.0 * (s.max_diameter() * (1.0 + 2.0 * s.skin_fraction));
    const double need_b = 2.0 * (0.5 * s.ball.diameter + s.max_diameter());
    const double need = s.bed.periodic ? std::max(need_p, need_b) : s.max_diameter();
    const auto side = [&](const char* ptr, double L) {
      if (L <= need)
        errors.add(ptr, "must be > " + format_number(need) + " m (two contact ranges), got " + format_number(L));
    };
    side("/bed/size/0", s.bed.Lx);
    side("/bed/size/1", s.bed.Ly);
  }
}

}  // namespace

double Scene::min_diameter() const {
  double d = 1e300;
  for (const auto& c : classes) d = std::min(d, c.diameter * (1.0 - c.spread));
  return d;
}
double Scene::gravity_magnitude() const { return std::max(1e-9, std::hypot(gravity[0], gravity[1], gravity[2])); }

double Scene::max_diameter() const {
  double d = 0.0;
  for (const auto& c : classes) d = std::max(d, c.diameter * (1.0 + c.spread));
  return d;
}

Scene parse_scene(const json& spec) {
  FieldErrors errors;
  Scene s;
  SpecObject root(spec, "", errors);
  if (!root.valid()) errors.throw_if_any();
  const MaterialNames names = read_materials(root, s);
  const PairTable pairs = read_interactions(root, names, s.materials.size());
  read_classes(root, names, s);
  read_bed(root, names, s);
  read_ball(root, names, s);
  read_gravity(root, s);
  if (SpecObject r = root.object("contact_model"); r.valid()) s.contact = read_contact_model(r);
  if (SpecObject r = root.object("time_step"); r.valid()) s.time_step = read_time_step(r);
  if (SpecObject r = root.object("end"); r.valid()) s.end = read_end(r);
  if (SpecObject r = root.object("record"); r.valid()) s.record = read_record(r);
  if (SpecObject r = root.object("neighbor"); r.valid()) {
    s.skin_fraction = r.number("skin").range(0.0, 2.0).open_below().or_default(s.skin_fraction);
    r.finish();
  }
  s.energy = breakage::parse_energy_accounting(root.get("energy"), "/energy", errors);
  root.text("$schema").get();  // the schema's name and a note: read only to be strings
  root.text("description").get();
  root.finish();
  check_pairs(pairs, s, errors);
  check_classes_and_box(s, errors);
  errors.throw_if_any();
  return s;
}

ContactTable make_contact_table(const Scene& scene) {
  std::vector<MaterialProps> props;
  for (const auto& m : scene.materials) props.push_back(m.props);
  return ContactTable(scene.contact.model, props, scene.pairs, scene.contact.linear, scene.contact.clip_normal_force);
}

Scene scene_for_bed(const Scene& base, const std::vector<double>& diameters, const std::vector<double>& mass_fractions,
                    int material) {
  Scene s = base;
  s.classes.clear();
  double sum = 0.0;
  for (const double f : mass_fractions) sum += f;
  for (std::size_t k = 0; k < diameters.size(); ++k) {
    ClassSpec c;
    c.diameter = diameters[k];
    c.material = material;
    c.mass_fraction = sum > 0.0 ? mass_fractions[k] / sum : 0.0;
    s.classes.push_back(c);
  }
  s.bed.from_file.clear();
  s.bed.particles.clear();
  return s;
}

}  // namespace millkin::dem
