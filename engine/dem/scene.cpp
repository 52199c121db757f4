#include "dem/scene.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <sstream>

#include "breakage/energy_accounting_spec.hpp"
#include "common/validation.hpp"

namespace millkin::dem {

namespace {

using nlohmann::json;

std::string fmt(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

// Reads one JSON object: each accessor records the key as known and checks its type and range; finish()
// refuses keys nobody asked for.
// An inline settled bed: rows [x, y, z, radius, class] (SI, class 0-based), each checked by its pointer.
std::vector<std::array<double, 5>> inline_particles(const json& rows, std::size_t n_classes, FieldErrors& errors) {
  std::vector<std::array<double, 5>> out;
  if (!rows.is_array() || rows.empty()) {
    errors.add("/bed/particles", "must be a non-empty array of [x, y, z, radius, class] rows (SI, class 0-based)");
    return out;
  }
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const json& row = rows[k];
    const std::string p = "/bed/particles/" + std::to_string(k);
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
      if (!std::isfinite(r[c]) || std::fabs(r[c]) > 100.0) errors.add(p + "/" + std::to_string(c), "must be a position in [-100, 100] m"), ok = false;
    if (!(r[3] > 0.0 && r[3] <= 1.0)) errors.add(p + "/3", "radius must be in (0, 1] m"), ok = false;
    if (!row[4].is_number_integer() || r[4] < 0.0 || r[4] >= static_cast<double>(n_classes))
      errors.add(p + "/4", "class must be an integer in [0, " + std::to_string(n_classes) + ")"), ok = false;
    if (ok) out.push_back(r);
  }
  return out;
}

class ObjectReader {
 public:
  ObjectReader(const json* j, std::string pointer, FieldErrors& errors)
      : j_(j), ptr_(std::move(pointer)), errors_(errors) {
    if (j_ && !j_->is_object()) {
      errors_.add(ptr_.empty() ? "/" : ptr_, "must be an object");
      j_ = nullptr;
    }
  }
  bool valid() const { return j_ != nullptr; }
  bool has(const std::string& key) {
    known_.insert(key);
    return j_ && j_->contains(key);
  }
  const json* get(const std::string& key) {
    if (!has(key)) return nullptr;
    return &(*j_)[key];
  }
  std::string at(const std::string& key) const { return ptr_ + "/" + key; }

