// The study's bound on the fitted F in the PBM comparison (issue 10 §5): its default is the range of F the DEM
// measured, and the bounded run is checked against two exact references: the bound [1, 1] makes it LTINV, a
// bound wider than any F it meets leaves it the unbounded run.
#include <cmath>
#include <cstdio>
#include <limits>
#include <tuple>

#include <gtest/gtest.h>

#include "common/validation.hpp"
#include "pbm/spec.hpp"
#include "study/pbm_comparison.hpp"
#include "study/study_spec.hpp"
#include "study_spec_example.hpp"

namespace millkin::study {
namespace {

BedResult bed_with_F(std::vector<double> F, int particles = 100) {
  BedResult r(F.size());
  r.F.resize(F.size());
  for (std::size_t i = 0; i < F.size(); ++i) r.F[i].mean = F[i];
  r.fewest_particles.assign(F.size(), particles);
  return r;
}

TEST(PbmBounds, DefaultIsTheRangeOfTheMeasuredFOverEveryBedAndClass) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::vector<BedResult> beds = {bed_with_F({1.0, nan, nan}), bed_with_F({0.04, nan, 2.5}),
                                       bed_with_F({0.7, 1.3, 6.9})};
  const auto range = observed_F_range(beds);
  ASSERT_TRUE(range.has_value());
  EXPECT_EQ(range->lo, 0.04);
  EXPECT_EQ(range->hi, 6.9);
  // Widened to hold F = 1 when no bed measured it; no F at all gives no bound.
  const auto above = observed_F_range({bed_with_F({1.5, 2.0})});
  EXPECT_EQ(above->lo, 1.0);
  EXPECT_EQ(above->hi, 2.0);
  EXPECT_FALSE(observed_F_range({bed_with_F({nan, nan})}).has_value());
  // An F from a handful of particles (3 coarse particles that never broke: F = 0) does not set the range.
  auto few = bed_with_F({0.0, 9.0});
  few.fewest_particles = {3, 9};
  const auto ignored = observed_F_range({bed_with_F({0.5, 2.0}), few});
  EXPECT_EQ(ignored->lo, 0.5);
  EXPECT_EQ(ignored->hi, 2.0);

