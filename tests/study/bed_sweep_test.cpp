#include "study/bed_sweep.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>

#include <gtest/gtest.h>

#include "mock_dem.hpp"
#include "study/dem_scene.hpp"
#include "study/local_impact_executor.hpp"
#include "study_spec_example.hpp"

namespace millkin::study {
namespace {

struct Sweep {
  StudySpec spec;
  std::vector<BedResult> results;
};

Sweep sweep(std::size_t workers, double target = 0.05) {
  auto j = testing::small_study();
  j["replicates"]["target_se_relative"] = target;
  Sweep s{parse_study_spec(j), {}};
  LocalImpactExecutor exec([](const nlohmann::json& scene, const JobContext&) { return testing::mock_impact(scene); }, workers);
  const SceneBuilder scene = [&](std::size_t b, std::size_t r) { return dem_scene_for(s.spec, s.spec.beds[b], b, r); };
  s.results = run_bed_sweep(s.spec, scene, exec, JobContext());
  return s;
}

TEST(BedSweep, MonoBedsHaveFOneAndEveryBedMeetsTheTargetOrTheCap) {
  const Sweep s = sweep(1);
  for (std::size_t b = 0; b < s.spec.beds.size(); ++b) {
    const auto& bed = s.spec.beds[b];
    const auto& res = s.results[b];
    if (bed.family == BedFamily::Mono) {
      const auto i = present_classes(bed).front();
      EXPECT_EQ(res.F[i].mean, 1.0);
      EXPECT_EQ(res.F[i].se, 0.0);
      const auto k = res.k.per_class()[i].estimate();
      if (res.stop == breakage::StopReason::TargetReached) {
        EXPECT_LE(k.se, 0.05 / std::sqrt(2.0) * k.mean + 1e-15);
      }
      continue;
    }
    EXPECT_GE(res.replicates(), s.spec.replicates.min_replicates);
    EXPECT_GE(res.packings(), breakage::StoppingRule::kMinPackings);
    EXPECT_EQ(res.replicates() % s.spec.dem.fidelity.impacts_per_packing, 0u) << "whole packings";
    ASSERT_NE(res.stop, breakage::StopReason::NotYet);
    for (int i : present_classes(bed)) {
      ASSERT_TRUE(std::isfinite(res.F[i].mean)) << bed.name << " class " << i;
      if (res.stop == breakage::StopReason::TargetReached) {
        EXPECT_LE(res.F[i].se, 0.05 * res.F[i].mean) << bed.name;
      } else {
        EXPECT_EQ(res.replicates(), s.spec.replicates.max_replicates);
      }
    }
  }
  // The mock cushions coarse particles: F_coarse < 1 in a half-fines bed, and the fines accelerate.
  const auto& half = s.results[4];
  ASSERT_EQ(s.spec.beds[4].fines_fraction, 0.5);
  EXPECT_LT(half.F[0].mean + 3 * half.F[0].se, 1.0);
  EXPECT_GT(half.F[2].mean - 3 * half.F[2].se, 1.0);
}

TEST(BedSweep, AClassWithoutAParticleHasNoFNotAZeroF) {
  // A PSD taken from a PBM result can give a class a mass fraction too small for one particle.
  auto j = testing::small_study();
  j["beds"]["ternary"] = {{{"name", "trace"}, {"mass_fractions", {1e-4, 0.4999, 0.5}}}};
  const StudySpec spec = parse_study_spec(j);
  LocalImpactExecutor exec([](const nlohmann::json& scene, const JobContext&) { return testing::mock_impact(scene); }, 1);
  const SceneBuilder scene = [&](std::size_t b, std::size_t r) { return dem_scene_for(spec, spec.beds[b], b, r); };
  const auto results = run_bed_sweep(spec, scene, exec, JobContext());
  const auto trace = std::find_if(spec.beds.begin(), spec.beds.end(), [](const BedSpec& b) { return b.name == "trace"; });
  ASSERT_NE(trace, spec.beds.end());
  const BedResult& r = results[std::size_t(trace - spec.beds.begin())];
  EXPECT_EQ(r.fewest_particles[0], 0);
  EXPECT_TRUE(std::isnan(r.F[0].mean));
  EXPECT_GT(r.fewest_particles[1], 0);
  EXPECT_TRUE(std::isfinite(r.F[1].mean));
  EXPECT_TRUE(std::isfinite(r.F[2].mean));
}

TEST(BedSweep, TighterTargetNeedsMoreReplicates) {
  const Sweep loose = sweep(1, 0.2), tight = sweep(1, 0.03);
  std::size_t n_loose = 0, n_tight = 0;
  for (const auto& r : loose.results) n_loose += r.replicates();
  for (const auto& r : tight.results) n_tight += r.replicates();
  EXPECT_GT(n_tight, 2 * n_loose);
}

// Reports a fixed batch width whatever its thread count, so the sweep submits the same tasks.
class FixedWidth final : public ImpactExecutor {
 public:
  explicit FixedWidth(std::size_t threads)
      : inner_([](const nlohmann::json& scene, const JobContext&) { return testing::mock_impact(scene); }, threads) {}
  void run_each(const std::vector<ImpactTask>& t, const RecordSink& take, const JobContext& c) override {
    inner_.run_each(t, take, c);
  }
  std::size_t parallelism() const override { return 4; }