  // A number in [lo, hi] (exclusive bounds where asked); default when absent and not required.
  double number(const std::string& key, double def, double lo, double hi, bool lo_open = false, bool required = false) {
    const json* v = get(key);
    if (!v) {
      if (required && j_) errors_.add(at(key), "is required");
      return def;
    }
    return check_number(*v, at(key), def, lo, hi, lo_open);
  }
  double check_number(const json& v, const std::string& p, double def, double lo, double hi, bool lo_open) {
    double x = def;
    return read_number(v, p, lo, hi, lo_open, x) ? x : def;
  }
  bool read_number(const json& v, const std::string& p, double lo, double hi, bool lo_open, double& out) {
    if (!v.is_number()) {
      errors_.add(p, "must be a number");
      return false;
    }
    const double x = v.get<double>();
    const bool below = lo_open ? !(x > lo) : !(x >= lo);
    if (below || !(x <= hi) || !std::isfinite(x)) {
      errors_.add(p, std::string("must be ") + (lo_open ? "> " : ">= ") + fmt(lo) + " and <= " + fmt(hi) + ", got " +
                         fmt(x));
      return false;
    }
    out = x;
    return true;
  }
  std::int64_t integer(const std::string& key, std::int64_t def, std::int64_t lo, std::int64_t hi) {
    const json* v = get(key);
    if (!v) return def;
    if (!v->is_number_integer()) {
      errors_.add(at(key), "must be an integer");
      return def;
    }
    const auto x = v->get<std::int64_t>();
    if (x < lo || x > hi) {
      errors_.add(at(key), "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " + std::to_string(x));
      return def;
    }
    return x;
  }
  bool boolean(const std::string& key, bool def) {
    const json* v = get(key);
    if (!v) return def;
    if (!v->is_boolean()) {
      errors_.add(at(key), "must be true or false");
      return def;
    }
    return v->get<bool>();
  }
  std::string string(const std::string& key, const std::string& def, const std::vector<std::string>& allowed = {}) {
    const json* v = get(key);
    if (!v) return def;
    if (!v->is_string()) {
      errors_.add(at(key), "must be a string");
      return def;
    }
    auto s = v->get<std::string>();
    if (!allowed.empty() && std::find(allowed.begin(), allowed.end(), s) == allowed.end()) {
      std::string list;
      for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
      errors_.add(at(key), "must be one of " + list + ", got '" + s + "'");
      return def;
    }
    return s;
  }
  template <std::size_t N>
  std::optional<std::array<double, N>> vector(const std::string& key, double lo, double hi) {
    const json* v = get(key);
    if (!v) return std::nullopt;
    if (!v->is_array() || v->size() != N) {
      errors_.add(at(key), "must be an array of " + std::to_string(N) + " numbers");
      return std::nullopt;
    }
    std::array<double, N> out{};
    bool ok = true;
    for (std::size_t k = 0; k < N; ++k) ok = read_number((*v)[k], at(key) + "/" + std::to_string(k), lo, hi, false, out[k]) && ok;
    if (!ok) return std::nullopt;
    return out;
  }
  void finish() {
    if (!j_) return;
    for (const auto& [key, value] : j_->items())
      if (!known_.count(key)) errors_.add(at(key), "unknown field");
  }
 private:
  const json* j_;
  std::string ptr_;
  FieldErrors& errors_;
  std::set<std::string> known_;
};

int material_index(const std::map<std::string, int>& names, const json* v, const std::string& ptr, FieldErrors& errors,
                   bool required) {
  if (!v) {
    if (required) errors.add(ptr, "is required (a material name)");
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

PairProps read_pair(ObjectReader& r) {
  PairProps p;
  p.restitution = r.number("restitution", 0.5, 0.0, 1.0, true, true);
  p.friction = r.number("friction", 0.0, 0.0, 10.0);
  p.rolling_friction = r.number("rolling_friction", 0.0, 0.0, 1.0);
  return p;
}

}  // namespace

double Scene::min_diameter() const {
  double d = 1e300;
  for (const auto& c : classes) d = std::min(d, c.diameter * (1.0 - c.spread));
  return d;
}
double Scene::max_diameter() const {
  double d = 0.0;
  for (const auto& c : classes) d = std::max(d, c.diameter * (1.0 + c.spread));
  return d;
}

Scene parse_scene(const json& spec) {
  FieldErrors errors;
  Scene s;
  ObjectReader root(&spec, "", errors);
  if (!root.valid()) errors.throw_if_any();

  // Materials: {"name": {"youngs_modulus", "poisson_ratio", "density"}}
  std::map<std::string, int> names;
  if (const json* m = root.get("materials"); m && m->is_object() && !m->empty()) {
    for (const auto& [name, value] : m->items()) {
      ObjectReader r(&value, "/materials/" + name, errors);
      MaterialSpec ms;
      ms.name = name;
      ms.props.E = r.number("youngs_modulus", 1e9, 1e3, 1e13, true, true);
      ms.props.nu = r.number("poisson_ratio", 0.3, -0.99, 0.5);
      ms.props.rho = r.number("density", 2500, 1.0, 1e5, true, true);
      r.finish();
      names[name] = static_cast<int>(s.materials.size());
      s.materials.push_back(ms);
    }
  } else {
    errors.add("/materials", "is required: an object of named materials {youngs_modulus, poisson_ratio, density}");
  }
  const std::size_t nm = s.materials.size();

  // Interactions: per material pair, plus an optional default for pairs not listed.
  std::vector<std::optional<PairProps>> pairs(nm * nm);
  std::optional<PairProps> pair_default;
  if (const json* d = root.get("interaction_default")) {
    ObjectReader r(d, "/interaction_default", errors);
    pair_default = read_pair(r);
    r.finish();
  }
  if (const json* list = root.get("interactions")) {
    if (!list->is_array()) errors.add("/interactions", "must be an array");
    else
      for (std::size_t k = 0; k < list->size(); ++k) {
        const std::string p = "/interactions/" + std::to_string(k);
        ObjectReader r(&(*list)[k], p, errors);
        const json* mats = r.get("materials");
        int a = 0, b = 0;
        if (!mats || !mats->is_array() || mats->size() != 2) {
          errors.add(p + "/materials", "must be an array of two material names");
        } else {
          a = material_index(names, &(*mats)[0], p + "/materials/0", errors, true);
          b = material_index(names, &(*mats)[1], p + "/materials/1", errors, true);
        }
        const PairProps props = read_pair(r);
        r.finish();
        if (nm) pairs[static_cast<std::size_t>(a) * nm + b] = pairs[static_cast<std::size_t>(b) * nm + a] = props;
      }
  }

  // Classes
  if (const json* cl = root.get("classes"); cl && cl->is_array() && !cl->empty()) {
    int with_fraction = 0, with_count = 0;
    for (std::size_t k = 0; k < cl->size(); ++k) {
      const std::string p = "/classes/" + std::to_string(k);
      ObjectReader r(&(*cl)[k], p, errors);
      ClassSpec c;
      c.diameter = r.number("diameter", 1e-3, 1e-6, 1.0, true, true);
      c.spread = r.number("spread", 0.0, 0.0, 0.2);
      c.material = material_index(names, r.get("material"), p + "/material", errors, true);
      const bool f = r.has("mass_fraction"), n = r.has("count");
      if (f == n) errors.add(p, "needs exactly one of mass_fraction or count");
      if (f) c.mass_fraction = r.number("mass_fraction", 1.0, 0.0, 1.0), ++with_fraction;
      if (n) c.count = r.integer("count", 1, 0, 100000000), ++with_count;
      r.finish();
      s.classes.push_back(c);
    }
    if (with_fraction && with_count) errors.add("/classes", "use mass_fraction for every class or count for every class");
  } else {
    errors.add("/classes", "is required: a non-empty array of particle classes");
  }

  // Bed
  ObjectReader bed(root.get("bed"), "/bed", errors);
  if (!root.has("bed")) errors.add("/bed", "is required");
  if (bed.valid()) {
    if (auto size = bed.vector<2>("size", 1e-6, 100.0)) s.bed.Lx = (*size)[0], s.bed.Ly = (*size)[1];
    else if (!bed.has("size")) errors.add("/bed/size", "is required: [Lx, Ly] in m");
    s.bed.periodic = bed.string("boundaries", "periodic", {"periodic", "walls"}) == "periodic";
    s.bed.from_file = bed.string("from_file", "");
    if (const json* rows = bed.get("particles")) s.bed.particles = inline_particles(*rows, s.classes.size(), errors);
    if (!s.bed.from_file.empty() && !s.bed.particles.empty())
      errors.add("/bed/particles", "give either particles or from_file, not both");
    const bool has_mass = bed.has("mass"), has_height = bed.has("height");
    const bool counts = !s.classes.empty() && s.classes[0].count >= 0;
    const bool given = !s.bed.from_file.empty() || !s.bed.particles.empty();
    if (!given && !counts && has_mass == has_height)
      errors.add("/bed", "needs exactly one of mass or height (classes given by mass fraction)");
    s.bed.mass = bed.number("mass", 0.0, 0.0, 1e4, true);
    s.bed.height = bed.number("height", 0.0, 0.0, 10.0, true);
    s.bed.seed = static_cast<std::uint64_t>(bed.integer("seed", 1, 0, INT64_MAX));
    s.bed.plate_material = material_index(names, bed.get("plate_material"), "/bed/plate_material", errors, true);
    s.bed.wall_material = bed.has("wall_material")
                              ? material_index(names, bed.get("wall_material"), "/bed/wall_material", errors, true)
                              : s.bed.plate_material;
    if (const json* st = bed.get("settle")) {
      ObjectReader r(st, "/bed/settle", errors);
      const SettleSpec def;
      s.bed.settle.max_time = r.number("max_time", def.max_time, 0.0, 100.0, true);
      s.bed.settle.rest_speed = r.number("rest_speed", def.rest_speed, 0.0, 10.0, true);
      // Random sequential insertion jams near 0.38 solid; above 0.35 it needs many retries.
      s.bed.settle.insertion_solid_fraction =
          r.number("insertion_solid_fraction", def.insertion_solid_fraction, 0.01, 0.35);
      s.bed.settle.stiffness_scale = r.number("stiffness_scale", def.stiffness_scale, 1e-4, 1.0);
      r.finish();
    }
    s.bed.cache_dir = bed.string("cache_dir", "");
    s.bed.cache = bed.boolean("cache", true);
    bed.finish();
  }

  // Ball
  ObjectReader ball(root.get("ball"), "/ball", errors);
  if (!root.has("ball")) errors.add("/ball", "is required");
  if (ball.valid()) {
    s.ball.diameter = ball.number("diameter", 0.01, 1e-6, 1.0, true, true);
    s.ball.material = material_index(names, ball.get("material"), "/ball/material", errors, true);
    s.ball.position = ball.vector<3>("position", -100.0, 100.0);
    s.ball.velocity = ball.vector<3>("velocity", -1000.0, 1000.0);
    const bool exact = ball.has("position") || ball.has("velocity");
    const bool sp = ball.has("speed"), dh = ball.has("drop_height");
    if (exact) {
      if (!(ball.has("position") && ball.has("velocity"))) errors.add("/ball", "position and velocity go together");
      if (sp || dh || ball.has("point")) errors.add("/ball", "position/velocity exclude speed, drop_height and point");
    } else if (sp == dh) {
      errors.add("/ball", "needs exactly one of speed or drop_height (or position + velocity)");
    }
    const double g = 9.81;
    s.ball.speed = ball.number("speed", 1.0, 0.0, 100.0, true);
    if (dh) s.ball.speed = std::sqrt(2.0 * g * ball.number("drop_height", 0.05, 0.0, 1000.0, true));
    if (exact && s.ball.velocity) s.ball.speed = std::hypot((*s.ball.velocity)[0], (*s.ball.velocity)[1], (*s.ball.velocity)[2]);
    if (const json* pt = ball.get("point")) {
      if (pt->is_string() && pt->get<std::string>() == "random") s.ball.point.reset();
      else s.ball.point = ball.vector<2>("point", -100.0, 100.0);
    } else if (!exact) {
      s.ball.point = std::array<double, 2>{0.5 * s.bed.Lx, 0.5 * s.bed.Ly};
    }
    s.ball.impact_seed = static_cast<std::uint64_t>(ball.integer("impact_seed", 1, 0, INT64_MAX));
    s.ball.gap = ball.number("gap", -1.0, 0.0, 10.0);
    ball.finish();
  }

  if (const json* g = root.get("gravity")) {
    if (g->is_number()) s.gravity = {0.0, 0.0, -root.check_number(*g, "/gravity", 9.81, 0.0, 1000.0, false)};
    else if (auto v = root.vector<3>("gravity", -1000.0, 1000.0)) s.gravity = *v;
  }

  if (const json* cm = root.get("contact_model")) {
    ObjectReader r(cm, "/contact_model", errors);
    const auto type = r.string("type", "hertz_mindlin", {"hertz_mindlin", "linear_spring_dashpot"});
    s.contact.model = type == "hertz_mindlin" ? NormalModel::Hertz : NormalModel::Linear;
    s.contact.linear.k_n = r.number("stiffness", 0.0, 0.0, 1e12, true, s.contact.model == NormalModel::Linear);
    s.contact.linear.tangential_ratio = r.number("tangential_stiffness_ratio", 2.0 / 7.0, 0.0, 10.0);
    s.contact.clip_normal_force = r.boolean("clip_normal_force", false);
    r.finish();
  }

  if (const json* ts = root.get("time_step")) {
    ObjectReader r(ts, "/time_step", errors);
    s.time_step.dt = r.number("dt", 0.0, 0.0, 1.0, true);
    s.time_step.check = r.boolean("check", true);
    s.time_step.rayleigh_fraction = r.number("rayleigh_fraction", 0.2, 0.0, 1.0, true);
    s.time_step.contact_fraction = r.number("contact_fraction", 0.02, 0.0, 1.0, true);
    r.finish();
  }

  if (const json* e = root.get("end")) {
    ObjectReader r(e, "/end", errors);
    s.end.max_time = r.number("max_time", 0.05, 0.0, 100.0, true);
    s.end.max_steps = r.integer("max_steps", 0, 1, INT64_MAX);
    s.end.at_rest = r.boolean("at_rest", true);
    s.end.ke_fraction = r.number("ke_fraction", 0.01, 0.0, 1.0, true);
    r.finish();
  }

  if (const json* rec = root.get("record")) {
    ObjectReader r(rec, "/record", errors);
    s.record.events = r.boolean("events", true);
    s.record.event_table = r.boolean("event_table", true);
    s.record.aggregates = r.boolean("aggregates", true);
    s.record.history_every = static_cast<int>(r.integer("history_every", 100, 1, 100000000));
    s.record.bins_per_decade = static_cast<int>(r.integer("bins_per_decade", 5, 1, 100));
    s.record.impact_record = r.boolean("impact_record", false);
    r.finish();
    if ((s.record.aggregates || s.record.event_table || s.record.impact_record) && !s.record.events)
      errors.add("/record/events", "must be true when aggregates, event_table or impact_record are asked for");
  }

  if (const json* nb = root.get("neighbor")) {
    ObjectReader r(nb, "/neighbor", errors);
    s.skin_fraction = r.number("skin", 0.1, 0.0, 2.0, true);
    r.finish();
  }
  s.energy = breakage::parse_energy_accounting(root.get("energy"), "/energy", errors);
  root.has("$schema");
  root.has("description");
  root.finish();

  // Cross-field checks, once the parts are known.
  std::set<int> used;
  for (const auto& c : s.classes) used.insert(c.material);
  used.insert(s.ball.material);
  used.insert(s.bed.plate_material);
  if (!s.bed.periodic) used.insert(s.bed.wall_material);
  s.pairs.assign(nm * nm, PairProps{});
  for (std::size_t a = 0; a < nm; ++a)
    for (std::size_t b = 0; b < nm; ++b) {
      if (pairs[a * nm + b]) s.pairs[a * nm + b] = *pairs[a * nm + b];
      else if (pair_default) s.pairs[a * nm + b] = *pair_default;
      else if (a <= b && used.count(static_cast<int>(a)) && used.count(static_cast<int>(b)))
        errors.add("/interactions", "no interaction for materials '" + s.materials[a].name + "' and '" +
                                        s.materials[b].name + "' (add one or an interaction_default)");
    }
  if (!s.classes.empty() && s.classes[0].mass_fraction >= 0.0) {
    double sum = 0.0;
    for (const auto& c : s.classes) sum += std::max(0.0, c.mass_fraction);
    if (std::fabs(sum - 1.0) > 1e-6) errors.add("/classes", "mass fractions must sum to 1, got " + fmt(sum));
  }
  if (s.bed.Lx > 0.0 && !s.classes.empty()) {
    // Minimum image must be unique: the box must be wider than two contact ranges.
    const double need_p = 2.0 * (s.max_diameter() * (1.0 + 2.0 * s.skin_fraction));
    const double need_b = 2.0 * (0.5 * s.ball.diameter + s.max_diameter());
    const double need = s.bed.periodic ? std::max(need_p, need_b) : s.max_diameter();
    if (s.bed.Lx <= need) errors.add("/bed/size/0", "must be > " + fmt(need) + " m (two contact ranges), got " + fmt(s.bed.Lx));
    if (s.bed.Ly <= need) errors.add("/bed/size/1", "must be > " + fmt(need) + " m (two contact ranges), got " + fmt(s.bed.Ly));
  }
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
