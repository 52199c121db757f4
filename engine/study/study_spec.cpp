#include "study/study_spec.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>

#include "breakage/energy_accounting_spec.hpp"
#include "pbm/fit_effectiveness.hpp"
#include "study/spec_reader.hpp"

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

std::string fmt(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", v);
  return b;
}

MaterialProperties parse_material(const SpecObject& o, MaterialProperties d) {
  o.refuse_unknown({"youngs_modulus", "poisson_ratio", "density"});
  return {o.number("youngs_modulus", d.youngs_modulus, {1e5, 1e13, false, false}),
          o.number("poisson_ratio", d.poisson_ratio, {-1.0, 0.5, true, true}),
          o.number("density", d.density, {1.0, 1e5, false, false})};
}

breakage::BreakageModel parse_breakage(const SpecObject& o, FieldErrors& errors) {
  o.refuse_unknown({"f_mat", "x_w_min", "energy", "rate_form", "contacts"});
  breakage::BreakageModel m;
  m.material.f_mat = o.required_number("f_mat", Range::positive());
  m.material.x_w_min = o.required_number("x_w_min", Range::non_negative());
  m.energy = breakage::parse_energy_accounting(o.get("energy"), o.pointer_of("energy"), errors);
  breakage::parse_rate_form(o.text("rate_form", "rate", {"rate", "probability"}), m.form);
  if (const auto* c = o.get("contacts")) {
    m.contacts = breakage::ContactSelection::none();
    if (!c->is_array() || c->empty()) {
      o.error("contacts", "must be a non-empty array of contact kinds");
    } else {
      for (std::size_t k = 0; k < c->size(); ++k) {
        const auto& e = (*c)[k];
        if (!e.is_string() || !m.contacts.add(e.get<std::string>())) {
          std::string known;
          for (const auto& n : breakage::ContactSelection::known_names()) known += (known.empty() ? "" : ", ") + n;
          o.error("contacts", k, "must be one of " + known);
        }
      }
    }
  }
  return m;
}

DemSettings parse_dem(const SpecObject& o, FieldErrors& errors) {
  o.refuse_unknown({"particle_material", "ball_material", "plate_material", "restitution", "friction",
                    "rolling_friction", "ball", "lateral_size", "bed_mass", "bed_height", "impact_point", "seed",
                    "max_time", "fidelity", "youngs_modulus_scale", "dt_fraction", "lateral_scale",
                    "impacts_per_packing", "settle_stiffness_scale", "bed_cache_dir"});
  DemSettings d;
  if (auto m = o.object("particle_material", false)) d.particle = parse_material(*m, d.particle);
  if (auto m = o.object("ball_material", false)) d.ball = parse_material(*m, d.ball);
  if (auto m = o.object("plate_material", false)) d.plate = parse_material(*m, d.plate);
  d.restitution = o.number("restitution", d.restitution, {0.01, 1.0, false, false});
  d.friction = o.number("friction", d.friction, Range::closed(0.0, 2.0));
  d.rolling_friction = o.number("rolling_friction", d.rolling_friction, Range::closed(0.0, 1.0));
  if (auto b = o.object("ball", true)) {
    b->refuse_unknown({"diameter", "impact_speed"});
    d.ball_diameter = b->required_number("diameter", {1e-4, 1.0, false, false});
    d.impact_speed = b->required_number("impact_speed", {0.0, 20.0, true, false});
  }
  d.lateral_size = o.required_number("lateral_size", {1e-4, 10.0, false, false});
  const bool has_mass = o.has("bed_mass"), has_height = o.has("bed_height");
  if (has_mass == has_height) {
    errors.add(o.pointer_of("bed_mass"),
               "give exactly one of bed_mass (kg; reference beds of the same mass, the default of method.md §4.2) "
               "or bed_height (m; reference beds of the same height)");
  } else if (has_mass) {
    d.target = BedTarget::SameMass;
    d.bed_mass = o.number("bed_mass", 0.0, Range::positive());
  } else {
    d.target = BedTarget::SameHeight;
    d.bed_height = o.number("bed_height", 0.0, Range::positive());
  }
  d.random_impact_point = o.text("impact_point", "random", {"random", "centre"}) == "random";
  d.seed = static_cast<std::uint64_t>(o.integer("seed", 1, 0, 1L << 40));
  d.max_time = o.number("max_time", 0.0, Range::closed(0.0, 10.0));
  const std::string preset = o.text("fidelity", "standard", {"draft", "standard", "reference"});
  d.fidelity = *fidelity_preset(preset);
  d.fidelity.youngs_modulus_scale = o.number("youngs_modulus_scale", d.fidelity.youngs_modulus_scale, {1e-6, 1.0, false, false});
  d.fidelity.dt_fraction = o.number("dt_fraction", d.fidelity.dt_fraction, {0.0, 1.0, true, false});
  d.fidelity.lateral_scale = o.number("lateral_scale", d.fidelity.lateral_scale, {0.1, 10.0, false, false});
  d.fidelity.impacts_per_packing =
      static_cast<int>(o.integer("impacts_per_packing", d.fidelity.impacts_per_packing, 1, 1000));
  d.fidelity.settle_stiffness_scale =
      o.number("settle_stiffness_scale", d.fidelity.settle_stiffness_scale, Range::closed(1e-4, 1.0));
  d.bed_cache_dir = o.text("bed_cache_dir", "");
  return d;
}

