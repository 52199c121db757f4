// The energy of a collision counted once (method.md §4.1): shares by compliance, the symmetric checks
// of the corrected method, the balance of an impact, and the spec's "energy" setting.
#include <cmath>
#include <map>

#include <gtest/gtest.h>

#include "breakage/energy_accounting_spec.hpp"
#include "breakage/energy_balance.hpp"
#include "breakage/impact_breakage_rate.hpp"
#include "synthetic_impact.hpp"

namespace millkin::breakage {
namespace {

using dem::ContactKind;
using testing::bed_of;

dem::ContactEvent event(ContactKind kind, std::int32_t a, std::int32_t b, double v_n, double m_eff) {
  dem::ContactEvent e{};
  e.kind = kind;
  e.a = a;
  e.b = b;
  e.v_n = v_n;
  e.m_eff = m_eff;
  return e;
}

BreakageModel threshold_free() {
  BreakageModel m;
  m.material.f_mat = 1.0;
  m.material.x_w_min = 0.0;  // k = f x Σ W: W itself, read back
  return m;
}

// W of particle 0 of the record, read back through the rate form (k = f_Mat x W for one particle).
double w_of_first_particle(const dem::ImpactRecord& r, const BreakageModel& m) {
  const auto out = impact_breakage(r, m);
  return out.k[0] / (m.material.f_mat * r.class_diameter[0]) * out.particles[0];
}

// Two equal spheres head-on at relative speed v are, by symmetry, each a sphere hitting a rigid wall at v/2:
// both get v²/8 per unit mass (whole_pair gave v²/4).
TEST(EnergyPartition, EqualSpheresHeadOnAreEachASphereOnARigidPlateAtHalfTheSpeed) {
  const double v = 3.0;
  auto pair = bed_of({2e-3}, {2});
  const double m = pair.particle_mass[0];
  pair.events.push_back(event(ContactKind::ParticleParticle, 0, 1, v, 0.5 * m));
  auto plate = bed_of({2e-3}, {1});
  plate.plate_compliance = 0.0;  // rigid
  plate.events.push_back(event(ContactKind::ParticlePlate, 0, dem::kNotAParticle, 0.5 * v, m));
  const auto model = threshold_free();
  const double w_pair = impact_breakage(pair, model).energy[0] / (2.0 * m);  // both particles are class 0
  const double w_plate = w_of_first_particle(plate, model);
  EXPECT_NEAR(w_pair, v * v / 8.0, 1e-12 * v * v);
  EXPECT_NEAR(w_plate, v * v / 8.0, 1e-12 * v * v);
  EXPECT_NEAR(w_pair, w_plate, 1e-12 * w_plate);
  BreakageModel whole = model;
  whole.energy.partition = EnergyPartition::WholePair;
  EXPECT_NEAR(impact_breakage(pair, whole).energy[0] / (2.0 * m), v * v / 4.0, 1e-12 * v * v);
}

// Glass (E 63 GPa, ν 0.2) on steel (E 210 GPa, ν 0.3): 0.96/63 ÷ (0.96/63 + 0.91/210) = 0.778589…
TEST(EnergyPartition, GlassOnSteelTakesTheGlassShare) {
  const double glass = (1.0 - 0.04) / 6.3e10, steel = (1.0 - 0.09) / 2.1e11;
  EXPECT_NEAR(energy_share(EnergyPartition::Compliance, glass, steel), 0.778589, 1e-6);
  EXPECT_NEAR(energy_share(EnergyPartition::Compliance, steel, glass), 1.0 - 0.778589, 1e-6);
  EXPECT_EQ(energy_share(EnergyPartition::Equal, glass, steel), 0.5);
  EXPECT_EQ(energy_share(EnergyPartition::WholePair, glass, steel), 1.0);
  EXPECT_EQ(energy_share(EnergyPartition::Compliance, 0.0, 0.0), 0.5);  // two rigid bodies
}

// A particle hit by a far heavier, far stiffer body at v gets ½ v² per unit mass.
TEST(EnergyPartition, ParticleStruckByAHeavyRigidBallGetsHalfVSquared) {
  const double v = 2.0;
  auto r = bed_of({1e-3}, {1});
  r.ball_compliance = 0.0;
  r.events.push_back(event(ContactKind::BallParticle, 0, dem::kNotAParticle, v, r.particle_mass[0]));
  EXPECT_NEAR(w_of_first_particle(r, threshold_free()), 0.5 * v * v, 1e-12);
}

// Σ of the attributed parts is Σ E_c under compliance and equal, to round-off; whole_pair shows its excess.
TEST(EnergyBalance, PartsAddUpToTheCollisionEnergyUnlessWholePair) {
  auto r = bed_of({2e-3, 1e-3}, {2, 3});
  r.ball_compliance = (1.0 - 0.09) / 2.1e11;
  r.plate_compliance = r.ball_compliance;
  r.events = {event(ContactKind::BallParticle, 0, -1, 2.0, 1e-5), event(ContactKind::ParticleParticle, 0, 2, 1.1, 3e-6),
              event(ContactKind::ParticleParticle, 3, 4, 0.4, 5e-7), event(ContactKind::ParticlePlate, 1, -1, 0.7, 1e-5),
              event(ContactKind::BallPlate, -1, -1, 0.1, 0.3)};
  double sum = 0.0, particle_pairs = 0.0;
  for (const auto& e : r.events) {
    sum += 0.5 * e.m_eff * e.v_n * e.v_n;
    if (e.kind == ContactKind::ParticleParticle) particle_pairs += 0.5 * e.m_eff * e.v_n * e.v_n;
  }
  for (auto p : {EnergyPartition::Compliance, EnergyPartition::Equal}) {
    const auto b = energy_balance(r, {EnergyDefinition::NormalKinetic, p});
    EXPECT_NEAR(b.collision_energy, sum, 1e-15 * sum);
    EXPECT_NEAR(b.attributed(), sum, 1e-13 * sum) << to_string(p);
  }
  const auto whole = energy_balance(r, {EnergyDefinition::NormalKinetic, EnergyPartition::WholePair});
  EXPECT_NEAR(whole.attributed(), 2.0 * sum, 1e-13 * sum);
  const auto c = energy_balance(r, {});
  EXPECT_NEAR(c.particles, particle_pairs + 0.778589 * 0.5 * 1e-5 * 4.0 + 0.778589 * 0.5 * 1e-5 * 0.49, 1e-6 * sum);
}

// Contacts that touched before the ball arrived are told apart by their first-touch time.
TEST(EnergyBalance, CountsContactsThatExistedBeforeTheBallArrived) {
  auto r = bed_of({1e-3}, {3});
  auto resting = event(ContactKind::ParticleParticle, 0, 1, 1e-4, 1e-6);
  resting.t_first = 0.0;
  resting.elastic_work_max = 3e-6;
  auto ball = event(ContactKind::BallParticle, 2, -1, 1.0, 1e-6);
  ball.t_first = 1e-3;
  ball.elastic_work_max = 1e-6;
  r.events = {resting, ball};
  const auto b = energy_balance(r, {});
  EXPECT_EQ(b.pre_existing_events, 1.0);
  EXPECT_NEAR(b.pre_existing_elastic_work_share, 0.75, 1e-15);
  EXPECT_LT(b.pre_existing_collision_share, 1e-7);  // v_n ≈ 0 at first touch: almost nothing under normal_kinetic
}

TEST(EnergyBalance, RefusesARecordWithoutCompliances) {
  auto r = bed_of({1e-3}, {1});
  r.class_compliance.clear();
  r.events = {event(ContactKind::BallParticle, 0, -1, 1.0, 1e-6)};
  EXPECT_THROW(energy_balance(r, {}), std::invalid_argument);
  EXPECT_THROW(impact_breakage(r, threshold_free()), std::invalid_argument);
}

TEST(EnergyAccountingSpec, ReadsTheObjectTheShorthandAndNamesEachBadField) {
  FieldErrors errors;
  const auto d = parse_energy_accounting(nullptr, "/breakage/energy", errors);
  EXPECT_EQ(d.definition, EnergyDefinition::NormalKinetic);
  EXPECT_EQ(d.partition, EnergyPartition::Compliance);
  const nlohmann::json shorthand = "elastic_work";
  const auto s = parse_energy_accounting(&shorthand, "/breakage/energy", errors);
  EXPECT_EQ(s.definition, EnergyDefinition::ElasticWork);
  EXPECT_EQ(s.partition, EnergyPartition::Compliance);
  const nlohmann::json object = {{"definition", "normal_kinetic"}, {"partition", "whole_pair"}};
  EXPECT_EQ(parse_energy_accounting(&object, "/breakage/energy", errors).partition, EnergyPartition::WholePair);
  EXPECT_TRUE(errors.empty());
  EXPECT_EQ(to_json(parse_energy_accounting(&object, "/e", errors)), object);

  const nlohmann::json bad = {{"definition", "kinetic"}, {"partition", "half"}, {"colour", 1}};
  parse_energy_accounting(&bad, "/breakage/energy", errors);
  try {
    errors.throw_if_any();
    FAIL() << "bad energy settings accepted";
  } catch (const ValidationError& e) {
    std::map<std::string, std::string> by;
    for (const auto& f : e.errors()) by[f.pointer] = f.reason;
    EXPECT_NE(by["/breakage/energy/definition"].find("normal_kinetic, elastic_work"), std::string::npos);
    EXPECT_NE(by["/breakage/energy/partition"].find("compliance, equal, whole_pair"), std::string::npos);
    EXPECT_TRUE(by.count("/breakage/energy/colour"));
  }
}

}  // namespace
}  // namespace millkin::breakage
