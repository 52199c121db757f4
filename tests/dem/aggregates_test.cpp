// The per-class spectra of an impact (method.md §3.4) bin each particle's share of a collision's energy
// (method.md §4.1), as the breakage rate counts it: each collision's energy once. Numbers in closed form.
#include <gtest/gtest.h>

#include <cmath>

#include "breakage/energy_balance.hpp"
#include "dem/aggregates.hpp"
#include "dem/contact/effective_properties.hpp"
#include "dem/contact/hertz_normal.hpp"
#include "two_body.hpp"

namespace millkin::dem {
namespace {

using breakage::EnergyAccounting;
using breakage::EnergyDefinition;
using breakage::EnergyPartition;

constexpr double kGlass = (1.0 - 0.2 * 0.2) / 6.3e10;  // compliance (1 − ν²)/E, 1/Pa
constexpr double kSteel = (1.0 - 0.3 * 0.3) / 2.1e11;

// n glass spheres of diameter d (density 2500) in one class; ball, plate and walls of the given compliance.
ImpactRecord spheres(int n, double d, double other_compliance) {
  ImpactRecord r;
  r.class_diameter = {d};
  r.class_compliance = {kGlass};
  r.ball_compliance = r.plate_compliance = r.wall_compliance = other_compliance;
  for (int k = 0; k < n; ++k) {
    r.particle_diameter.push_back(d);
    r.particle_mass.push_back(2500.0 * M_PI * d * d * d / 6.0);
    r.particle_class.push_back(0);
  }
  r.simulated_time = 1e-3;
  return r;
}

ContactEvent event(ContactKind kind, std::int32_t a, std::int32_t b, double v_n, double m_eff) {
  ContactEvent e{};
  e.kind = kind;
  e.a = a;
  e.b = b;
  e.class_a = a >= 0 ? 0 : kNotAParticle;
  e.class_b = b >= 0 ? 0 : kNotAParticle;
  e.v_n = v_n;
  e.m_eff = m_eff;
  e.f_n_max = 1.0;
  return e;
}

// The bin of the histogram holding value w, found from its edges.
std::size_t bin_of(const LogHistogram& h, double w) {
  const auto edges = h.edges();
  for (std::size_t k = 0; k + 1 < edges.size(); ++k)
    if (edges[k] <= w && w < edges[k + 1]) return k;
  ADD_FAILURE() << w << " is outside the bins";
  return 0;
}

// Two equal spheres head-on at relative speed v are each a sphere hitting a rigid wall at v/2: each is
// binned at v²/8 (the whole pair's ½ m* v² per particle mass, binned before, is v²/4).
TEST(Aggregates, EqualSpheresHeadOnAreEachBinnedAtVSquaredOverEight) {
  const double v = 3.0;
  auto pair = spheres(2, 2e-3, 0.0);
  const double m = pair.particle_mass[0];
  pair.events = {event(ContactKind::ParticleParticle, 0, 1, v, 0.5 * m)};
  const Aggregates a = aggregate_events(pair, 5, {});
  const ClassAggregate& c = a.classes[0];
  EXPECT_EQ(c.stressings, 2);
  EXPECT_NEAR(c.impact_energy_sum, 2.0 * v * v / 8.0, 1e-12 * v * v);
  EXPECT_EQ(c.impact_energy.counts[bin_of(c.impact_energy, v * v / 8.0)], 2.0);
  EXPECT_EQ(c.impact_energy.counts[bin_of(c.impact_energy, v * v / 4.0)], 0.0);  // a factor 2 is > one bin (10^0.2)
  EXPECT_EQ(c.impact_energy.total(), 2.0);

  auto plate = spheres(1, 2e-3, 0.0);  // rigid plate: the sphere takes the whole energy
  plate.events = {event(ContactKind::ParticlePlate, 0, kNotAParticle, 0.5 * v, m)};
  const ClassAggregate p = aggregate_events(plate, 5, {}).classes[0];
  EXPECT_NEAR(p.impact_energy_sum, v * v / 8.0, 1e-12 * v * v);
  auto half = c.impact_energy.counts;  // one of the pair's two stressings, in the same bin
  for (auto& n : half) n /= 2.0;
  EXPECT_EQ(p.impact_energy.counts, half);

  // whole_pair, kept for comparison, is what the spectra binned before: v²/4 each.
  const ClassAggregate w = aggregate_events(pair, 5, {EnergyDefinition::NormalKinetic, EnergyPartition::WholePair}).classes[0];
  EXPECT_NEAR(w.impact_energy_sum, 2.0 * v * v / 4.0, 1e-12 * v * v);
  EXPECT_EQ(w.impact_energy.counts[bin_of(w.impact_energy, v * v / 4.0)], 2.0);
}

// The same on the real DEM: two glass spheres of the contact-law tests head-on at 2 m/s; the event's
// v_n and m* come from the simulation, the expected W from the set-up alone.
TEST(Aggregates, RealHeadOnImpactOfEqualSpheresGivesEachVSquaredOverEight) {
  test::TwoBody tb;
  const double v = 2.0, m = test::sphere_mass(tb.radius, tb.material.rho);
  const double t_c = hertz_contact_time(effective_modulus(tb.material.E, tb.material.nu, tb.material.E, tb.material.nu),
                                        0.5 * tb.radius, 0.5 * m, v);
  Simulation sim = test::head_on(tb, v, 0.0, t_c / 500.0);
  while (sim.events(false).empty() && sim.time() < 20 * t_c) sim.step();
  ImpactRecord r = spheres(0, 2.0 * tb.radius, 0.0);
  for (int k = 0; k < 2; ++k) {
    r.particle_diameter.push_back(2.0 * tb.radius);
    r.particle_mass.push_back(m);
    r.particle_class.push_back(0);
  }
  r.class_compliance = {normal_compliance(tb.material.E, tb.material.nu)};
  r.events = sim.events(false);
  ASSERT_EQ(r.events.size(), 1u);
  ASSERT_EQ(r.events[0].kind, ContactKind::ParticleParticle);
  const ClassAggregate c = aggregate_events(r, 5, {}).classes[0];
  EXPECT_EQ(c.stressings, 2);
  // Within 1e-7: the event's v_n and m* are recorded in single precision (contact_track.hpp; 6e-8 relative).
  EXPECT_NEAR(c.impact_energy_sum / 2.0, v * v / 8.0, 1e-7 * v * v);
  EXPECT_EQ(c.impact_energy.counts[bin_of(c.impact_energy, v * v / 8.0)], 2.0);
}

// Glass struck by a steel ball takes the glass share of the collision energy: 0.96/63 ÷ (0.96/63 + 0.91/210).
TEST(Aggregates, GlassStruckBySteelIsBinnedAtTheGlassShare) {
  const double share = (0.96 / 63.0) / (0.96 / 63.0 + 0.91 / 210.0);
  EXPECT_NEAR(share, 0.778589, 1e-6);
  auto r = spheres(1, 1e-3, kSteel);
  const double m = r.particle_mass[0], M = 0.0041, v = 2.0, m_star = m * M / (m + M);
  r.events = {event(ContactKind::BallParticle, 0, kNotAParticle, v, m_star)};
  const double W = share * 0.5 * m_star * v * v / m;
  const ClassAggregate c = aggregate_events(r, 5, {}).classes[0];
  EXPECT_NEAR(c.impact_energy_sum, W, 1e-12 * W);
  EXPECT_EQ(c.impact_energy.counts[bin_of(c.impact_energy, W)], 1.0);
  // equal: half; elastic_work: the stored elastic work, shared the same way.
  EXPECT_NEAR(aggregate_events(r, 5, {EnergyDefinition::NormalKinetic, EnergyPartition::Equal}).classes[0].impact_energy_sum,
              0.25 * m_star * v * v / m, 1e-12 * W);
  r.events[0].elastic_work_max = 3e-5;
  EXPECT_NEAR(aggregate_events(r, 5, {EnergyDefinition::ElasticWork, EnergyPartition::Compliance}).classes[0].impact_energy_sum,
              share * 3e-5 / m, 1e-12 * share * 3e-5 / m);
}

// Σ over the spectra of W m_p is what the energy balance gives the particles (a bed of equal spheres).
TEST(Aggregates, SpectraHoldTheParticlesShareOfTheEnergyBalance) {
  auto r = spheres(4, 2e-3, kSteel);
  const double m = r.particle_mass[0];
  r.events = {event(ContactKind::BallParticle, 0, kNotAParticle, 1.9, 0.9 * m), event(ContactKind::ParticleParticle, 0, 1, 0.8, 0.5 * m),
              event(ContactKind::ParticleParticle, 2, 3, 1e-6, 0.5 * m), event(ContactKind::ParticlePlate, 1, kNotAParticle, 0.3, m),
              event(ContactKind::BallPlate, kNotAParticle, kNotAParticle, 0.1, 0.2)};
  for (auto p : {EnergyPartition::Compliance, EnergyPartition::Equal, EnergyPartition::WholePair}) {
    const EnergyAccounting acc{EnergyDefinition::NormalKinetic, p};
    const Aggregates a = aggregate_events(r, 5, acc);
    const double particles = breakage::energy_balance(r, acc).particles;
    EXPECT_NEAR(a.classes[0].impact_energy_sum * m, particles, 1e-12 * particles) << breakage::to_string(p);
    EXPECT_EQ(a.classes[0].stressings, 6);  // 1 + 2 + 2 + 1 particle sides; the ball-plate event has none
    // The resting contact (v_n 1e-6 m/s: W ≈ 1e-13 J/kg) is below the first bin, counted apart.
    EXPECT_EQ(a.classes[0].impact_energy.underflow, 2.0);
    EXPECT_EQ(a.classes[0].impact_energy.total(), 6.0);
  }
}

TEST(Aggregates, JsonNamesTheAccountingOfTheSpectra) {
  auto r = spheres(2, 2e-3, 0.0);
  r.events = {event(ContactKind::ParticleParticle, 0, 1, 1.0, 0.5 * r.particle_mass[0])};
  const auto j = to_json(aggregate_events(r, 5, {EnergyDefinition::ElasticWork, EnergyPartition::Equal}));
  EXPECT_EQ(j["impact_energy"]["accounting"], nlohmann::json({{"definition", "elastic_work"}, {"partition", "equal"}}));
  EXPECT_EQ(j["impact_energy"]["quantity"], "W = share_p E_c / m_p (E_c elastic_work, shared by equal)");
  EXPECT_EQ(j["classes"][0]["stressings"], 2);
  auto bare = r;
  bare.class_compliance.clear();  // a record from before the partition: refused, not binned unshared
  EXPECT_THROW(aggregate_events(bare, 5, {}), std::invalid_argument);
}

}  // namespace
}  // namespace millkin::dem
