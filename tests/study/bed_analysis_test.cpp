// A bed's energy spectra and normal-force distributions (method.md §3.4): each particle binned at its
// share of the collision energy (method.md §4.1), counts per impact averaged with the packing as the unit,
// and the study result carrying them in its JSON and its arrays alike.
#include "study/bed_analysis.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "mock_dem.hpp"
#include "study/local_impact_executor.hpp"
#include "study/study_runner.hpp"
#include "study_spec_example.hpp"

namespace millkin::study {
namespace {

using breakage::EnergyAccounting;
using breakage::EnergyDefinition;
using breakage::EnergyPartition;

constexpr double kGlass = (1.0 - 0.2 * 0.2) / 6.3e10;

// n glass spheres of 2 mm in one class; the ball rigid (compliance 0), so a particle takes a ball contact's
// whole energy.
dem::ImpactRecord bed(int n) {
  dem::ImpactRecord r;
  r.class_diameter = {2e-3};
  r.class_compliance = {kGlass};
  for (int k = 0; k < n; ++k) {
    r.particle_diameter.push_back(2e-3);
    r.particle_mass.push_back(2500.0 * M_PI * 8e-9 / 6.0);
    r.particle_class.push_back(0);
  }
  r.ball_mass = 0.03;
  r.ball_impact_speed = 2.0;
  r.simulated_time = 1e-3;
  return r;
}

// A ball contact giving particle p (of a record from bed()) W = w J/kg and a maximum force of 3 N.
dem::ContactEvent ball_hit(const dem::ImpactRecord& r, std::int32_t p, double w) {
  dem::ContactEvent e{};
  e.kind = dem::ContactKind::BallParticle;
  e.a = p;
  e.b = e.class_b = dem::kNotAParticle;
  e.class_a = 0;
  e.m_eff = r.particle_mass[static_cast<std::size_t>(p)];
  e.v_n = std::sqrt(2.0 * w);  // ½ m_p v² / m_p
  e.f_n_max = 3.0;
  return e;
}

// One impact with `hits` ball contacts at 2 J/kg and `resting` contacts at v_n = 0 (below the first bin).
dem::ImpactRecord impact(int hits, int resting) {
  auto r = bed(hits + resting);
  for (int k = 0; k < hits; ++k) r.events.push_back(ball_hit(r, k, 2.0));
  for (int k = 0; k < resting; ++k) r.events.push_back(ball_hit(r, hits + k, 0.0));
  return r;
}

std::size_t bin_of(const std::vector<double>& edges, double w) {
  for (std::size_t k = 0; k + 1 < edges.size(); ++k)
    if (edges[k] <= w && w < edges[k + 1]) return k;
  ADD_FAILURE() << w << " is outside the bins";
  return 0;
}

breakage::ImpactBreakage no_breakage(const dem::ImpactRecord& r) { return breakage::impact_breakage(r, {}); }

// Packing 0: impacts with 1 and 3 hits (and one resting contact each); packing 1: 4 and 4 hits. Per packing
// the mean hits per impact are 2 and 4: mean 3, SE over the two packings |4 − 2| / 2 = 1 (over the four
// impacts as if independent it would be 0.707).
TEST(BedAnalysis, SpectraAreMeanCountsPerImpactWithTheSeOverPackings) {
  BedAnalysis a(1);
  const EnergyAccounting acc;
  for (const auto& [packing, r] : {std::pair{0u, impact(1, 1)}, {0u, impact(3, 1)}, {1u, impact(4, 0)}, {1u, impact(4, 0)}})
    a.add(packing, digest_impact(r, no_breakage(r), acc));
  EXPECT_EQ(a.replicates(), 4u);
  EXPECT_EQ(a.packings(), 2u);
  const auto energy = a.impact_energy_spectra()[0], force = a.normal_force_spectra()[0];
  const std::size_t k = bin_of(BedAnalysis::impact_energy_edges(), 2.0), f = bin_of(BedAnalysis::normal_force_edges(), 3.0);
  EXPECT_DOUBLE_EQ(energy.counts[k].mean, 3.0);
  EXPECT_DOUBLE_EQ(energy.counts[k].se, 1.0);
  EXPECT_DOUBLE_EQ(energy.below.mean, 0.5);  // 1 resting contact per impact on packing 0, none on 1
  EXPECT_DOUBLE_EQ(energy.below.se, 0.5);
  EXPECT_EQ(energy.above.mean, 0.0);
  double elsewhere = 0.0;
  for (std::size_t b = 0; b < energy.counts.size(); ++b)
    if (b != k) elsewhere += energy.counts[b].mean;
  EXPECT_EQ(elsewhere, 0.0);
  // The force bins count the same stressings (every event 3 N, resting ones too).
  EXPECT_DOUBLE_EQ(force.counts[f].mean, 3.5);
  EXPECT_DOUBLE_EQ(force.counts[f].se, 0.5);
  EXPECT_DOUBLE_EQ(a.stressings_per_impact()[0].mean, 3.5);
  EXPECT_DOUBLE_EQ(a.impact_energy_sum_per_impact()[0].mean, 3.0 * 2.0);
  EXPECT_EQ(BedAnalysis::impact_energy_edges().size(), 49u);  // 1e-8 to 1e4 J/kg at 4 per decade
  EXPECT_EQ(BedAnalysis::normal_force_edges().front(), 1e-6);
}

// Two equal spheres head-on at v: each binned at v²/8 (shared by compliance), not at v²/4 (whole_pair).
TEST(BedAnalysis, EachParticleIsBinnedAtItsShareOfTheCollision) {
  const double v = 3.0;
  auto r = bed(2);
  dem::ContactEvent e{};
  e.kind = dem::ContactKind::ParticleParticle;
  e.a = 0, e.b = 1, e.class_a = e.class_b = 0;
  e.v_n = v;
  e.m_eff = 0.5 * r.particle_mass[0];
  r.events = {e};
  const auto edges = BedAnalysis::impact_energy_edges();
  for (const auto& [partition, w] : {std::pair{EnergyPartition::Compliance, v * v / 8.0}, {EnergyPartition::WholePair, v * v / 4.0}}) {
    BedAnalysis a(1);
    a.add(0, digest_impact(r, no_breakage(r), {EnergyDefinition::NormalKinetic, partition}));
    EXPECT_EQ(a.impact_energy_spectra()[0].counts[bin_of(edges, w)].mean, 2.0) << breakage::to_string(partition);
    EXPECT_NEAR(a.impact_energy_sum_per_impact()[0].mean, 2.0 * w, 1e-12 * w);
  }
  BedAnalysis a(1);
  a.add(0, digest_impact(r, no_breakage(r), {}));
  EXPECT_THROW(a.add(0, digest_impact(r, no_breakage(r), {EnergyDefinition::ElasticWork, EnergyPartition::Compliance})), std::logic_error);
}

double nan_or(const nlohmann::json& v) { return v.is_null() ? NAN : v.get<double>(); }
bool same(double a, double b) { return (std::isnan(a) && std::isnan(b)) || a == b; }

const ResultArray& array(const ProcessResult& res, const std::string& name) {
  for (const auto& a : res.arrays)
    if (a.name == name) return a;
  throw std::runtime_error("no array " + name);
}

// The study result on the mock DEM (tests/study/mock_dem.hpp: every particle of the bed hit once by the ball):
// per bed and class, the JSON's spectra equal the arrays bin by bin, absent classes are null / NaN, the
// stressings per impact are the particles of the class in the mock's bed, and both name the accounting.
TEST(BedAnalysis, StudyResultCarriesEachBedsSpectraInJsonAndArrays) {
  auto spec_json = testing::small_study();
  spec_json["breakage"]["energy"] = {{"definition", "normal_kinetic"}, {"partition", "equal"}};
  LocalImpactExecutor exec([](const nlohmann::json& scene, const JobContext&) { return testing::mock_impact(scene); });
  const StudySpec spec = parse_study_spec(spec_json);
  const ProcessResult res = study_result(run_study(spec, exec, JobContext()));
  const auto& j = res.summary;
  EXPECT_EQ(j["spectra"]["impact_energy"]["accounting"], nlohmann::json({{"definition", "normal_kinetic"}, {"partition", "equal"}}));
  EXPECT_EQ(j["spectra"]["impact_energy"]["edges"].get<std::vector<double>>(), array(res, "study/spectra/impact_energy_edges").values);
  EXPECT_EQ(j["spectra"]["normal_force"]["edges"].get<std::vector<double>>(), array(res, "study/spectra/normal_force_edges").values);
  const auto& attrs = array(res, "study/spectra/impact_energy_mean").attributes;
  EXPECT_EQ(attrs, (std::vector<std::pair<std::string, std::string>>{{"energy_definition", "normal_kinetic"}, {"energy_partition", "equal"}}));
  EXPECT_NE(array(res, "study/spectra/impact_energy_mean").description.find("shared by equal"), std::string::npos);

  const std::size_t nb = spec.beds.size(), nc = spec.class_diameters.size(), bins = BedAnalysis::impact_energy_bins();
  for (const auto& [field, name] : {std::pair{"impact_energy_spectrum", "impact_energy"}, {"normal_force_distribution", "normal_force"}}) {
    const auto& mean = array(res, std::string("study/spectra/") + name + "_mean");
    const auto& se = array(res, std::string("study/spectra/") + name + "_se");
    const auto& out = array(res, std::string("study/spectra/") + name + "_outside_mean");
    ASSERT_EQ(mean.shape, (std::vector<std::size_t>{nb, nc, bins}));
    ASSERT_EQ(out.shape, (std::vector<std::size_t>{nb, nc, 2}));
    for (std::size_t b = 0; b < nb; ++b)
      for (std::size_t i = 0; i < nc; ++i) {
        const auto& cj = j["beds"][b]["analysis"][field][i];
        const std::size_t at = (b * nc + i) * bins;
        if (!(spec.beds[b].mass_fractions[i] > 0.0)) {
          EXPECT_TRUE(cj.is_null()) << b << " " << i;
          EXPECT_TRUE(std::isnan(mean.values[at]));
          continue;
        }
        ASSERT_EQ(cj["counts_per_impact"].size(), bins);
        double total = 0.0;
        for (std::size_t k = 0; k < bins; ++k) {
          EXPECT_EQ(cj["counts_per_impact"][k].get<double>(), mean.values[at + k]);
          EXPECT_TRUE(same(nan_or(cj["se"][k]), se.values[at + k]));
          total += mean.values[at + k];
        }
        EXPECT_EQ(nan_or(cj["below"]["mean"]), out.values[(b * nc + i) * 2]);
        EXPECT_EQ(nan_or(cj["above"]["mean"]), out.values[(b * nc + i) * 2 + 1]);
        total += out.values[(b * nc + i) * 2] + out.values[(b * nc + i) * 2 + 1];
        // The mock hits each of its n_i = round(40 f_i (2 mm / d_i)²) particles once per impact.
        const double d = spec.class_diameters[i];
        const double n = std::lround(40.0 * spec.beds[b].mass_fractions[i] * std::pow(2e-3 / d, 2.0));
        EXPECT_NEAR(total, n, 1e-12 * n) << name << " bed " << b << " class " << i;
        if (std::string(name) == "impact_energy" && n > 0) {
          EXPECT_EQ(cj["stressings_per_impact"]["mean"].get<double>(), n);
          EXPECT_NEAR(cj["mean_J_per_kg"].get<double>() * n, cj["sum_J_per_kg_per_impact"]["mean"].get<double>(), 1e-12 * n);
        }
      }
  }
}

}  // namespace
}  // namespace millkin::study
