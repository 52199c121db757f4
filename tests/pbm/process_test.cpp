// The "pbm" process end to end on the committed examples: summary, arrays and the readable table.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <utility>

#include <gtest/gtest.h>

#include "pbm/effectiveness_factor.hpp"
#include "pbm/fit_report_json.hpp"
#include "pbm/grid.hpp"
#include "pbm/pbm_process.hpp"

namespace millkin::pbm {
namespace {

nlohmann::json example(const std::string& name) {
  std::ifstream in(std::filesystem::path(MILLKIN_SOURCE_DIR) / "examples" / name);
  return nlohmann::json::parse(in);
}

TEST(PbmProcess, NonLinearExampleRunsOnCvodeAndPrintsATable) {
  const auto spec = example("pbm-nonlinear.json");
  validate_spec(spec);
  const ProcessResult r = run_process(spec, {});
  EXPECT_EQ(r.summary["solver"]["method"], "cvode-bdf");
  EXPECT_LE(r.summary["mass_balance_error"].get<double>(), 1e-10);
  const std::string table = text_report(r);
  EXPECT_NE(table.find("x50"), std::string::npos);
  EXPECT_NE(table.find("Final PSD"), std::string::npos);
  for (const auto& a : r.arrays) {
    std::size_t count = 1;
    for (auto d : a.shape) count *= d;
    EXPECT_EQ(count, a.values.size()) << a.name;
  }
}

TEST(PbmProcess, BoundedExampleReportsWhereTheBoundWasActive) {
  auto spec = example("pbm-nonlinear.json");
  spec["effectiveness"]["bounds"] = nlohmann::json::array({0.8, 1.2});
  const ProcessResult r = run_process(spec, {});
  const auto& b = r.summary["bounds"];
  EXPECT_EQ(b["lo"], 0.8);
  EXPECT_EQ(b["hi"], 1.2);
  ASSERT_EQ(b["active_classes"].size(), r.summary["times"].size());
  EXPECT_TRUE(b["active_classes"][0].empty() || b["active_classes"][0][0] != 0);  // t = 0: the feed's F is 1
  const double share = b["active_share"].get<double>();
  EXPECT_GT(share, 0.0);
  EXPECT_LT(share, 1.0);
  for (const auto& F : r.summary["final"]["F"]) {
    EXPECT_GE(F.get<double>(), 0.8);
    EXPECT_LE(F.get<double>(), 1.2);
  }
  EXPECT_NE(text_report(r).find("F bounded to [0.8, 1.2]"), std::string::npos);
  bool has_mask = false;
  for (const auto& a : r.arrays) has_mask = has_mask || a.name == "pbm/bound_active";
  EXPECT_TRUE(has_mask);
  EXPECT_FALSE(run_process(example("pbm-nonlinear.json"), {}).summary.contains("bounds"));
}

TEST(PbmProcess, LinearExampleTakesTheExactPath) {
  const ProcessResult r = run_process(example("pbm-linear.json"), {});
  EXPECT_EQ(r.summary["solver"]["method"], "exact-reid");
  EXPECT_EQ(r.summary["solver"]["steps"], 0);
}

TEST(PbmProcess, FitExampleReportsParametersWithErrors) {
  const ProcessResult r = run_process(example("pbm-fit.json"), {});
  ASSERT_TRUE(r.summary.contains("fit"));
  EXPECT_TRUE(r.summary["fit"]["converged"].get<bool>());
  EXPECT_GT(r.summary["fit"]["r_squared"].get<double>(), 0.99);
  EXPECT_NE(text_report(r).find("+-"), std::string::npos);
  // The study's shape (pbm/fit_report_json.hpp): parameters keyed by name, each {value, se, free, at_bound}.
  const auto& parameters = r.summary["fit"]["parameters"];
  ASSERT_TRUE(parameters.is_object()) << parameters;
  ASSERT_FALSE(parameters.empty());
  for (const auto& [name, p] : parameters.items()) {
    EXPECT_TRUE(p.at("value").is_number()) << name;
    EXPECT_TRUE(p.at("se").is_number() || p.at("se").is_null()) << name;
    EXPECT_TRUE(p.at("free").is_boolean()) << name;
    EXPECT_TRUE(p.at("at_bound").is_boolean()) << name;
    if (p.at("free").get<bool>()) {
      EXPECT_NE(text_report(r).find("  " + name + " "), std::string::npos) << name;
    }
  }
  // No parameter of the example ends on a bound; one that did would say so in the table.
  EXPECT_EQ(text_report(r).find("(at bound)"), std::string::npos);
  ProcessResult bounded = r;
  bounded.summary["fit"]["parameters"]["alpha"]["at_bound"] = true;
  EXPECT_NE(text_report(bounded).find("(at bound)"), std::string::npos);
}

// A pbm job's effectiveness fit on either residual scale: observations drawn from a known power law with
// errors of 5 % of F (stated as such in F, and as 0.05 in ln F) give kappa and omega back on both, and the
// summary names the scale.
TEST(PbmProcess, EffectivenessFitRecoversAPowerLawOnEitherResidualScale) {
  nlohmann::json spec = nlohmann::json::parse(R"({"grid": {"upper_sizes": [0.004, 0.002, 0.001, 0.0005]},
    "breakage_rate": {"form": "table", "S": [1.0, 0.5, 0.2]},
    "breakage_distribution": {"form": "matrix", "b": [[0, 0, 0, 0], [0.5, 0, 0, 0], [0.3, 0.6, 0, 0], [0.2, 0.4, 1.0, 0]]},
    "effectiveness": {"form": "power_law", "kappa": 0.5, "omega": 1.0}, "m0": [1, 0, 0, 0], "times": [0, 1]})");
  const SizeGrid grid = SizeGrid::from_upper_sizes({4e-3, 2e-3, 1e-3, 5e-4});
  const PowerLawEffectiveness truth(grid.representative_sizes(), 0.8, 1.2);
  std::mt19937_64 rng(17);
  std::normal_distribution<double> gauss(0.0, 0.05);
  nlohmann::json in_F = nlohmann::json::array(), in_ln_F = nlohmann::json::array();
  for (const auto& m : {std::vector<double>{0.5, 0.5, 0, 0}, {0.5, 0, 0.5, 0}, {0.2, 0, 0.8, 0}, {0.8, 0, 0.2, 0},
                        {0.3, 0.3, 0.4, 0}, {0, 0.6, 0.4, 0}, {0, 0.3, 0.7, 0}})
    for (std::size_t i = 0; i < 3; ++i) {
      if (m[i] == 0.0) continue;
      Eigen::VectorXd F;
      truth.evaluate(Eigen::Map<const Eigen::VectorXd>(m.data(), 4), F);
      const double observed = F[static_cast<Eigen::Index>(i)] * (1.0 + gauss(rng));
      in_F.push_back({{"m", m}, {"class", i}, {"F", observed}, {"sigma", 0.05 * F[static_cast<Eigen::Index>(i)]}});
      in_ln_F.push_back({{"m", m}, {"class", i}, {"F", observed}, {"sigma", 0.05}});
    }
  for (const auto& [scale, observations] : {std::pair{"F", in_F}, std::pair{"ln_F", in_ln_F}}) {
    SCOPED_TRACE(scale);
    spec["fit"] = {{"kind", "effectiveness"}, {"residual_scale", scale}, {"observations", observations}};
    const ProcessResult r = run_process(spec, {});
    ASSERT_TRUE(r.summary.contains("fit")) << r.summary.dump();
    EXPECT_EQ(r.summary["fit"]["residual_scale"], scale);
    EXPECT_EQ(text_report(r).find("residuals in ln F") != std::string::npos, std::string(scale) == "ln_F");
    EXPECT_TRUE(r.summary["fit"]["converged"].get<bool>());
    for (const auto& [name, value] : {std::pair{"kappa", 0.8}, std::pair{"omega", 1.2}}) {
      const auto& p = r.summary["fit"]["parameters"][name];
      EXPECT_NEAR(p["value"].get<double>(), value, 3.0 * p["se"].get<double>()) << name << " " << p.dump();
      EXPECT_LT(p["se"].get<double>(), 0.5 * value) << name;
    }
  }
}

TEST(PbmProcess, ReportJsonWritesAnInfiniteStandardErrorAsNull) {
  FitReport report;
  report.parameters = {{"kappa", 0.5, 0.01, true, false}, {"omega", 3.0, INFINITY, true, true}, {"A", 2.0, 0.0, false, false}};
  report.residual_count = 6;
  const nlohmann::json j = fit_report_json(report);
  EXPECT_EQ(j["parameters"]["kappa"]["se"], 0.01);
  EXPECT_TRUE(j["parameters"]["omega"]["se"].is_null());
  EXPECT_TRUE(j["parameters"]["omega"]["at_bound"].get<bool>());
  EXPECT_FALSE(j["parameters"]["A"]["free"].get<bool>());
  EXPECT_EQ(j["residuals"], 6);
}

}  // namespace
}  // namespace millkin::pbm
