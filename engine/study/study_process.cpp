#include "study/study_process.hpp"

#include <stdlib.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>
#include <optional>
#include <sstream>
#include <stdexcept>

#include "common/host_config.hpp"
#include "common/validation.hpp"
#include "dem/bed.hpp"
#include "dem/scene.hpp"
#include "study/dem_runner.hpp"
#include "study/dem_scene.hpp"
#include "study/executor_kinds.hpp"
#include "study/pbm_comparison.hpp"
#include "study/study_runner.hpp"
#include "study/study_spec.hpp"

namespace millkin::study {

namespace fs = std::filesystem;

namespace {

// The spec chooses an executor by name; only one the host offers may be chosen.
// And it names no directory of the host unless the host allows it (the offline runner).
void check_host_offers(const StudySpec& spec, const HostConfig& host) {
  FieldErrors e;
  if (const std::string why = kExecutorKinds.of(spec.executor.kind).unavailable(host); !why.empty())
    e.add("/executor/kind", why);
  if (!spec.dem.bed_cache_dir.empty() && !host.spec_paths)
    e.add("/dem/bed_cache_dir", "names a directory on the server, which a spec may not: the server keeps settled beds "
                                "in its data directory (bed_cache_dir is for millkin-run only)");
  e.throw_if_any();
}

// The largest bed of a study is the mono bed of its finest class (same mass or height, smallest particles):
// refuse the study before any impact if that bed would not fit.
void check_largest_bed(const StudySpec& s) {
  for (std::size_t b = s.beds.size(); b-- > 0;) {
    if (s.beds[b].family != BedFamily::Mono) continue;
    FieldErrors too_large, remapped;
    std::optional<dem::Scene> scene;
    try {
      scene = dem::parse_scene(dem_scene_for(s, s.beds[b], b, 0));
    } catch (const ValidationError&) {
      continue;  // a scene the DEM refuses is reported, with its reason, when its impact runs
    }
    dem::check_bed_size(*scene, too_large);
    try {
      too_large.throw_if_any();
    } catch (const ValidationError& e) {
      for (const auto& f : e.errors())
        remapped.add(s.dem.target == BedTarget::SameMass ? "/dem/bed_mass" : "/dem/bed_height",
                     "bed " + s.beds[b].name + ": " + f.reason);
      remapped.throw_if_any();
    }
  }
}

}  // namespace

void validate_spec(const nlohmann::json& spec) {
  const StudySpec s = parse_study_spec(spec);
  check_host_offers(s, *host_config());
  check_largest_bed(s);
}

ProcessResult run_process(const nlohmann::json& spec_json, const JobContext& ctx) {
  StudySpec spec = parse_study_spec(spec_json);
  const std::shared_ptr<const HostConfig> host = host_config();  // one configuration for the whole run
  check_host_offers(spec, *host);
  const auto run = kExecutorKinds.of(spec.executor.kind).run;
  return run(std::move(spec), *host, ctx);
}

namespace {

std::string pm(const nlohmann::json& e) {
  if (e.is_null()) return "      —       ";
  char b[64];
  if (e["se"].is_null()) std::snprintf(b, sizeof b, "%6.3f ±   ?  ", e["mean"].get<double>());
  else std::snprintf(b, sizeof b, "%6.3f ± %5.3f", e["mean"].get<double>(), e["se"].get<double>());
  return b;
}

std::string num(const nlohmann::json& v, const char* format = "%.4g") {
  if (!v.is_number()) return "—";
  char b[64];
  std::snprintf(b, sizeof b, format, v.get<double>());
  return b;
}

}  // namespace

std::string text_report(const ProcessResult& result) {
  const auto& j = result.summary;
  std::ostringstream o;
  const auto& classes = j.at("classes");
  o << "Mechanistic effectiveness factors F_i = k_i(bed) / k_i(mono bed of class i), mean ± standard error\n";
  o << "fidelity " << j["settings"]["fidelity"].get<std::string>() << ", E × "
    << num(j["settings"]["youngs_modulus_scale"]) << ", dt × " << num(j["settings"]["dt_fraction"])
    << ", reference " << j["settings"]["reference"].get<std::string>() << ", energy ";
  // Results stored by an engine before issue 10 have the energy as a plain string and no packings.
  const auto& energy = j["settings"].contains("energy") ? j["settings"]["energy"] : nlohmann::json();
  if (energy.is_object()) o << energy.value("definition", "") << " shared by " << energy.value("partition", "");
  else o << energy.dump() << " (whole pair)";
  o << ", " << j["settings"]["rate_form"].get<std::string>() << " form\n";
  if (const auto& st = j["settings"].value("settle", nlohmann::json()); st.is_object()) {  // since 24 Dec 2026
    const double soft = st.value("stiffness_scale", 1.0);
    o << "beds settled at " << (soft < 1.0 ? "E × " + num(soft) + " then relaxed at E" : std::string("E"))
      << ", to an rms speed of " << num(1e3 * st.value("rest_speed", 0.0)) << " mm/s, steps at "
      << num(st.value("contact_fraction_scale", 1.0)) << " × the contact fraction\n";
  }
  o << "standard errors from per-packing means (the packing is the unit; "
    << j["settings"].value("impacts_per_packing", 0) << " impacts per packing); mono beds are their own reference "
       "(F = 1 by construction)\n\n";
  // F and ln F side by side: ln F is how F multiplies the rate, and on it the two effects compare fairly.
  for (const char* key : {"F", "ln_F"}) {
    o << "bed                              imp/pk  stop            ";
    for (std::size_t i = 0; i < classes.size(); ++i) {
      char h[64];
      std::snprintf(h, sizeof h, " %4s_c%zu (%.3g mm) ", key, i, classes[i].get<double>() * 1e3);
      o << h;
    }
    o << "\n";
    for (const auto& b : j.at("beds")) {
      char line[96];
      std::snprintf(line, sizeof line, "%-32.32s %3d/%-2d  %-15s ", b["name"].get<std::string>().c_str(),
                    b.value("impacts", b.value("replicates", 0)), b.value("packings", 0), b["stop"].get<std::string>().c_str());
      o << line;
      if (b.contains(key))
        for (const auto& f : b[key]) o << "  " << pm(f) << " ";
      o << "\n";
    }
    o << "\n";
  }
  o << "energy balance per impact (mean): collision energy Σ E_c, the shares given to particles / ball / plate, "
       "attributed ÷ Σ E_c, and the share of elastic work in contacts that existed before the ball arrived\n";
  for (const auto& b : j.at("beds")) {
    if (!b.contains("energy_balance")) continue;
    const auto& e = b["energy_balance"];
    const double total = e["collision_energy_J"].get<double>();
    const auto share = [&](const char* body) { return num(total > 0 ? nlohmann::json(e["attributed_energy_J"][body].get<double>() / total) : nlohmann::json(nullptr), "%.3f"); };
    char line[200];
    std::snprintf(line, sizeof line, "  %-32.32s %10s J  %6s / %6s / %6s  %6s  pre-existing %5s\n",
                  b["name"].get<std::string>().c_str(), num(e["collision_energy_J"]).c_str(), share("particles").c_str(),
                  share("ball").c_str(), share("plate").c_str(), num(e["attributed_over_collision"], "%.4f").c_str(),
                  num(e["pre_existing_contacts"]["elastic_work_share"], "%.3f").c_str());
    o << line;
  }
  // An F from a handful of particles (a PSD's trace classes) is mostly chance; say so next to the table.
  std::string few;
  for (const auto& b : j.at("beds"))
    for (std::size_t i = 0; i < b["fewest_particles"].size(); ++i) {
      const int n = b["fewest_particles"][i].get<int>();
      if (n > 0 && n < kFewParticles)  // 0: the class is absent and has no F at all
        few += "  " + b["name"].get<std::string>() + " class " + std::to_string(i) + ": " + std::to_string(n) + "\n";
    }
  if (!few.empty())
    o << "F from fewer than " << kFewParticles << " particles in some packing (read with care), fewest per packing:\n" << few;
  o << "\nfit of F to the binary beds (power law F_i = (Σ_q (x_q/x_i)^ω m_q)^κ, saturating F_i = 1/(1 + κ Σ_{q>i} "
       "(x_q/x_i)^ω m_q), split power law: ω_a for q < i, ω_d for q > i): ";
  if (j["fit"].contains("forms")) {
    o << j["fit"]["form"].get<std::string>() << " (" << j["fit"]["selected_by"].get<std::string>() << "; ln F of the points "
      << (j["fit"]["weighting"] == "covariance" ? "weighted by their covariance, each mono's error shared by its class"
                                                : "unweighted")
      << ")\n";
    const auto value = [](const nlohmann::json& p) {
      return num(p["value"]) + " ± " + num(p["se"]) + (p["at_bound"].get<bool>() ? " (at bound)" : "");
    };
    for (const auto& f : j["fit"]["forms"]) {
      const auto& p = f["parameters"];
      o << "  " << f["form"].get<std::string>() << ": κ = " << value(p["kappa"]);
      if (p.contains("omega")) o << ", ω = " << value(p["omega"]);
      if (p.contains("omega_a")) o << ", ω_a = " << value(p["omega_a"]) << ", ω_d = " << value(p["omega_d"]);
      if (p.contains("kappa_omega_a")) o << ", κω_a = " << value(p["kappa_omega_a"]) << ", κω_d = " << value(p["kappa_omega_d"]);
      if (p.contains("kappa_omega")) o << ", κω = " << value(p["kappa_omega"]);
      o << " (RMSE " << num(f["rmse"]) << ", R² " << num(f["r_squared"]) << ", AICc " << num(f["aicc"]) << ", "
        << f["points"].get<int>() << " points; leave-one-out RMSE " << num(f["leave_one_out"]["rmse"])
        << "; mixtures RMSE " << num(f["prediction"]["rmse"]) << ", max |error| "
        << num(f["prediction"]["max_abs_error"]) << ")\n";
    }
  } else {
    o << j["fit"].value("note", "") << "\n";
  }
  if (j.contains("prediction")) {
    const auto& p = j["prediction"];
    o << "prediction of the ternary / polydisperse beds: RMSE " << num(p["rmse"]) << ", max |error| "
      << num(p["max_abs_error"]) << ", within 2 se: " << num(p["within_2se"], "%.2f") << "\n";
    for (const auto& q : p["points"])
      o << "  " << q["bed"].get<std::string>() << " class " << q["class"].get<int>() << ": DEM " << num(q["F_dem"], "%.3f")
        << " ± " << num(q["se_dem"], "%.3f") << ", model " << num(q["F_model"], "%.3f") << "\n";
  }
  if (j.contains("pbm") && j["pbm"].contains("times")) {
    o << pbm_comparison_report(j["pbm"]);
  } else if (j.contains("pbm")) {
    o << j["pbm"].value("note", "") << "\n";
  }
  const auto& perf = j["performance"];
  const int from_cache = perf.value("impacts_from_cache", 0);
  o << "\n" << perf["impacts"].get<int>() << " impacts";
  if (from_cache > 0) o << " (" << from_cache << " read from the impact cache, not simulated again)";
  o << ", sweep " << num(perf["sweep_s"], "%.1f") << " s (" << num(perf["per_impact_s"], "%.2f")
    << " s per impact simulated), total " << num(perf["total_s"], "%.1f") << " s\n";
  return o.str();
}

}  // namespace millkin::study
