#include "study/study_spec.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>

#include "breakage/energy_accounting_spec.hpp"
#include "pbm/fit_effectiveness.hpp"
#include "common/spec_reader.hpp"

namespace millkin::study {

std::string_view to_string(BedFamily f) {
  switch (f) {
    case BedFamily::Mono: return "mono";
    case BedFamily::Binary: return "binary";
    case BedFamily::Ternary: return "ternary";
    case BedFamily::Polydisperse: return "polydisperse";
  }
  return "";
}

namespace {

constexpr std::size_t kMaxClasses = 12;
constexpr double kFractionSumTolerance = 1e-6;

// A number in a bed's name ("binary-0-1-fines-0.25"): %g, 6 significant digits. Names key results and the
// study's outputs, so they keep this form (error messages use format_number).
std::string name_number(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", v);
  return b;
}

MaterialProperties parse_material(SpecObject& o, MaterialProperties d) {
  MaterialProperties m{o.number("youngs_modulus").range(1e5, 1e13).or_default(d.youngs_modulus),
                       o.number("poisson_ratio").range(-1.0, 0.5).open_below().open_above().or_default(d.poisson_ratio),
                       o.number("density").range(1.0, 1e5).or_default(d.density)};
  o.finish();
  return m;
}

void parse_contacts(SpecObject& o, breakage::ContactSelection& contacts) {
  const auto* c = o.get("contacts");
  if (!c) return;
  contacts = breakage::ContactSelection::none();
  if (!c->is_array() || c->empty()) return o.error("contacts", "must be a non-empty array of contact kinds");
  for (std::size_t k = 0; k < c->size(); ++k) {
    const auto& e = (*c)[k];
    if (e.is_string() && contacts.add(e.get<std::string>())) continue;
    std::string known;
    for (const auto& n : breakage::ContactSelection::known_names()) known += (known.empty() ? "" : ", ") + n;
    o.error("contacts", k, "must be one of " + known);
  }
}

breakage::BreakageModel parse_breakage(SpecObject& o) {
  breakage::BreakageModel m;
  m.material.f_mat = o.number("f_mat").at_least(0.0).open_below().required().or_default(m.material.f_mat);
  m.material.x_w_min = o.number("x_w_min").at_least(0.0).required().or_default(m.material.x_w_min);
  m.energy = breakage::parse_energy_accounting(o.get("energy"), o.pointer_of("energy"), o.errors());
  breakage::parse_rate_form(o.text("rate_form").one_of({"rate", "probability"}).or_default("rate"), m.form);
  parse_contacts(o, m.contacts);
  o.finish();
  return m;
}

// The bed's size: exactly one of bed_mass (the default of method.md §4.2) or bed_height.
void parse_bed_target(SpecObject& o, DemSettings& d) {
  const bool has_mass = o.has("bed_mass"), has_height = o.has("bed_height");
  if (has_mass == has_height) {
    o.error("bed_mass", "give exactly one of bed_mass (kg; reference beds of the same mass, the default of method.md §4.2) "
                        "or bed_height (m; reference beds of the same height)");
  } else if (has_mass) {
    d.target = BedTarget::SameMass;
    d.bed_mass = o.number("bed_mass").at_least(0.0).open_below().or_default(0.0);
  } else {
    d.target = BedTarget::SameHeight;
    d.bed_height = o.number("bed_height").at_least(0.0).open_below().or_default(0.0);
  }
}

// The fidelity preset and the spec's overrides of it.
Fidelity parse_fidelity(SpecObject& o) {
  Fidelity f = *fidelity_preset(o.text("fidelity").one_of({"draft", "standard", "reference"}).or_default("standard"));
  f.youngs_modulus_scale = o.number("youngs_modulus_scale").range(1e-6, 1.0).or_default(f.youngs_modulus_scale);
  f.dt_fraction = o.number("dt_fraction").range(0.0, 1.0).open_below().or_default(f.dt_fraction);
  f.lateral_scale = o.number("lateral_scale").range(0.1, 10.0).or_default(f.lateral_scale);
  f.impacts_per_packing = static_cast<int>(o.integer("impacts_per_packing").range(1, 1000).or_default(f.impacts_per_packing));
  f.settle_stiffness_scale = o.number("settle_stiffness_scale").range(1e-4, 1.0).or_default(f.settle_stiffness_scale);
  f.settle_rest_speed = o.number("settle_rest_speed").range(1e-4, 0.1).or_default(f.settle_rest_speed);
  f.settle_contact_fraction_scale =
      o.number("settle_contact_fraction_scale").range(0.0, 10.0).open_below().or_default(f.settle_contact_fraction_scale);
  return f;
}

DemSettings parse_dem(SpecObject& o) {
  DemSettings d;
  if (SpecObject m = o.object("particle_material"); m.valid()) d.particle = parse_material(m, d.particle);
  if (SpecObject m = o.object("ball_material"); m.valid()) d.ball = parse_material(m, d.ball);
  if (SpecObject m = o.object("plate_material"); m.valid()) d.plate = parse_material(m, d.plate);
  d.restitution = o.number("restitution").range(0.01, 1.0).or_default(d.restitution);
  d.friction = o.number("friction").range(0.0, 2.0).or_default(d.friction);
  d.rolling_friction = o.number("rolling_friction").range(0.0, 1.0).or_default(d.rolling_friction);
  if (SpecObject b = o.required_object("ball"); b.valid()) {
    d.ball_diameter = b.number("diameter").range(1e-4, 1.0).required().or_default(d.ball_diameter);
    d.impact_speed = b.number("impact_speed").range(0.0, 20.0).open_below().required().or_default(d.impact_speed);
    b.finish();
  }
  d.lateral_size = o.number("lateral_size").range(1e-4, 10.0).required().or_default(d.lateral_size);
  parse_bed_target(o, d);
  d.random_impact_point = o.text("impact_point").one_of({"random", "centre"}).or_default("random") == "random";
  d.seed = static_cast<std::uint64_t>(o.integer("seed").range(0, std::int64_t{1} << 40).or_default(1));
  d.max_time = o.number("max_time").range(0.0, 10.0).or_default(d.max_time);
  d.fidelity = parse_fidelity(o);
  d.bed_cache_dir = o.text("bed_cache_dir").or_default("");
  d.reuse_impacts = o.boolean("reuse_impacts").or_default(d.reuse_impacts);
  o.finish();
  return d;
}

breakage::StoppingRule parse_replicates(SpecObject& o, breakage::StoppingRule r) {
  r.target_se_relative = o.number("target_se_relative").range(0.0, 1.0).or_default(r.target_se_relative);
  r.target_se_absolute = o.number("target_se_absolute").range(0.0, 10.0).or_default(r.target_se_absolute);
  r.min_replicates = static_cast<std::size_t>(o.integer("min").range(2, 1000).or_default(static_cast<std::int64_t>(r.min_replicates)));
  r.max_replicates = static_cast<std::size_t>(o.integer("max").range(2, 1000).or_default(static_cast<std::int64_t>(r.max_replicates)));
  o.finish();
  if (r.max_replicates < r.min_replicates)
    o.error("max", "must be >= min (" + std::to_string(r.min_replicates) + "), got " + std::to_string(r.max_replicates));
  if (r.target_se_relative <= 0.0 && r.target_se_absolute <= 0.0)
    o.error("target_se_relative", "one of target_se_relative or target_se_absolute must be > 0");
  return r;
}

// A bed's mass fractions: one per class, each in [0, 1], summing to 1.
std::vector<double> parse_fractions(SpecObject& o, const std::string& key, std::size_t n_classes) {
  auto f = o.numbers(key).range(0.0, 1.0).non_empty().required().get();
  if (!f) return {};
  if (f->size() != n_classes) {
    o.error(key, "must have one entry per class (" + std::to_string(n_classes) + "), got " + std::to_string(f->size()));
    return *f;
  }
  const double sum = std::accumulate(f->begin(), f->end(), 0.0);
  if (std::fabs(sum - 1.0) > kFractionSumTolerance)
    o.error(key, "must sum to 1 within " + format_number(kFractionSumTolerance) + ", got " + format_number(sum));
  return *f;
}

// Binary beds: one per fines fraction, of the classes coarse and fine.
void parse_binary(SpecObject& b, std::size_t n_classes, std::vector<BedSpec>& beds) {
  const std::int64_t last = static_cast<std::int64_t>(n_classes) - 1;
  const auto c = b.integer("coarse").range(0, last).or_default(0), f = b.integer("fine").range(0, last).or_default(last);
  if (c >= f) b.error("fine", "must be a finer class (larger index) than coarse (" + std::to_string(c) + ")");
  const auto fractions = b.numbers("fines_fractions").range(0.0, 1.0).open_below().open_above().non_empty().required().get();
  b.finish();
  for (double x : fractions.value_or(std::vector<double>{})) {
    BedSpec bed;
    bed.family = BedFamily::Binary;
    bed.binary_coarse = static_cast<int>(c);
    bed.binary_fine = static_cast<int>(f);
    bed.fines_fraction = x;
    bed.mass_fractions.assign(n_classes, 0.0);
    if (c >= 0 && c < f && f <= last) bed.mass_fractions[c] = 1.0 - x, bed.mass_fractions[f] = x;
    bed.name = "binary-" + std::to_string(c) + "-" + std::to_string(f) + "-fines-" + name_number(x);
    bed.pointer = b.pointer();
    beds.push_back(std::move(bed));
  }
}

void parse_ternary(SpecObject& b, std::size_t n_classes, std::vector<BedSpec>& beds) {
  BedSpec bed;
  bed.family = BedFamily::Ternary;
  bed.mass_fractions = parse_fractions(b, "mass_fractions", n_classes);
  const auto present = std::count_if(bed.mass_fractions.begin(), bed.mass_fractions.end(), [](double v) { return v > 0; });
  if (!bed.mass_fractions.empty() && present != 3)
    b.error("mass_fractions", "a ternary bed has exactly 3 classes with mass > 0, got " + std::to_string(present));
  bed.name = b.text("name").or_default("ternary-" + std::to_string(beds.size()));
  bed.pointer = b.pointer();
  b.finish();
  beds.push_back(std::move(bed));
}

void parse_polydisperse(SpecObject& b, std::size_t n_classes, std::vector<BedSpec>& beds) {
  BedSpec bed;
  bed.family = BedFamily::Polydisperse;
  bed.name = b.text("name").or_default("polydisperse-" + std::to_string(beds.size()));
  bed.pointer = b.pointer();
  if (b.has("mass_fractions") == b.has("from_pbm_time"))
    b.error("mass_fractions", "give exactly one of mass_fractions or from_pbm_time");
  else if (b.has("from_pbm_time"))
    bed.from_pbm_time = b.number("from_pbm_time").at_least(0.0).or_default(0.0);
  else
    bed.mass_fractions = parse_fractions(b, "mass_fractions", n_classes);
  b.finish();
  beds.push_back(std::move(bed));
}

std::vector<BedSpec> parse_beds(SpecObject& o, std::size_t n_classes) {
  std::vector<BedSpec> beds;
  const auto each = [&](const char* key, void (*parse)(SpecObject&, std::size_t, std::vector<BedSpec>&)) {
    const auto* arr = o.get(key);
    if (!arr) return;
    if (!arr->is_array()) return o.error(key, "must be an array of beds");
    for (std::size_t k = 0; k < arr->size(); ++k)
      if (SpecObject b((*arr)[k], child_pointer(o.pointer_of(key), k), o.errors()); b.valid()) parse(b, n_classes, beds);
  };
  each("binary", parse_binary);
  each("ternary", parse_ternary);
  each("polydisperse", parse_polydisperse);
  o.finish();
  return beds;
}

FitSettings parse_fit(SpecObject& f) {
  FitSettings fit;
  std::vector<std::string> names;
  for (const auto form : pbm::fittable_forms()) names.emplace_back(pbm::to_string(form));
  names.emplace_back(kFitEveryForm);
  const std::string form = f.text("form").one_of(names).or_default(pbm::kEffectivenessForms.name_of(fit.forms.front()));
  if (form == kFitEveryForm) fit.forms = pbm::fittable_forms();
  else if (const auto* entry = pbm::kEffectivenessForms.find(form)) fit.forms = {entry->key};
  // Only a starting point: each fit clamps it into its form's bounds (engine/pbm/fit_effectiveness.hpp). A
  // single form whose kappa cannot be negative (saturating) refuses a negative start too.
  const double kappa_limit = pbm::kFCap - 1.0;
  const bool kappa_nonnegative = fit.forms.size() == 1 && pbm::kEffectivenessForms.of(fit.forms.front()).kappa.lo >= 0.0;
  fit.kappa0 = f.number("kappa0").range(kappa_nonnegative ? 0.0 : -kappa_limit, kappa_limit).or_default(fit.kappa0);
  fit.omega0 = f.number("omega0").range(0.0, pbm::kOmegaMax).or_default(fit.omega0);
  fit.weighted = f.boolean("weighted").or_default(fit.weighted);
  f.finish();
  return fit;
}

// /pbm/effectiveness holds only the bound on F: {"bounds": "dem_range" | "none" | [lo, hi]} (the form is the fit's).
PbmBounds parse_pbm_bounds(const nlohmann::json& e, FieldErrors& errors) {
  PbmBounds b;
  const std::string ptr = "/pbm/effectiveness";
  if (!e.is_object()) {
    errors.add(ptr, "must be an object {bounds}: the form is set by the study (fitted F, and LTINV)");
    return b;
  }
  for (const auto& [key, value] : e.items())
    if (key != "bounds") errors.add(ptr + "/" + key, "is set by the study (fitted F, and LTINV); only bounds may be given");
  if (!e.contains("bounds")) return b;
  const nlohmann::json& v = e.at("bounds");
  if (v.is_string()) {
    if (v == "dem_range" || v == "none") b.source = v == "none" ? PbmBounds::Source::None : PbmBounds::Source::DemRange;
    else errors.add(ptr + "/bounds", "must be \"dem_range\", \"none\" or [lo, hi]");
  } else if (const auto given = pbm::parse_effectiveness_bounds(v, ptr + "/bounds", errors)) {
    b.source = PbmBounds::Source::Given;
    b.given = *given;
  }
  return b;
}

std::optional<pbm::PbmSpec> parse_pbm(const nlohmann::json& j, FieldErrors& errors, PbmBounds& bounds) {
  if (!j.is_object()) {
    errors.add("/pbm", "must be an object (a pbm spec without fit; effectiveness only with bounds)");
    return std::nullopt;
  }
  if (j.contains("fit")) {
    errors.add("/pbm/fit", "is set by the study (fitted F, and LTINV), remove it");
    return std::nullopt;
  }
  nlohmann::json without_effectiveness = j;
  if (j.contains("effectiveness")) {
    bounds = parse_pbm_bounds(j.at("effectiveness"), errors);
    without_effectiveness.erase("effectiveness");
  }
  try {
    return pbm::parse_pbm_spec(without_effectiveness);
  } catch (const ValidationError& e) {
    for (const auto& f : e.errors()) errors.add("/pbm" + f.pointer, f.reason);
  }
  return std::nullopt;
}

// Fields older specs had that name programs or paths on the host: refused with a reason, never read.
constexpr const char* kHostOnlyExecutorFields[] = {"submit_command", "queue_command", "cancel_command", "millkin_run",
                                                   "work_dir"};

ExecutorSettings parse_executor(SpecObject& o) {
  for (const char* field : kHostOnlyExecutorFields)
    if (o.has(field))
      o.error(field, "is server configuration, not part of a spec: which programs run and where their files go is "
                     "set by the host (millkin-server --slurm-* flags, millkin-run --slurm-* flags); remove it");
  ExecutorSettings e;
  const auto kind = o.text("kind").one_of(kExecutorKinds.names()).or_default(kExecutorKinds.name_of(e.kind));
  if (const ExecutorKindEntry* entry = kExecutorKinds.find(kind)) e.kind = entry->key;
  e.workers = static_cast<std::size_t>(o.integer("workers").range(1, 256).or_default(1));
  auto& s = e.slurm_job;
  s.partition = o.text("partition").or_default("");
  if (o.has("partition") && o.get("partition")->is_string() && !is_slurm_partition(s.partition))
    o.error("partition", "must be a Slurm partition name: 1 to 64 of A-Z a-z 0-9 _ . -");
  s.time_limit = o.text("time_limit").or_default(s.time_limit);
  if (!is_slurm_time_limit(s.time_limit))  // a non-string kept the (valid) default and has its own error
    o.error("time_limit", "must be a Slurm time limit: minutes (1 to 6 digits), HH:MM:SS or D-HH:MM:SS, not zero");
  s.cpus_per_task = static_cast<int>(o.integer("cpus_per_task").range(1, 1024).or_default(1));
  s.max_concurrent = static_cast<int>(o.integer("max_concurrent").range(0, 100000).or_default(0));
  o.finish();
  return e;
}

// The SE comes from packing means: a bed must be allowed at least kMinPackings packings.
void check_replicates_allow_packings(const nlohmann::json& j, const StudySpec& s, FieldErrors& errors) {
  const std::size_t fewest = breakage::StoppingRule::kMinPackings * s.dem.fidelity.impacts_per_packing;
  if (s.replicates.max_replicates < fewest)
    errors.add(j.contains("replicates") ? "/replicates/max" : "/dem/impacts_per_packing",
               "replicates.max must allow " + std::to_string(breakage::StoppingRule::kMinPackings) +
                   " packings of impacts_per_packing (" + std::to_string(s.dem.fidelity.impacts_per_packing) +
                   ") impacts, i.e. be >= " + std::to_string(fewest) + ", got " + std::to_string(s.replicates.max_replicates));
}

// Mono beds of every class that any bed holds (the references k_i of F_i), first.
std::vector<BedSpec> with_mono_beds(const std::vector<BedSpec>& beds, std::size_t n) {
  std::vector<bool> used(n, false);
  for (const auto& bed : beds) {
    if (bed.from_pbm_time) used.assign(n, true);
    for (std::size_t i = 0; i < bed.mass_fractions.size(); ++i) used[i] = used[i] || bed.mass_fractions[i] > 0.0;
  }
  std::vector<BedSpec> all;
  for (std::size_t i = 0; i < n; ++i) {
    if (!used[i]) continue;
    BedSpec mono;
    mono.family = BedFamily::Mono;
    mono.name = "mono-" + std::to_string(i);
    mono.mass_fractions.assign(n, 0.0);
    mono.mass_fractions[i] = 1.0;
    mono.pointer = "/class_diameters/" + std::to_string(i);
    all.push_back(std::move(mono));
  }
  all.insert(all.end(), beds.begin(), beds.end());
  return all;
}

}  // namespace

StudySpec parse_study_spec(const nlohmann::json& j) {
  FieldErrors errors;
  SpecObject root(j, "", errors);
  errors.throw_if_any();
  root.text("$schema").get();  // the schema's name and a note: read only to be strings
  root.text("description").get();
  StudySpec s;
  s.class_diameters = root.numbers("class_diameters").range(1e-6, 1.0).size(2, kMaxClasses).required().get().value_or(
      std::vector<double>{});
  for (std::size_t k = 1; k < s.class_diameters.size(); ++k)
    if (!(s.class_diameters[k] < s.class_diameters[k - 1]))
      errors.add("/class_diameters/" + std::to_string(k), "must be smaller than the previous (coarse to fine)");
  if (SpecObject b = root.required_object("breakage"); b.valid()) s.breakage = parse_breakage(b);
  if (SpecObject d = root.required_object("dem"); d.valid()) s.dem = parse_dem(d);
  s.replicates = s.dem.fidelity.replicates;
  if (SpecObject r = root.object("replicates"); r.valid()) s.replicates = parse_replicates(r, s.replicates);
  check_replicates_allow_packings(j, s, errors);
  // The beds are checked against the classes given, even when a diameter was refused.
  const auto* given = root.get("class_diameters");
  const std::size_t n = given && given->is_array() ? given->size() : 0;
  if (SpecObject b = root.required_object("beds"); b.valid()) s.beds = parse_beds(b, n);
  if (SpecObject f = root.object("fit"); f.valid()) s.fit = parse_fit(f);
  if (root.has("pbm")) s.pbm = parse_pbm(j.at("pbm"), errors, s.pbm_bounds);
  if (SpecObject e = root.object("executor"); e.valid()) s.executor = parse_executor(e);
  root.finish();
  for (const auto& bed : s.beds)
    if (bed.from_pbm_time && !j.contains("pbm"))
      errors.add(bed.pointer + "/from_pbm_time", "needs the spec's pbm section (the PSD comes from its LTINV solution)");
  errors.throw_if_any();
  s.beds = with_mono_beds(s.beds, n);
  return s;
}

}  // namespace millkin::study