breakage::StoppingRule parse_replicates(const SpecObject& o, breakage::StoppingRule r) {
  o.refuse_unknown({"target_se_relative", "target_se_absolute", "min", "max"});
  r.target_se_relative = o.number("target_se_relative", r.target_se_relative, Range::closed(0.0, 1.0));
  r.target_se_absolute = o.number("target_se_absolute", r.target_se_absolute, Range::closed(0.0, 10.0));
  r.min_replicates = static_cast<std::size_t>(o.integer("min", static_cast<long>(r.min_replicates), 2, 1000));
  r.max_replicates = static_cast<std::size_t>(o.integer("max", static_cast<long>(r.max_replicates), 2, 1000));
  if (r.max_replicates < r.min_replicates)
    o.error("max", "must be >= min (" + std::to_string(r.min_replicates) + "), got " + std::to_string(r.max_replicates));
  if (r.target_se_relative <= 0.0 && r.target_se_absolute <= 0.0)
    o.error("target_se_relative", "one of target_se_relative or target_se_absolute must be > 0");
  return r;
}

void check_fractions(const SpecObject& o, const std::string& key, const std::vector<double>& f, std::size_t n_classes,
                     FieldErrors& errors) {
  if (f.empty()) return;
  if (f.size() != n_classes) {
    errors.add(o.pointer_of(key), "must have one entry per class (" + std::to_string(n_classes) + "), got " +
                                      std::to_string(f.size()));
    return;
  }
  const double sum = std::accumulate(f.begin(), f.end(), 0.0);
  if (std::fabs(sum - 1.0) > kFractionSumTolerance)
    errors.add(o.pointer_of(key), "must sum to 1 within " + fmt(kFractionSumTolerance) + ", got " + fmt(sum));
}

