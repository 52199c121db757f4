#include "study/study_runner.hpp"

#include <gtest/gtest.h>

#include "common/validation.hpp"

#include "mock_dem.hpp"
#include "study/local_impact_executor.hpp"
#include "study/study_process.hpp"
#include "study_spec_example.hpp"

namespace millkin::study {
namespace {

nlohmann::json with_pbm() {
  auto j = testing::small_study();
  j["beds"]["polydisperse"] = {{{"name", "from-pbm"}, {"from_pbm_time", 2.0}}};
  j["pbm"] = nlohmann::json::parse(R"({
    "grid": {"top_size": 0.0056, "ratio": 1.4142135623730951, "classes": 10},
    "breakage_rate": {"form": "austin", "A": 0.5, "alpha": 1.0},
    "breakage_distribution": {"form": "austin", "phi": 0.6, "gamma": 1.0, "beta": 3.5},
    "m0": [1, 0, 0, 0, 0, 0, 0, 0, 0, 0],
    "times": [0, 1, 5, 10]
  })");
  return j;
}

// The whole chain on the mock DEM: sweep, fit, prediction, PBM against LTINV, summary, arrays, report.
TEST(StudyRunner, RunsTheWholeChainOnAMockDem) {
  LocalImpactExecutor exec([](const nlohmann::json& scene, const JobContext&) { return testing::mock_impact(scene); });
  const auto outcome = run_study(parse_study_spec(with_pbm()), exec, JobContext());
  ASSERT_TRUE(outcome.fit.has_value()) << outcome.fit_note;
  EXPECT_EQ(outcome.chosen_fit().prediction.points.size(), 6u);  // ternary 3 classes + PBM-derived bed 3 classes
  ASSERT_TRUE(outcome.pbm.has_value());
  // The PBM-derived bed took its composition from the LTINV PSD at t = 2: all three classes, summing to 1.
  const auto& poly = outcome.spec.beds.back();
  EXPECT_EQ(poly.name, "from-pbm");
  double sum = 0.0;
  for (double f : poly.mass_fractions) {
    sum += f;
    EXPECT_GT(f, 0.0);
  }
  EXPECT_NEAR(sum, 1.0, 1e-12);

  const ProcessResult res = study_result(outcome);
  EXPECT_EQ(res.summary["beds"].size(), outcome.spec.beds.size());
  EXPECT_TRUE(res.summary["fit"].contains("kappa"));
  EXPECT_EQ(res.summary["pbm"]["times"].size(), 4u);
  for (const auto& a : res.arrays) {
    std::size_t n = 1;
    for (auto d : a.shape) n *= d;
    EXPECT_EQ(n, a.values.size()) << a.name;
  }
  // Each bed's per-packing k: one row per packing, in label order, whose mean is the bed's k (the packing is
  // the unit of the mean), null where the bed's k is null.
  for (const auto& b : res.summary["beds"]) {
    const auto& rows = b["k_per_packing"];
    ASSERT_EQ(rows.size(), b["packings"].get<std::size_t>()) << b["name"];
    std::size_t impacts = 0;
    for (std::size_t p = 0; p < rows.size(); ++p) {
      EXPECT_EQ(rows[p]["packing"].get<std::size_t>(), p) << b["name"];
      impacts += rows[p]["impacts"].get<std::size_t>();
    }
    EXPECT_EQ(impacts, b["impacts"].get<std::size_t>()) << b["name"];
    for (std::size_t i = 0; i < b["k"].size(); ++i) {
      if (b["k"][i].is_null()) {
        for (const auto& row : rows) EXPECT_TRUE(row["k"][i].is_null()) << b["name"];
        continue;
      }
      double sum = 0.0;
      for (const auto& row : rows) sum += row["k"][i].get<double>();
      EXPECT_NEAR(sum / static_cast<double>(rows.size()), b["k"][i]["mean"].get<double>(),
                  1e-12 * std::abs(b["k"][i]["mean"].get<double>()))
          << b["name"] << " class " << i;
    }
  }
  const std::string report = text_report(res);
  EXPECT_NE(report.find("κ = "), std::string::npos) << report;
  // How the beds were settled is part of the settings (the small study is draft: unsoftened, 2 mm/s, t_c/50).
  EXPECT_EQ(res.summary["settings"]["settle"],
            nlohmann::json({{"stiffness_scale", 1.0}, {"rest_speed", 2e-3}, {"contact_fraction_scale", 1.0}}));
  EXPECT_NE(report.find("beds settled at E, to an rms speed of 2 mm/s, steps at 1 × the contact fraction\n"),
            std::string::npos)
      << report;
  ProcessResult standard = res;
  standard.summary["settings"]["settle"] = {{"stiffness_scale", 0.1}, {"rest_speed", 5e-3}, {"contact_fraction_scale", 2.5}};
  EXPECT_NE(text_report(standard).find("beds settled at E × 0.1 then relaxed at E, to an rms speed of 5 mm/s, steps at 2.5 × "
                                       "the contact fraction\n"),
            std::string::npos)
      << text_report(standard);
  // Classes with a handful of particles are pointed out under the table, and only those.
  ProcessResult trace = res;
  for (auto& b : trace.summary["beds"])
    for (auto& n : b["fewest_particles"]) n = n.get<int>() > 0 ? 100 : 0;
  EXPECT_EQ(text_report(trace).find("fewer than 10 particles"), std::string::npos) << text_report(trace);
  trace.summary["beds"].back()["fewest_particles"][0] = 3;
  EXPECT_NE(text_report(trace).find("fewer than 10 particles in some packing (read with care), fewest per packing:\n"
                                    "  from-pbm class 0: 3\n\n"),
            std::string::npos)
      << text_report(trace);
  EXPECT_NE(report.find("binary-0-2-fines-0.5"), std::string::npos);
  EXPECT_NE(report.find("x50 LTINV"), std::string::npos);
  // The PBM ran bounded by default, to the range of the F the sweep measured (every bed, every class).
  const auto& bounded = res.summary["pbm"]["bounded"];
  EXPECT_EQ(bounded["source"], "dem_range");
  double lo = 1.0, hi = 1.0;
  for (const auto& b : res.summary["beds"])
    for (std::size_t i = 0; i < b["F"].size(); ++i) {
      const auto& F = b["F"][i];
      if (F.is_null() || b["fewest_particles"][i].get<int>() < kFewParticles) continue;  // too few to set the range
      lo = std::min(lo, F["mean"].get<double>()), hi = std::max(hi, F["mean"].get<double>());
    }
  EXPECT_EQ(bounded["bounds"], nlohmann::json::array({lo, hi}));
  EXPECT_EQ(bounded["x90"].size(), res.summary["pbm"]["times"].size());
  EXPECT_NE(report.find("x90 bounded"), std::string::npos) << report;
}

// fit.form = auto: all three forms fitted and reported, the lower AIC chosen, the PBM run with each.
TEST(StudyRunner, AutoFitReportsEveryFormAndRunsThePbmWithEach) {
  LocalImpactExecutor exec([](const nlohmann::json& scene, const JobContext&) { return testing::mock_impact(scene); });
  auto j = with_pbm();
  j["fit"] = {{"form", "auto"}};
  const auto outcome = run_study(parse_study_spec(j), exec, JobContext());
  ASSERT_TRUE(outcome.fit.has_value()) << outcome.fit_note;
  ASSERT_EQ(outcome.fit->fits.size(), 3u);
  ASSERT_EQ(outcome.pbm_by_form.size(), 3u);
  ASSERT_EQ(outcome.F_range_by_form.size(), 3u);
  for (const auto& f : outcome.fit->fits) EXPECT_LE(outcome.chosen_fit().aicc, f.aicc);
  EXPECT_EQ(outcome.pbm->model.form, outcome.chosen_fit().model.form);
  const auto summary = study_result(outcome).summary;
  ASSERT_EQ(summary["fit"]["forms"].size(), 3u);
  EXPECT_EQ(summary["fit"]["forms"][2]["form"], "split_power_law");
  EXPECT_TRUE(summary["fit"]["forms"][2]["parameters"].contains("omega_d"));
  EXPECT_EQ(summary["fit"]["selected_by"], "lowest AICc");
  EXPECT_EQ(summary["fit"]["weighting"], "covariance");
  EXPECT_EQ(summary["fit"]["residual_scale"], "ln_F");
  auto unweighted = j;
  unweighted["fit"]["weighted"] = false;
  EXPECT_EQ(study_result(run_study(parse_study_spec(unweighted), exec, JobContext())).summary["fit"]["weighting"], "unweighted");
  for (const auto& f : summary["fit"]["forms"]) {
    EXPECT_TRUE(f["parameters"]["kappa"].contains("at_bound")) << f;
    EXPECT_EQ(f["pbm_nonlinear"]["x50"].size(), summary["pbm"]["times"].size());
    EXPECT_LE(f["pbm_nonlinear"]["F_min"].get<double>(), f["pbm_nonlinear"]["F_max"].get<double>());
  }
}

TEST(StudyProcess, ValidateRefusesPbmEffectivenessSetByTheUser) {
  auto j = with_pbm();
  j["pbm"]["effectiveness"] = {{"form", "none"}};
  j["pbm"]["times"] = {1.0, 0.5};
  try {
    validate_spec(j);
    FAIL() << "expected a ValidationError";
  } catch (const ValidationError& e) {
    bool named = false;
    for (const auto& f : e.errors()) named = named || f.pointer == "/pbm/effectiveness/form";
    EXPECT_TRUE(named);
  }
  j["pbm"].erase("effectiveness");
  try {
    validate_spec(j);
    FAIL() << "expected a ValidationError";
  } catch (const ValidationError& e) {
    ASSERT_FALSE(e.errors().empty());
    EXPECT_EQ(e.errors()[0].pointer.rfind("/pbm/times", 0), 0u) << e.errors()[0].pointer;  // prefixed by /pbm
  }
}

// A result stored by the server before issue 10 (energy a plain string; no packings, impacts, ln F or energy
// balance per bed) must still print: GET /jobs/{id}/results?f=text serves old jobs too.
TEST(StudyRunner, ReportsAResultStoredBeforeTheEnergyAccountingChanged) {
  LocalImpactExecutor exec([](const nlohmann::json& scene, const JobContext&) { return testing::mock_impact(scene); });
  auto summary = study_result(run_study(parse_study_spec(testing::small_study()), exec, JobContext())).summary;
  summary["settings"]["energy"] = "normal_kinetic";
  summary["settings"].erase("impacts_per_packing");
  summary["settings"].erase("settle");
  for (auto& b : summary["beds"])
    for (const char* gone : {"impacts", "packings", "ln_F", "energy_balance"}) b.erase(gone);
  std::string report;
  ASSERT_NO_THROW(report = text_report(ProcessResult{summary, {}}));
  EXPECT_NE(report.find("normal_kinetic"), std::string::npos) << report;
  EXPECT_NE(report.find("binary-0-2-fines-0.5"), std::string::npos) << report;
}

}  // namespace
}  // namespace millkin::study
