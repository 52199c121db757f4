// The "pbm" process end to end on the committed examples: summary, arrays and the readable table.
#include <cmath>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "pbm/fit_report_json.hpp"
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
