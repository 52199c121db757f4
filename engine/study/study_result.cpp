#include "study/study_runner.hpp"

#include <cmath>

#include "breakage/energy_accounting_spec.hpp"
#include "dem/aggregates.hpp"
#include "pbm/fit_report_json.hpp"
#include "study/dem_scene.hpp"

namespace millkin::study {

namespace {

nlohmann::json estimate_json(const breakage::Estimate& e) {
  if (!std::isfinite(e.mean)) return nullptr;
  return {{"mean", e.mean}, {"se", std::isfinite(e.se) ? nlohmann::json(e.se) : nlohmann::json(nullptr)}};
}

// ln F ± se_F / F (delta method): F multiplies the rate, so its effects add on this scale (method.md §4.1).
nlohmann::json log_estimate_json(const breakage::Estimate& e) {
  if (!std::isfinite(e.mean) || !(e.mean > 0.0)) return nullptr;
  const double se = e.se / e.mean;
  return {{"mean", std::log(e.mean)}, {"se", std::isfinite(se) ? nlohmann::json(se) : nlohmann::json(nullptr)}};
}

nlohmann::json stats_json(const std::vector<breakage::RunningStats>& s) {
  nlohmann::json a = nlohmann::json::array();
  for (const auto& v : s) a.push_back(v.count() ? estimate_json(v.estimate()) : nlohmann::json(nullptr));
  return a;
}

nlohmann::json nan_as_null(const std::vector<double>& v) {
  nlohmann::json a = nlohmann::json::array();
  for (double x : v) a.push_back(std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr));
  return a;
}

// A class's spectrum: stressings per impact and bin, mean ± SE over packings, and those outside the bins.
nlohmann::json spectrum_json(const ClassSpectrum& c) {
  nlohmann::json mean = nlohmann::json::array(), se = nlohmann::json::array();
  for (const auto& e : c.counts) {
    mean.push_back(e.mean);
    se.push_back(std::isfinite(e.se) ? nlohmann::json(e.se) : nlohmann::json(nullptr));
  }
  return {{"counts_per_impact", mean}, {"se", se}, {"below", estimate_json(c.below)}, {"above", estimate_json(c.above)}};
}

// Per class of a bed (null for a class the bed does not hold).
nlohmann::json class_spectra_json(const std::vector<ClassSpectrum>& spectra, const BedSpec& bed) {
  nlohmann::json a = nlohmann::json::array();
  for (std::size_t i = 0; i < spectra.size(); ++i) a.push_back(bed.mass_fractions[i] > 0.0 ? spectrum_json(spectra[i]) : nlohmann::json(nullptr));
  return a;
}

// The bed-major [bed][class][k] arrays of the spectra: mean and SE of each value, NaN where the class is absent
// (or the SE unknown, from one packing).
struct SpectrumTables {
  std::vector<double> mean, se, outside_mean, outside_se;
  void add(const std::vector<ClassSpectrum>& spectra, const BedSpec& bed) {
    for (std::size_t i = 0; i < spectra.size(); ++i) {
      const bool has = bed.mass_fractions[i] > 0.0;
      const auto put = [&](const breakage::Estimate& e, std::vector<double>& m, std::vector<double>& s) {
        m.push_back(has ? e.mean : NAN);
        s.push_back(has && std::isfinite(e.se) ? e.se : NAN);
      };
      for (const auto& e : spectra[i].counts) put(e, mean, se);
      put(spectra[i].below, outside_mean, outside_se);
      put(spectra[i].above, outside_mean, outside_se);
    }
  }
};

// The PBM engine's FitReport (pbm/fit_report_json.hpp) and what the study adds: the form, chi², AIC(c), the
// leave-one-out error and the prediction of the mixtures.
nlohmann::json form_fit_json(const FormFit& f) {
  nlohmann::json j = pbm::fit_report_json(f.report);
  j.update({{"form", to_string(f.model.form)}, {"chi2", 2.0 * f.report.final_cost}, {"aic", f.aic},
            {"aicc", std::isfinite(f.aicc) ? nlohmann::json(f.aicc) : nlohmann::json(nullptr)},
            {"leave_one_out", {{"rmse", f.loo.rmse}, {"max_abs_error", f.loo.max_abs_error}, {"points", f.loo.points}}},
            {"points", f.report.residual_count},
            {"prediction", {{"rmse", f.prediction.rmse}, {"max_abs_error", f.prediction.max_abs_error},
                            {"within_2se", f.prediction.within_2se}, {"points", f.prediction.points.size()}}}});
  return j;
}

}  // namespace