  EXPECT_EQ(comparison_bounds(PbmBounds{}, beds)->hi, 6.9);  // dem_range by default
  EXPECT_FALSE(comparison_bounds(PbmBounds{PbmBounds::Source::None, {}}, beds).has_value());
  EXPECT_EQ(comparison_bounds(PbmBounds{PbmBounds::Source::Given, {0.5, 3.0}}, beds)->lo, 0.5);
}

pbm::PbmSpec small_pbm() {
  return pbm::parse_pbm_spec(nlohmann::json::parse(R"({
    "grid": {"top_size": 0.0056, "ratio": 1.4142135623730951, "classes": 10},
    "breakage_rate": {"form": "austin", "A": 0.5, "alpha": 1.0},
    "breakage_distribution": {"form": "austin", "phi": 0.6, "gamma": 1.0, "beta": 3.5},
    "m0": [1, 0, 0, 0, 0, 0, 0, 0, 0, 0],
    "times": [0, 1, 5, 10, 40],
    "solver": {"rtol": 1e-10, "atol": 1e-14}
  })"));
}

TEST(PbmBounds, BoundedRunIsLtinvAtOneOneAndTheUnboundedRunWhenWide) {
  const pbm::PbmSpec spec = small_pbm();
  const FittedForm model{EffectivenessForm::PowerLaw, 1.5, 1.0, 0.0};
  const auto unit = compare_with_ltinv(spec, model, JobContext(), pbm::EffectivenessBounds{1.0, 1.0},
                                       PbmBounds::Source::Given);
  EXPECT_LE((unit.bounded.m - unit.ltinv.m).cwiseAbs().maxCoeff(), 1e-14);  // both exact: F == 1
  EXPECT_GT((unit.nonlinear.m - unit.ltinv.m).cwiseAbs().maxCoeff(), 1e-2);  // the form does matter here
  const auto wide = compare_with_ltinv(spec, model, JobContext(), pbm::EffectivenessBounds{1e-9, 1e6},
                                       PbmBounds::Source::Given);
  EXPECT_EQ(wide.bounded.bound_active_share, 0.0);
  EXPECT_LE((wide.bounded.m - wide.nonlinear.m).cwiseAbs().maxCoeff(), 1e-12);
  const auto none = compare_with_ltinv(spec, model, JobContext());
  EXPECT_FALSE(none.bounds.has_value());
  EXPECT_EQ(bounded_json(none)["source"], "none");
}

TEST(PbmBounds, SummaryAndReportGiveTheSizesWithAndWithoutTheBoundAndItsShare) {
  const pbm::PbmSpec spec = small_pbm();
  const FittedForm model{EffectivenessForm::PowerLaw, 1.5, 1.0, 0.0};
  const auto c = compare_with_ltinv(spec, model, JobContext(), pbm::EffectivenessBounds{0.9, 1.1},
                                    PbmBounds::Source::DemRange);
  const nlohmann::json b = bounded_json(c);
  EXPECT_EQ(b["source"], "dem_range");
  EXPECT_EQ(b["bounds"], nlohmann::json::array({0.9, 1.1}));
  ASSERT_EQ(b["x50"].size(), spec.times.size());
  ASSERT_EQ(b["active_classes"].size(), spec.times.size());
  ASSERT_EQ(b["active_share_by_time"].size(), spec.times.size());
  EXPECT_EQ(b["active_share_by_time"][0], 0.0);  // t = 0: only the feed holds mass, a mono bed with F = 1
  const double share = b["active_share"].get<double>();
  EXPECT_GT(share, 0.0);
  EXPECT_LT(share, 1.0);
  // The bound limits the form's effect: at t = 1 the bounded x50 lies between LTINV's and the unbounded one's.
  const double lt = c.ltinv_measures.x50[1], nl = c.nonlinear_measures.x50[1], bd = c.bounded_measures.x50[1];
  EXPECT_LT(std::min(lt, nl), bd);
  EXPECT_GT(std::max(lt, nl), bd);

  nlohmann::json pbm = {{"form", "power_law"}, {"times", spec.times}, {"bounded", b}};
  for (const char* run : {"ltinv", "nonlinear"}) {
    const PsdMeasures& m = std::string(run) == "ltinv" ? c.ltinv_measures : c.nonlinear_measures;
    pbm[run] = {{"x10", m.x10}, {"x50", m.x50}, {"x90", m.x90}};
  }
  const std::string report = pbm_comparison_report(pbm);
  EXPECT_NE(report.find("F clipped to [0.9, 1.1] (the range of F the DEM measured)"), std::string::npos) << report;
  EXPECT_NE(report.find("x10 LTINV"), std::string::npos) << report;
  EXPECT_NE(report.find("x90 bounded"), std::string::npos) << report;
  char share_text[64];
  std::snprintf(share_text, sizeof share_text, "%.1f %% of those (class, output time) points", 100.0 * share);
  EXPECT_NE(report.find(share_text), std::string::npos) << report;
  pbm["bounded"] = bounded_json(compare_with_ltinv(spec, model, JobContext()));
  EXPECT_NE(pbm_comparison_report(pbm).find("no bound on F"), std::string::npos);
}

// The spec may set the bound (/pbm/effectiveness/bounds) but nothing else of the effectiveness.
TEST(PbmBounds, TheStudySpecSetsOrSwitchesOffTheBoundAndNamesBadValues) {
  auto spec = testing::small_study();
  spec["pbm"] = nlohmann::json::parse(R"({
    "grid": {"top_size": 0.0056, "ratio": 1.4142135623730951, "classes": 10},
    "breakage_rate": {"form": "austin", "A": 0.5, "alpha": 1.0},
    "breakage_distribution": {"form": "austin", "phi": 0.6, "gamma": 1.0, "beta": 3.5},
    "m0": [1, 0, 0, 0, 0, 0, 0, 0, 0, 0], "times": [0, 1]})");
  EXPECT_EQ(parse_study_spec(spec).pbm_bounds.source, PbmBounds::Source::DemRange);
  spec["pbm"]["effectiveness"] = {{"bounds", "none"}};
  EXPECT_EQ(parse_study_spec(spec).pbm_bounds.source, PbmBounds::Source::None);
  spec["pbm"]["effectiveness"] = {{"bounds", "dem_range"}};
  EXPECT_EQ(parse_study_spec(spec).pbm_bounds.source, PbmBounds::Source::DemRange);
  spec["pbm"]["effectiveness"] = {{"bounds", {0.5, 2.0}}};
  const StudySpec given = parse_study_spec(spec);
  EXPECT_EQ(given.pbm_bounds.source, PbmBounds::Source::Given);
  EXPECT_EQ(given.pbm_bounds.given.lo, 0.5);
  EXPECT_EQ(given.pbm_bounds.given.hi, 2.0);

  const std::vector<std::tuple<nlohmann::json, std::string, std::string>> bad = {
      {{{"bounds", {0.0, 2.0}}}, "/pbm/effectiveness/bounds/0", "(0, 1]"},
      {{{"bounds", {0.5, 0.5}}}, "/pbm/effectiveness/bounds/1", "[1, 1000000]"},
      {{{"bounds", "measured"}}, "/pbm/effectiveness/bounds", "dem_range"},
      {{{"form", "power_law"}, {"bounds", "none"}}, "/pbm/effectiveness/form", "set by the study"}};
  for (const auto& [effectiveness, pointer, limit] : bad) {
    spec["pbm"]["effectiveness"] = effectiveness;
    std::string reason;
    try {
      parse_study_spec(spec);
    } catch (const ValidationError& e) {
      for (const auto& f : e.errors())
        if (f.pointer == pointer) reason = f.reason;
    }
    EXPECT_NE(reason.find(limit), std::string::npos) << effectiveness.dump() << " at " << pointer << ": " << reason;
  }
}

}  // namespace
}  // namespace millkin::study