std::vector<BedSpec> parse_beds(const SpecObject& o, std::size_t n_classes, FieldErrors& errors) {
  o.refuse_unknown({"binary", "ternary", "polydisperse"});
  std::vector<BedSpec> beds;
  auto each = [&](const char* key, auto&& fn) {
    const auto* arr = o.get(key);
    if (!arr) return;
    if (!arr->is_array()) {
      o.error(key, "must be an array of beds");
      return;
    }
    for (std::size_t k = 0; k < arr->size(); ++k) {
      SpecObject b((*arr)[k], o.pointer_of(key) + "/" + std::to_string(k), errors);
      if (b.valid()) fn(b);
    }
  };
  const long last = static_cast<long>(n_classes) - 1;
  each("binary", [&](const SpecObject& b) {
    b.refuse_unknown({"coarse", "fine", "fines_fractions"});
    const long c = b.integer("coarse", 0, 0, last), f = b.integer("fine", last, 0, last);
    if (c >= f) b.error("fine", "must be a finer class (larger index) than coarse (" + std::to_string(c) + ")");
    for (double x : b.numbers("fines_fractions", {0.0, 1.0, true, true}, 1, true)) {
      BedSpec bed;
      bed.family = BedFamily::Binary;
      bed.binary_coarse = static_cast<int>(c);
      bed.binary_fine = static_cast<int>(f);
      bed.fines_fraction = x;
      bed.mass_fractions.assign(n_classes, 0.0);
      if (c >= 0 && c < f && f <= last) bed.mass_fractions[c] = 1.0 - x, bed.mass_fractions[f] = x;
      bed.name = "binary-" + std::to_string(c) + "-" + std::to_string(f) + "-fines-" + fmt(x);
      bed.pointer = b.pointer();
      beds.push_back(std::move(bed));
    }
  });
  each("ternary", [&](const SpecObject& b) {
    b.refuse_unknown({"name", "mass_fractions"});
    BedSpec bed;
    bed.family = BedFamily::Ternary;
    bed.mass_fractions = b.numbers("mass_fractions", Range::closed(0.0, 1.0), 1, true);
    check_fractions(b, "mass_fractions", bed.mass_fractions, n_classes, errors);
    const auto present = std::count_if(bed.mass_fractions.begin(), bed.mass_fractions.end(), [](double v) { return v > 0; });
    if (!bed.mass_fractions.empty() && present != 3)
      b.error("mass_fractions", "a ternary bed has exactly 3 classes with mass > 0, got " + std::to_string(present));
    bed.name = b.text("name", "ternary-" + std::to_string(beds.size()));
    bed.pointer = b.pointer();
    beds.push_back(std::move(bed));
  });
  each("polydisperse", [&](const SpecObject& b) {
    b.refuse_unknown({"name", "mass_fractions", "from_pbm_time"});
    BedSpec bed;
    bed.family = BedFamily::Polydisperse;
    bed.name = b.text("name", "polydisperse-" + std::to_string(beds.size()));
    bed.pointer = b.pointer();
    if (b.has("mass_fractions") == b.has("from_pbm_time")) {
      b.error("mass_fractions", "give exactly one of mass_fractions or from_pbm_time");
    } else if (b.has("from_pbm_time")) {
      bed.from_pbm_time = b.number("from_pbm_time", 0.0, Range::non_negative());
    } else {
      bed.mass_fractions = b.numbers("mass_fractions", Range::closed(0.0, 1.0), 1, true);
      check_fractions(b, "mass_fractions", bed.mass_fractions, n_classes, errors);
    }
    beds.push_back(std::move(bed));
  });
  return beds;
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

ExecutorSettings parse_executor(const SpecObject& o) {
  o.refuse_unknown({"kind", "workers", "partition", "time_limit", "cpus_per_task", "max_concurrent", "submit_command",
                    "queue_command", "cancel_command", "millkin_run", "work_dir"});
  for (const char* field : kHostOnlyExecutorFields)
    if (o.has(field))
      o.error(field, "is server configuration, not part of a spec: which programs run and where their files go is "
                     "set by the host (millkin-server --slurm-* flags, millkin-run --slurm-* flags); remove it");
  ExecutorSettings e;
  e.slurm = o.text("kind", "local", {"local", "slurm"}) == "slurm";
  e.workers = static_cast<std::size_t>(o.integer("workers", 1, 1, 256));
  auto& s = e.slurm_job;
  s.partition = o.text("partition", "");
  if (o.has("partition") && o.get("partition")->is_string() && !is_slurm_partition(s.partition))
    o.error("partition", "must be a Slurm partition name: 1 to 64 of A-Z a-z 0-9 _ . -");
  s.time_limit = o.text("time_limit", s.time_limit);
  if (!is_slurm_time_limit(s.time_limit))  // a non-string kept the (valid) default and has its own error
    o.error("time_limit", "must be a Slurm time limit: minutes (1 to 6 digits), HH:MM:SS or D-HH:MM:SS, not zero");
  s.cpus_per_task = static_cast<int>(o.integer("cpus_per_task", 1, 1, 1024));
  s.max_concurrent = static_cast<int>(o.integer("max_concurrent", 0, 0, 100000));
  return e;
}

}  // namespace

