#include "breakage/impact_breakage_rate.hpp"

#include <cmath>

#include <gtest/gtest.h>

#include "synthetic_impact.hpp"

namespace millkin::breakage {
namespace {

using dem::ContactKind;
using testing::bed_of;
using testing::event_with_energy;

BreakageModel glass_like() {
  BreakageModel m;
  m.material.f_mat = 2.0;     // kg/(J m)
  m.material.x_w_min = 0.02;  // J m/kg
  return m;
}

// Every particle of class 0 stressed nu times at energy W: first-order rate f x nu (W − W_min) exactly.
TEST(ImpactBreakageRate, RateFormReproducesFirstOrderResultForUniformStressing) {
  auto r = bed_of({2e-3, 1e-3}, {10, 20});
  const double w = 40.0;  // J/kg, well above W_min(2 mm) = 10 J/kg
  const int nu = 3;
  for (int p = 0; p < 10; ++p)
    for (int s = 0; s < nu; ++s) r.events.push_back(event_with_energy(r, ContactKind::BallParticle, p, -1, w));
  const auto model = glass_like();
  const auto out = impact_breakage(r, model);
  const double expected = model.material.f_mat * 2e-3 * nu * (w - model.material.x_w_min / 2e-3);
  EXPECT_NEAR(out.k[0], expected, 1e-12 * expected);
  EXPECT_EQ(out.k[1], 0.0);  // nothing hit the fines
  EXPECT_EQ(out.particles[0], 10);
  EXPECT_EQ(out.particles[1], 20);
  EXPECT_DOUBLE_EQ(out.stress_events[0], 30.0);
}

// Same log, probability form: survival after one impact is exp(−k_rate), so P = 1 − exp(−k_rate).
TEST(ImpactBreakageRate, ProbabilityFormIsOneMinusExpOfRateWhenStressingIsUniform) {
  auto r = bed_of({2e-3}, {8});
  for (int p = 0; p < 8; ++p)
    for (int s = 0; s < 2; ++s) r.events.push_back(event_with_energy(r, ContactKind::BallParticle, p, -1, 200.0));
  auto model = glass_like();
  const double k_rate = impact_breakage(r, model).k[0];
  model.form = RateForm::Probability;
  const double p = impact_breakage(r, model).k[0];
  EXPECT_NEAR(p, -std::expm1(-k_rate), 1e-14);
  EXPECT_LT(p, k_rate);  // the probability saturates
}

// The rate form averages over N_i: only half the class stressed gives half the rate.
TEST(ImpactBreakageRate, RateFormDividesByAllParticlesOfTheClass) {
  auto r = bed_of({2e-3}, {10});
  for (int p = 0; p < 5; ++p) r.events.push_back(event_with_energy(r, ContactKind::BallParticle, p, -1, 30.0));
  const auto model = glass_like();
  EXPECT_NEAR(impact_breakage(r, model).k[0], 0.5 * model.material.f_mat * 2e-3 * (30.0 - 10.0), 1e-14);
}

TEST(ImpactBreakageRate, EnergyBelowThresholdDoesNotBreak) {
  auto r = bed_of({1e-3}, {4});
  const auto model = glass_like();  // W_min(1 mm) = 20 J/kg
  r.events.push_back(event_with_energy(r, ContactKind::BallParticle, 0, -1, 19.999));
  const auto out = impact_breakage(r, model);
  EXPECT_EQ(out.k[0], 0.0);
  EXPECT_GT(out.energy[0], 0.0);  // the energy still counts in the analysis
}

// A particle–particle contact stresses both particles, each with its share of the collision's energy and its
// own mass: two glass particles share equally (method.md §4.1), so W_p = ½ E_c / m_p.
TEST(ImpactBreakageRate, ParticleParticleContactStressesBothWithTheirShareAndOwnMass) {
  auto r = bed_of({2e-3, 1e-3}, {1, 1});
  const double w0 = 50.0;  // E_c per unit mass of the coarse particle
  r.events.push_back(event_with_energy(r, ContactKind::ParticleParticle, 0, 1, w0));
  auto model = glass_like();
  model.material.x_w_min = 0.0;
  const auto out = impact_breakage(r, model);
  const double w1 = w0 * r.particle_mass[0] / r.particle_mass[1];  // 8× for a size ratio of 2
  EXPECT_NEAR(out.k[0], model.material.f_mat * 2e-3 * 0.5 * w0, 1e-12);
  EXPECT_NEAR(out.k[1], model.material.f_mat * 1e-3 * 0.5 * w1, 1e-12);
  const double E_c = w0 * r.particle_mass[0];
  EXPECT_NEAR(out.energy[0] + out.energy[1], E_c, 1e-12 * E_c);  // counted once
  // whole_pair charges each partner all of it: twice the collision's energy in the bed.
  model.energy.partition = EnergyPartition::WholePair;
  const auto doubled = impact_breakage(r, model);
  EXPECT_NEAR(doubled.energy[0] + doubled.energy[1], 2.0 * E_c, 1e-12 * E_c);
  EXPECT_NEAR(doubled.k[0], 2.0 * out.k[0], 1e-12);
}

TEST(ImpactBreakageRate, ContactSelectionExcludesKinds) {
  auto r = bed_of({2e-3}, {2});
  r.events.push_back(event_with_energy(r, ContactKind::BallParticle, 0, -1, 40.0));
  r.events.push_back(event_with_energy(r, ContactKind::ParticlePlate, 1, -1, 40.0));
  auto model = glass_like();
  const double both = impact_breakage(r, model).k[0];
  model.contacts = ContactSelection::none();
  ASSERT_TRUE(model.contacts.add("ball_particle"));
  EXPECT_NEAR(impact_breakage(r, model).k[0], 0.5 * both, 1e-14);
  EXPECT_FALSE(model.contacts.add("ball_ball"));
  dem::ContactEvent bp{};
  bp.kind = ContactKind::BallPlate;
  bp.a = dem::kNotAParticle;
  bp.b = dem::kNotAParticle;
  bp.v_n = 5.0;
  bp.m_eff = 0.5;
  r.events.push_back(bp);  // stresses no particle, must be ignored even when "all" kinds count
  model.contacts = ContactSelection::all();
  EXPECT_NEAR(impact_breakage(r, model).k[0], both, 1e-14);
}

TEST(ImpactBreakageRate, ElasticWorkOption) {
  auto r = bed_of({2e-3}, {1});
  r.events.push_back(event_with_energy(r, ContactKind::BallParticle, 0, -1, 60.0));
  auto model = glass_like();
  model.material.x_w_min = 0.0;
  model.energy.definition = EnergyDefinition::ElasticWork;
  EXPECT_NEAR(impact_breakage(r, model).k[0], model.material.f_mat * 2e-3 * 30.0, 1e-12);
}

TEST(ImpactBreakageRate, RefusesParticleWithClassOutOfRange) {
  auto r = bed_of({2e-3}, {1});
  r.particle_class[0] = 3;
  EXPECT_THROW(impact_breakage(r, glass_like()), std::invalid_argument);
}

TEST(ImpactBreakageRate, NamesRoundTrip) {
  RateForm f;
  EXPECT_TRUE(parse_rate_form("probability", f));
  EXPECT_EQ(to_string(f), "probability");
  EXPECT_FALSE(parse_rate_form("prob", f));
  EnergyDefinition e;
  EXPECT_TRUE(parse_energy_definition("elastic_work", e));
  EXPECT_EQ(to_string(e), "elastic_work");
  EXPECT_FALSE(parse_energy_definition("kinetic", e));
}

}  // namespace
}  // namespace millkin::breakage