ProcessResult study_result(const StudyOutcome& o) {
  const StudySpec& s = o.spec;
  const std::size_t nc = s.class_diameters.size(), nb = s.beds.size();
  ProcessResult res;
  nlohmann::json& j = res.summary;
  j["classes"] = s.class_diameters;
  j["settings"] = {
      {"fidelity", s.dem.fidelity.name},
      {"youngs_modulus_scale", s.dem.fidelity.youngs_modulus_scale},
      {"dt_fraction", s.dem.fidelity.dt_fraction},
      {"lateral_size", s.dem.lateral_size * s.dem.fidelity.lateral_scale},
      {"reference", s.dem.target == BedTarget::SameMass ? "same_mass" : "same_height"},
      {"energy", breakage::to_json(s.breakage.energy)},
      {"impacts_per_packing", s.dem.fidelity.impacts_per_packing},
      // How the beds were settled: runs that differ only here give other packings (docs/study.md).
      {"settle", settle_settings(s.dem.fidelity)},
      {"rate_form", breakage::to_string(s.breakage.form)},
      {"contacts", s.breakage.contacts.names()},
      {"replicates", {{"target_se_relative", s.replicates.target_se_relative},
                      {"target_se_absolute", s.replicates.target_se_absolute},
                      {"min", s.replicates.min_replicates},
                      {"max", s.replicates.max_replicates}}},
  };
  nlohmann::json beds = nlohmann::json::array();
  std::vector<double> F_mean(nb * nc), F_se(nb * nc), k_mean(nb * nc), k_se(nb * nc);
  SpectrumTables energy_tables, force_tables;
  for (std::size_t b = 0; b < nb; ++b) {
    const auto& bed = s.beds[b];
    const auto& r = o.beds[b];
    const auto k_stats = r.k.per_class();  // computed from the packing means: a value, held for the loop
    nlohmann::json F = nlohmann::json::array(), ln_F = nlohmann::json::array();
    for (std::size_t i = 0; i < nc; ++i) {
      F.push_back(estimate_json(r.F[i]));
      ln_F.push_back(log_estimate_json(r.F[i]));
      F_mean[b * nc + i] = r.F[i].mean, F_se[b * nc + i] = r.F[i].se;
      const auto& ks = k_stats[i];
      const bool has = bed.mass_fractions[i] > 0.0;
      k_mean[b * nc + i] = has ? ks.mean() : NAN, k_se[b * nc + i] = has ? ks.standard_error() : NAN;
    }
    nlohmann::json k = stats_json(k_stats);
    for (std::size_t i = 0; i < nc; ++i)
      if (!(bed.mass_fractions[i] > 0.0) || r.fewest_particles[i] == 0) k[i] = nullptr;  // no particle: no rate
    // Each packing's mean k: a second run of the study can be compared packing by packing (same label, same
    // seeds), far tighter than the two SEs allow when a setting changes the packings only a little.
    nlohmann::json k_per_packing = nlohmann::json::array();
    for (const auto& p : r.k.packing_means()) {
      nlohmann::json row = nlohmann::json::array();
      for (std::size_t i = 0; i < nc; ++i) row.push_back(k[i].is_null() ? nlohmann::json(nullptr) : nlohmann::json(p.k[i]));
      k_per_packing.push_back({{"packing", p.packing}, {"impacts", p.impacts}, {"k", row}});
    }
    const auto energy_spectra = r.analysis.impact_energy_spectra(), force_spectra = r.analysis.normal_force_spectra();
    energy_tables.add(energy_spectra, bed);
    force_tables.add(force_spectra, bed);
    nlohmann::json energy_json = class_spectra_json(energy_spectra, bed);
    const auto stressings = r.analysis.stressings_per_impact(), sums = r.analysis.impact_energy_sum_per_impact();
    for (std::size_t i = 0; i < nc; ++i) {
      if (energy_json[i].is_null()) continue;
      energy_json[i]["stressings_per_impact"] = estimate_json(stressings[i]);
      energy_json[i]["sum_J_per_kg_per_impact"] = estimate_json(sums[i]);
      // Mean W of the class's stressings: the ratio of the two per-impact means.
      energy_json[i]["mean_J_per_kg"] = stressings[i].mean > 0.0 ? nlohmann::json(sums[i].mean / stressings[i].mean) : nlohmann::json(nullptr);
    }
    nlohmann::json entry = {
        {"name", bed.name},
        {"family", to_string(bed.family)},
        {"mass_fractions", bed.mass_fractions},
        {"replicates", r.replicates()},
        {"impacts", r.replicates()},
        {"packings", r.packings()},
        {"fewest_particles", r.fewest_particles},
        {"stop", breakage::to_string(r.stop)},
        {"k", k},
        {"k_per_packing", k_per_packing},
        {"F", F},
        {"ln_F", ln_F},
        {"energy_balance", breakage::to_json(r.energy_balance.mean())},
        {"analysis",
         {{"collisions_per_impact", r.analysis.collisions_per_impact()},
          {"energy_per_impact_J", stats_json(r.analysis.energy())},
          {"specific_energy_J_per_kg", stats_json(r.analysis.specific_energy())},
          {"energy_rate_W", stats_json(r.analysis.energy_rate())},
          {"dissipated_per_impact_J", r.analysis.dissipated_per_impact()},
          {"dissipated_fraction_of_ball_energy", r.analysis.dissipated_fraction_of_ball_energy()},
          {"impact_energy_spectrum", energy_json},
          {"normal_force_distribution", class_spectra_json(force_spectra, bed)}}},
    };
    if (bed.family == BedFamily::Binary) entry["fines_fraction"] = bed.fines_fraction;
    if (bed.from_pbm_time) entry["from_pbm_time"] = *bed.from_pbm_time;
    beds.push_back(entry);
  }
  j["beds"] = beds;
  // What the beds' spectra bin, and their bins (the same for every bed): every contact event counts, each of
  // its particles once, whatever contacts the breakage rate selects.
  const std::string energy_quantity = dem::impact_energy_quantity(s.breakage.energy);
  j["spectra"] = {
      {"counts", "stressings of a particle of the class per impact and bin, mean ± SE over packings; below / above: "
                 "stressings outside the bins"},
      {"impact_energy", {{"quantity", energy_quantity}, {"accounting", breakage::to_json(s.breakage.energy)},
                         {"units", "J/kg"}, {"edges", BedAnalysis::impact_energy_edges()}}},
      {"normal_force", {{"quantity", "maximum normal force of the contact"}, {"units", "N"},
                        {"edges", BedAnalysis::normal_force_edges()}}}};
  if (o.fit) {
    // The chosen form's kappa / omega at the top (what the PBM ran with), every fitted form under "forms".
    const FormFit& f = o.chosen_fit();
    nlohmann::json forms = nlohmann::json::array();
    for (std::size_t k = 0; k < o.fit->fits.size(); ++k) {
      forms.push_back(form_fit_json(o.fit->fits[k]));
      if (k < o.pbm_by_form.size())
        forms.back()["pbm_nonlinear"] = {{"x50", nan_as_null(o.pbm_by_form[k].x50)},
                                         {"x90", nan_as_null(o.pbm_by_form[k].x90)}};
      if (k < o.F_range_by_form.size()) {
        forms.back()["pbm_nonlinear"]["F_min"] = o.F_range_by_form[k].first;
        forms.back()["pbm_nonlinear"]["F_max"] = o.F_range_by_form[k].second;
      }
    }
    j["fit"] = {{"form", to_string(f.model.form)},
                {"selected_by", o.fit->fits.size() > 1 ? "lowest AICc" : "spec"},
                // effectiveness_fit.hpp binary_observations: ln F, SE-weighted with each mono's error shared by its class
                {"residual_scale", pbm::residual_scale_name(kResidualScale)}, {"weighting", s.fit.weighted ? "covariance" : "unweighted"},
                {"rmse", f.report.rmse}, {"r_squared", f.report.r_squared}, {"points", f.report.residual_count},
                {"converged", f.report.converged}, {"message", f.report.message}, {"forms", forms}};
    // kappa and omega (split power law: omega_a, omega_d), not the products kappa_omega*.
    for (const auto& p : f.report.parameters) {
      if (p.name.rfind("kappa_omega", 0) == 0) continue;
      j["fit"][p.name] = p.value;
      j["fit"][p.name + "_se"] = pbm::parameter_json(p)["se"];
      j["fit"][p.name + "_at_bound"] = p.at_bound;
    }
    const PredictionSummary& pred = f.prediction;
    nlohmann::json pts = nlohmann::json::array();
    for (const auto& p : pred.points)
      pts.push_back({{"bed", p.bed}, {"class", p.class_index}, {"F_dem", p.F_dem}, {"se_dem", p.se_dem}, {"F_model", p.F_model}});
    j["prediction"] = {{"form", to_string(f.model.form)}, {"rmse", pred.rmse}, {"max_abs_error", pred.max_abs_error},
                       {"within_2se", pred.within_2se}, {"points", pts}};
  } else {
    j["fit"] = {{"note", o.fit_note}};
  }
  if (o.pbm) {
    const auto& c = *o.pbm;
    j["pbm"] = {{"form", to_string(c.model.form)}, {"kappa", c.model.kappa}, {"omega", c.model.omega}, {"times", c.ltinv.times},
                {"ltinv", {{"x10", nan_as_null(c.ltinv_measures.x10)}, {"x50", nan_as_null(c.ltinv_measures.x50)},
                           {"x90", nan_as_null(c.ltinv_measures.x90)}, {"method", c.ltinv.stats.method}}},
                {"nonlinear", {{"x10", nan_as_null(c.nonlinear_measures.x10)}, {"x50", nan_as_null(c.nonlinear_measures.x50)},
                               {"x90", nan_as_null(c.nonlinear_measures.x90)}, {"method", c.nonlinear.stats.method},
                               {"floor_hit", c.nonlinear.floor_hit},
                               {"mass_balance_error", c.nonlinear.mass_balance_error}}}};
    if (c.model.form == EffectivenessForm::SplitPowerLaw) j["pbm"]["omega_d"] = c.model.omega_d;
    const auto [F_min, F_max] = F_range_along(c.model, s.pbm->problem.grid.representative_sizes(), c.nonlinear.m);
    j["pbm"]["nonlinear"]["F_min"] = F_min;
    j["pbm"]["nonlinear"]["F_max"] = F_max;
    j["pbm"]["bounded"] = bounded_json(c);
    const auto to_vec = [](const Eigen::MatrixXd& m) { return std::vector<double>(m.data(), m.data() + m.size()); };
    // Eigen is column-major: m(i, t) stored with i fastest, i.e. row-major [time][class].
    const std::size_t n = static_cast<std::size_t>(c.ltinv.m.rows()), nt = c.ltinv.times.size();
    res.arrays.push_back({"pbm/times", {nt}, c.ltinv.times, "time unit of the pbm rates", "output times of the PBM solves"});
    res.arrays.push_back({"pbm/sizes", {n}, s.pbm->problem.grid.representative_sizes(), "m", "representative sizes"});
    res.arrays.push_back({"pbm/ltinv_mass_fraction", {nt, n}, to_vec(c.ltinv.m), "1", "m_i(t), LTINV, [time][class]"});
    res.arrays.push_back({"pbm/nonlinear_mass_fraction", {nt, n}, to_vec(c.nonlinear.m), "1",
                          "m_i(t), non-linear with the fitted F (chosen form), [time][class]"});
    if (c.bounds)
      res.arrays.push_back({"pbm/bounded_mass_fraction", {nt, n}, to_vec(c.bounded.m), "1",
                            "m_i(t), non-linear with the fitted F clipped to pbm.bounded.bounds, [time][class]"});
  } else if (!o.pbm_note.empty()) {
    j["pbm"] = {{"note", o.pbm_note}};
  }
  // per_impact_s over the impacts simulated: one read from the cache costs next to nothing.
  const std::size_t simulated = o.impacts - o.impacts_from_cache;
  j["performance"] = {{"impacts", o.impacts}, {"impacts_from_cache", o.impacts_from_cache},
                      {"sweep_s", o.sweep_seconds}, {"total_s", o.total_seconds},
                      {"per_impact_s", simulated ? o.sweep_seconds / simulated : 0.0}};

  res.arrays.push_back({"study/F_mean", {nb, nc}, F_mean, "1", "mechanistic F per bed and class, [bed][class]"});
  res.arrays.push_back({"study/F_se", {nb, nc}, F_se, "1", "standard error of F, [bed][class]"});
  res.arrays.push_back({"study/k_mean", {nb, nc}, k_mean, "1", "specific breakage rate per ball impact, [bed][class]"});
  res.arrays.push_back({"study/k_se", {nb, nc}, k_se, "1", "standard error of k, [bed][class]"});
  res.arrays.push_back({"study/class_diameters", {nc}, s.class_diameters, "m", "class diameters"});
  const std::vector<std::pair<std::string, std::string>> accounting_attributes = {
      {"energy_definition", std::string(breakage::to_string(s.breakage.energy.definition))},
      {"energy_partition", std::string(breakage::to_string(s.breakage.energy.partition))}};
  const auto spectrum_arrays = [&](const std::string& name, const SpectrumTables& t, const std::vector<double>& edges,
                                   const std::string& units, const std::string& what, bool energy) {
    const std::size_t bins = edges.size() - 1;
    const std::string of = "stressings of a particle per impact by class and log bin of " + what;
    const auto attributes = energy ? accounting_attributes : decltype(accounting_attributes){};
    res.arrays.push_back({name + "_mean", {nb, nc, bins}, t.mean, "1",
                          of + ", mean over packings, [bed][class][bin] (NaN: class not in the bed)", attributes});
    res.arrays.push_back({name + "_se", {nb, nc, bins}, t.se, "1",
                          "standard error over packings of " + name + "_mean, [bed][class][bin] (NaN: one packing)", attributes});
    res.arrays.push_back({name + "_edges", {bins + 1}, edges, units, "log-spaced bin edges of " + name + "_mean"});
    res.arrays.push_back({name + "_outside_mean", {nb, nc, 2}, t.outside_mean, "1",
                          "the same stressings outside the bins: [bed][class][below the first edge, at or above the last]",
                          attributes});
    res.arrays.push_back({name + "_outside_se", {nb, nc, 2}, t.outside_se, "1",
                          "standard error over packings of " + name + "_outside_mean", attributes});
  };
  spectrum_arrays("study/spectra/impact_energy", energy_tables, BedAnalysis::impact_energy_edges(), "J/kg",
                  "its mass-specific impact energy " + energy_quantity, true);
  spectrum_arrays("study/spectra/normal_force", force_tables, BedAnalysis::normal_force_edges(), "N",
                  "the contact's maximum normal force", false);
  return res;
}

}  // namespace millkin::study
