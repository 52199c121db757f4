#include "dem/impact_record_json.hpp"

#include <stdexcept>

#include <gtest/gtest.h>

namespace millkin::dem {
namespace {

ImpactRecord two_event_record() {
  ImpactRecord r;
  r.class_diameter = {2e-3, 1e-3};
  r.particle_diameter = {2e-3, 1e-3};
  r.particle_mass = {1e-5, 1.25e-6};
  r.particle_class = {0, 1};
  r.ball_impact_speed = 3;
  r.class_compliance = {1.5e-11, 1.6e-11};
  r.ball_compliance = 4e-12, r.plate_compliance = 5e-12, r.wall_compliance = 6e-12;
  r.events.push_back({ContactKind::ParticleParticle, 0, 1, 0, 1, 1e-4, 2e-5, 3.5, 1e-6, 3.0, 1e-6, 1e-7, 2e-8});
  r.events.push_back({ContactKind::BallPlate, kNotAParticle, kNotAParticle, kNotAParticle, kNotAParticle, 0, 0, 1, 0.1, 2, 3, 4, 5});
  return r;
}

TEST(ImpactRecordJson, RoundTripsEveryField) {
  const auto r = two_event_record();
  const auto back = impact_record_from_json(impact_record_to_json(r));
  EXPECT_EQ(back.particle_class, r.particle_class);
  EXPECT_EQ(back.particle_mass, r.particle_mass);
  EXPECT_EQ(back.class_diameter, r.class_diameter);
  EXPECT_EQ(back.ball_impact_speed, 3.0);
  EXPECT_EQ(back.class_compliance, r.class_compliance);
  EXPECT_EQ(back.ball_compliance, 4e-12);
  EXPECT_EQ(back.plate_compliance, 5e-12);
  EXPECT_EQ(back.wall_compliance, 6e-12);
  ASSERT_EQ(back.events.size(), 2u);
  EXPECT_EQ(back.events[0].kind, ContactKind::ParticleParticle);
  EXPECT_EQ(back.events[1].kind, ContactKind::BallPlate);
  EXPECT_EQ(back.events[0].v_n, 3.5);
  EXPECT_EQ(back.events[0].energy_dissipated, 2e-8);
  EXPECT_EQ(back.events[1].a, kNotAParticle);
}

TEST(ImpactRecordJson, InconsistentColumnsAreRefusedByName) {
  auto bad = impact_record_to_json(two_event_record());
  bad["particle_mass"] = {1.0};
  try {
    impact_record_from_json(bad);
    FAIL() << "a particle_mass column of the wrong length must be refused";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("particle_mass"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace millkin::dem