 private:
  LocalImpactExecutor inner_;
};

TEST(BedSweep, ResultsAreBitIdenticalWhateverTheThreadCount) {
  const StudySpec spec = parse_study_spec(testing::small_study());
  const SceneBuilder scene = [&](std::size_t b, std::size_t r) { return dem_scene_for(spec, spec.beds[b], b, r); };
  FixedWidth one(1), three(3);
  const auto a = run_bed_sweep(spec, scene, one, JobContext());
  const auto b = run_bed_sweep(spec, scene, three, JobContext());
  for (std::size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(a[k].replicates(), b[k].replicates());
    for (std::size_t i = 0; i < 3; ++i) {
      EXPECT_EQ(a[k].k.per_class()[i].mean(), b[k].k.per_class()[i].mean());
      EXPECT_EQ(a[k].k.per_class()[i].variance(), b[k].k.per_class()[i].variance());
    }
  }
}

TEST(DemScene, HoldsOnlyPresentClassesAndDistinctSeeds) {
  const StudySpec spec = parse_study_spec(testing::small_study());
  const auto& binary = spec.beds[3];
  const auto scene = dem_scene_for(spec, binary, 3, 0);
  ASSERT_EQ(scene.at("classes").size(), 2u);
  EXPECT_EQ(scene["classes"][1]["diameter"], 0.001);
  EXPECT_DOUBLE_EQ(scene["materials"]["particle"]["youngs_modulus"].get<double>(), 6.3e10 * 1e-4);  // draft softening
  // Draft settles unsoftened, until the rms speed is below 2 mm/s; the spec's overrides reach the scene's bed.
  EXPECT_EQ(scene["bed"]["settle"],
            nlohmann::json({{"stiffness_scale", 1.0}, {"rest_speed", 2e-3}, {"contact_fraction_scale", 1.0}}));
  nlohmann::json overridden = testing::small_study();
  overridden["dem"]["settle_stiffness_scale"] = 0.3, overridden["dem"]["settle_rest_speed"] = 5e-3;
  overridden["dem"]["settle_contact_fraction_scale"] = 1.5;
  const StudySpec o = parse_study_spec(overridden);
  EXPECT_EQ(dem_scene_for(o, o.beds[3], 3, 0)["bed"]["settle"],
            nlohmann::json({{"stiffness_scale", 0.3}, {"rest_speed", 5e-3}, {"contact_fraction_scale", 1.5}}));
  // Standard settles softened, to 5 mm/s, at 2.5 x the contact fraction (issue 12 §3: F did not move,
  // docs/study.md "What settling costs").
  nlohmann::json standard = testing::small_study();
  standard["dem"]["fidelity"] = "standard";
  const StudySpec st = parse_study_spec(standard);
  EXPECT_EQ(dem_scene_for(st, st.beds[3], 3, 0)["bed"]["settle"],
            nlohmann::json({{"stiffness_scale", 0.1}, {"rest_speed", 5e-3}, {"contact_fraction_scale", 2.5}}));
  // The study's skin reaches the DEM's scene (the real-DEM study tests parse such scenes).
  EXPECT_EQ(scene["neighbor"], nlohmann::json({{"skin", kStudyNeighborSkin}}));
  // Draft: 2 impacts per packing, so replicates 0-1 share a bed and differ in the impact point.
  EXPECT_EQ(scene["bed"]["seed"], dem_scene_for(spec, binary, 3, 1)["bed"]["seed"]);
  EXPECT_NE(scene["ball"]["impact_seed"], dem_scene_for(spec, binary, 3, 1)["ball"]["impact_seed"]);
  EXPECT_NE(scene["bed"]["seed"], dem_scene_for(spec, binary, 3, 2)["bed"]["seed"]);
  EXPECT_NE(scene["bed"]["seed"], dem_scene_for(spec, binary, 4, 0)["bed"]["seed"]);
  dem::ImpactRecord r = testing::mock_impact(scene);
  to_study_classes(r, present_classes(binary), spec);
  EXPECT_EQ(r.class_diameter.size(), 3u);
  // The real (unsoftened) glass and steel, not the draft's E x 1e-4.
  ASSERT_EQ(r.class_compliance.size(), 3u);
  EXPECT_DOUBLE_EQ(r.class_compliance[2], (1.0 - 0.2 * 0.2) / 6.3e10);
  EXPECT_DOUBLE_EQ(r.ball_compliance, (1.0 - 0.3 * 0.3) / 2.1e11);
  EXPECT_EQ(r.particle_class.back(), 2);
  EXPECT_EQ(r.events.front().class_a, 0);
}

// examples/study-paper-standard-binary.json is the first beds of study-paper-standard.json so that its run and
// the whole example's share packings and impacts (the bed and impact caches key on the scene): every bed it
// keeps must get the very scenes, seeds included, that the whole spec gives it.
TEST(DemScene, ThePaperScaleSubsetExampleGivesItsBedsTheWholeExamplesScenes) {
  auto load = [](const char* name) {
    std::ifstream in(std::string(MILLKIN_SOURCE_DIR) + "/examples/" + name);
    return parse_study_spec(nlohmann::json::parse(in));
  };
  const StudySpec whole = load("study-paper-standard.json");
  const StudySpec subset = load("study-paper-standard-binary.json");
  ASSERT_EQ(subset.beds.size(), 11u);  // 3 monos, 7 binary, 1 ternary
  ASSERT_GT(whole.beds.size(), subset.beds.size());
  for (std::size_t b = 0; b < subset.beds.size(); ++b) {
    EXPECT_EQ(subset.beds[b].name, whole.beds[b].name);
    for (std::size_t r : {std::size_t{0}, std::size_t{1}, std::size_t{7}})
      EXPECT_EQ(dem_scene_for(subset, subset.beds[b], b, r), dem_scene_for(whole, whole.beds[b], b, r)) << subset.beds[b].name;
  }
}

}  // namespace
}  // namespace millkin::study