StudySpec parse_study_spec(const nlohmann::json& j) {
  FieldErrors errors;
  SpecObject root(j, "", errors);
  errors.throw_if_any();
  root.refuse_unknown({"$schema", "description", "class_diameters", "breakage", "dem", "replicates", "beds", "fit", "pbm",
                       "executor"});
  StudySpec s;
  s.class_diameters = root.numbers("class_diameters", {1e-6, 1.0, false, false}, 2, true);
  if (s.class_diameters.size() > kMaxClasses)
    root.error("class_diameters", "at most " + std::to_string(kMaxClasses) + " classes, got " + std::to_string(s.class_diameters.size()));
  for (std::size_t k = 1; k < s.class_diameters.size(); ++k)
    if (!(s.class_diameters[k] < s.class_diameters[k - 1]))
      errors.add("/class_diameters/" + std::to_string(k), "must be smaller than the previous (coarse to fine)");
  if (auto b = root.object("breakage", true)) s.breakage = parse_breakage(*b, errors);
  if (auto d = root.object("dem", true)) s.dem = parse_dem(*d, errors);
  s.replicates = s.dem.fidelity.replicates;
  if (auto r = root.object("replicates", false)) s.replicates = parse_replicates(*r, s.replicates);
  // The SE comes from packing means: a bed must be allowed at least kMinPackings packings.
  const std::size_t fewest = breakage::StoppingRule::kMinPackings * s.dem.fidelity.impacts_per_packing;
  if (s.replicates.max_replicates < fewest)
    errors.add(j.contains("replicates") ? "/replicates/max" : "/dem/impacts_per_packing",
               "replicates.max must allow " + std::to_string(breakage::StoppingRule::kMinPackings) +
                   " packings of impacts_per_packing (" + std::to_string(s.dem.fidelity.impacts_per_packing) +
                   ") impacts, i.e. be >= " + std::to_string(fewest) + ", got " + std::to_string(s.replicates.max_replicates));
  const std::size_t n = s.class_diameters.size();
  if (auto b = root.object("beds", true)) s.beds = parse_beds(*b, n, errors);
  if (auto f = root.object("fit", false)) {
    f->refuse_unknown({"form", "kappa0", "omega0", "weighted"});
    const std::string form = f->text("form", "power_law", {"power_law", "saturating", "split_power_law", "auto"});
    s.fit.form = form == "saturating"        ? FitFormChoice::Saturating
                 : form == "split_power_law" ? FitFormChoice::SplitPowerLaw
                 : form == "auto"            ? FitFormChoice::Auto
                                             : FitFormChoice::PowerLaw;
    // Only a starting point: each fit clamps it into its form's bounds (engine/pbm/fit_effectiveness.hpp).
    const double kappa_limit = pbm::kFCap - 1.0;
    s.fit.kappa0 = f->number("kappa0", s.fit.kappa0,
                             s.fit.form == FitFormChoice::Saturating ? Range::closed(0.0, kappa_limit)
                                                                     : Range::closed(-kappa_limit, kappa_limit));
    s.fit.omega0 = f->number("omega0", s.fit.omega0, Range::closed(0.0, pbm::kOmegaMax));
    s.fit.weighted = f->boolean("weighted", s.fit.weighted);
  }
  if (j.contains("pbm")) s.pbm = parse_pbm(j.at("pbm"), errors, s.pbm_bounds);
  if (auto e = root.object("executor", false)) s.executor = parse_executor(*e);
  for (const auto& bed : s.beds)
    if (bed.from_pbm_time && !j.contains("pbm"))
      errors.add(bed.pointer + "/from_pbm_time", "needs the spec's pbm section (the PSD comes from its LTINV solution)");
  errors.throw_if_any();

  // Mono beds of every class that any bed holds: the references k_i of F_i.
  std::vector<bool> used(n, false);
  for (const auto& bed : s.beds) {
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
  all.insert(all.end(), s.beds.begin(), s.beds.end());
  s.beds = std::move(all);
  return s;
}

}  // namespace millkin::study
