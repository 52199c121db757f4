// Restitution at the time step a scene actually gets (issue 10 §4): method.md §3.3 asks for the input e
// within 1 % for e in 0.1-0.99. The dt is the automatic one of a 1 mm glass scene at 1 m/s
// (time_step_limit: t_c/50 of the particle-particle contact, down to t_c/350 at e < 0.15), not a fine step.
// Each contact is run from 8 onset phases (where within a step the bodies first touch), because the
// achieved e of one contact depends on it (±0.9 % at most for Hertz, measured; docs/dem.md).
#include <gtest/gtest.h>

#include <algorithm>
#include <string>

#include <nlohmann/json.hpp>

#include "dem/scene.hpp"
#include "dem/time_step.hpp"
#include "two_body.hpp"

namespace millkin::dem {
namespace {

constexpr double kSpeed = 1.0;  // m/s: the speed the automatic dt is chosen for (no ball speed above it)
constexpr int kPhases = 8;

// The automatic dt of a scene of 1 mm glass spheres, a 1 mm glass ball and a glass plate, all pairs at e.
double automatic_dt(double e, bool linear) {
  nlohmann::json j = nlohmann::json::parse(R"({
    "materials": {"glass": {"youngs_modulus": 7e10, "poisson_ratio": 0.2, "density": 2500}},
    "classes": [{"diameter": 0.001, "material": "glass", "count": 1}],
    "bed": {"size": [0.01, 0.01], "from_file": "unused.txt", "plate_material": "glass"},
    "ball": {"diameter": 0.001, "material": "glass", "speed": 1.0},
    "gravity": 0
  })");
  j["interaction_default"] = {{"restitution", e}, {"friction", 0.0}};
  if (linear) j["contact_model"] = {{"type", "linear_spring_dashpot"}, {"stiffness", 1e5}};
  const Scene s = parse_scene(j);
  return choose_time_step(s, scene_time_step_limit(s));
}

test::TwoBody glass(double e, bool linear) {
  test::TwoBody tb;
  tb.material = {7e10, 0.2, 2500.0};
  tb.radius = 0.5e-3;
  tb.pair.restitution = e;
  if (linear) {
    tb.model = NormalModel::Linear;
    tb.linear.k_n = 1e5;
  }
  return tb;
}

// Rebound ratios of one kind of contact (sphere-sphere head on, or sphere on the plate) over the phases.
std::vector<double> rebounds(double e, bool linear, bool plate) {
  const test::TwoBody tb = glass(e, linear);
  const double dt = automatic_dt(e, linear);
  std::vector<double> out;
  for (int k = 0; k < kPhases; ++k) {
    // The first touch falls at (k + 0.5)/kPhases of a step (plus two whole steps of flight).
    const double gap = (2.0 + (k + 0.5) / kPhases) * kSpeed * dt;
    Simulation sim = plate ? test::onto_plate(tb, kSpeed, 0.0, dt, gap) : test::head_on(tb, kSpeed, 0.0, dt, gap);
    bool done = false;
    for (int n = 0; n < 100000 && !done; ++n) {
      sim.step();
      done = !sim.events(false).empty();
    }
    EXPECT_TRUE(done) << "the contact did not end";
    const auto& p = sim.particles();
    out.push_back(plate ? p.vz[0] / kSpeed : (p.vx[1] - p.vx[0]) / kSpeed);
  }
  return out;
}

class RestitutionAtAutomaticStep : public ::testing::TestWithParam<double> {};

TEST_P(RestitutionAtAutomaticStep, HertzEveryContactWithin1Percent) {
  const double e = GetParam();
  for (const bool plate : {false, true})
    for (const double r : rebounds(e, false, plate))
      EXPECT_NEAR(r / e, 1.0, 0.01) << (plate ? "sphere on plate" : "sphere on sphere") << ", dt "
                                    << automatic_dt(e, false);
}

// The linear model's force jumps at first touch (the dashpot's c v), so one contact's e scatters with the
// onset phase by several per cent at t_c/50 (±6 % at e = 0.1, measured; shrinks as dt): the mean over the
// phases is what the damping correction makes right, and what is checked here.
TEST_P(RestitutionAtAutomaticStep, LinearSpringDashpotMeanOverOnsetPhasesWithin1Percent) {
  const double e = GetParam();
  for (const bool plate : {false, true}) {
    const auto r = rebounds(e, true, plate);
    double mean = 0.0;
    for (const double x : r) mean += x / static_cast<double>(r.size());
    EXPECT_NEAR(mean / e, 1.0, 0.01) << (plate ? "sphere on plate" : "sphere on sphere");
  }
}

INSTANTIATE_TEST_SUITE_P(InputE, RestitutionAtAutomaticStep, ::testing::Values(0.1, 0.2, 0.3, 0.5, 0.7, 0.9, 0.99));

TEST(RestitutionAtAutomaticStep, LowRestitutionHalvesTheContactLimit) {
  // The rule that keeps every Hertz contact within 1 % (time_step.hpp); e = 0.5 keeps t_c/50.
  EXPECT_DOUBLE_EQ(automatic_dt(0.1, false), automatic_dt(0.5, false) / 7.0);
  EXPECT_DOUBLE_EQ(automatic_dt(0.2, false), 0.25 * automatic_dt(0.5, false));
  EXPECT_DOUBLE_EQ(automatic_dt(0.3, false), 0.5 * automatic_dt(0.5, false));
  EXPECT_DOUBLE_EQ(automatic_dt(0.45, false), automatic_dt(0.5, false));
}

}  // namespace
}  // namespace millkin::dem
