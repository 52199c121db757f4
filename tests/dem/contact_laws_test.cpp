// Physics checks of the contact laws against method.md §3.3 (analytic Hertz impact, restitution,
// oblique impact rigid-body limits, energy conservation, free fall, momentum).
#include <gtest/gtest.h>

#include <cmath>

#include "dem/contact/effective_properties.hpp"
#include "dem/contact/hertz_normal.hpp"
#include "dem/contact/linear_normal.hpp"
#include "two_body.hpp"

namespace millkin::dem {
namespace {

using test::TwoBody;

// Runs until the bodies separate (plus a margin) and returns the first event.
ContactEvent impact_event(Simulation& sim, double t_max) {
  while (sim.time() < t_max) {
    sim.step();
    const auto ev = sim.events(false);
    if (!ev.empty()) return ev.front();
  }
  ADD_FAILURE() << "no contact finished before " << t_max << " s";
  return {};
}

struct HertzCase {
  double E_star, R_star, m_star, v;
};

void expect_hertz(const ContactEvent& e, const HertzCase& c) {
  const double d_max = hertz_max_overlap(c.E_star, c.R_star, c.m_star, c.v);
  const double f_max = hertz_normal_force(c.E_star, c.R_star, d_max);
  const double t_c = hertz_contact_time(c.E_star, c.R_star, c.m_star, c.v);
  EXPECT_NEAR(e.overlap_max / d_max, 1.0, 0.01) << "delta_max " << e.overlap_max << " vs " << d_max;
  EXPECT_NEAR(e.f_n_max / f_max, 1.0, 0.01) << "F_max " << e.f_n_max << " vs " << f_max;
  EXPECT_NEAR(e.duration / t_c, 1.0, 0.01) << "t_c " << e.duration << " vs " << t_c;
}

TEST(HertzImpact, GlassSpheresAtPlusMinus10MatchAnalyticWithin1Percent) {
  TwoBody tb;  // method.md §3.3: E 4.8e10, nu 0.2, rho 2800, R 10 mm, +-10 m/s
  const double m = test::sphere_mass(tb.radius, tb.material.rho);
  const HertzCase c{effective_modulus(4.8e10, 0.2, 4.8e10, 0.2), 0.5 * tb.radius, 0.5 * m, 20.0};
  const double t_c = hertz_contact_time(c.E_star, c.R_star, c.m_star, c.v);
  Simulation sim = test::head_on(tb, 20.0, 0.0, t_c / 1000.0);
  const ContactEvent e = impact_event(sim, 10 * t_c);
  expect_hertz(e, c);
  // The method.md example's numbers, as a check of the formulas themselves.
  EXPECT_NEAR(e.overlap_max, 274e-6, 3e-6);
  EXPECT_NEAR(e.f_n_max, 10.7e3, 0.15e3);
  EXPECT_NEAR(e.duration, 40e-6, 1.5e-6);
}

TEST(HertzImpact, SphereOnPlateMatchesAnalyticWithin1Percent) {
  TwoBody tb;
  const double m = test::sphere_mass(tb.radius, tb.material.rho);
  const HertzCase c{effective_modulus(4.8e10, 0.2, 4.8e10, 0.2), tb.radius, m, 10.0};
  const double t_c = hertz_contact_time(c.E_star, c.R_star, c.m_star, c.v);
  Simulation sim = test::onto_plate(tb, 10.0, 0.0, t_c / 1000.0);
  const ContactEvent e = impact_event(sim, 10 * t_c);
  EXPECT_EQ(e.kind, ContactKind::ParticlePlate);
  expect_hertz(e, c);
}

// The four side walls of a walled box, each met head-on: the same Hertz impact as on the plate (R* = r,
// m* = m), recorded as a wall contact, and an elastic pair (e = 1) sends the sphere back at its speed.
TEST(HertzImpact, SphereOnEachSideWallMatchesAnalyticWithin1Percent) {
  TwoBody tb;
  const double m = test::sphere_mass(tb.radius, tb.material.rho), v = 10.0, gap = 1e-6;
  const HertzCase c{effective_modulus(4.8e10, 0.2, 4.8e10, 0.2), tb.radius, m, v};
  const double t_c = hertz_contact_time(c.E_star, c.R_star, c.m_star, c.v);
  struct Side {
    const char* name;
    double x, y, vx, vy;
  };
  const double near = tb.radius + gap, far = 1.0 - tb.radius - gap;
  for (const Side side : {Side{"x-", near, 0.5, -v, 0.0}, Side{"x+", far, 0.5, v, 0.0}, Side{"y-", 0.5, near, 0.0, -v},
                          Side{"y+", 0.5, far, 0.0, v}}) {
    SCOPED_TRACE(side.name);
    Particles p;
    p.resize(1);
    p.set_body(0, tb.radius, tb.material.rho);
    p.x[0] = side.x;
    p.y[0] = side.y;
    p.z[0] = 0.5;
    p.vx[0] = side.vx;
    p.vy[0] = side.vy;
    SimulationConfig cfg = test::config_for(tb, false, t_c / 1000.0);
    cfg.box.periodic = false;
    Simulation sim(cfg, p, Ball{});
    const ContactEvent e = impact_event(sim, 10 * t_c);
    EXPECT_EQ(e.kind, ContactKind::ParticleWall);
    expect_hertz(e, c);
    EXPECT_NEAR(sim.particles().vx[0], -side.vx, 0.01 * v);
    EXPECT_NEAR(sim.particles().vy[0], -side.vy, 0.01 * v);
  }
}

double rebound_ratio(const TwoBody& tb, double v) {
  const double m = test::sphere_mass(tb.radius, tb.material.rho);
  const double t_c = tb.model == NormalModel::Hertz
                         ? hertz_contact_time(effective_modulus(tb.material.E, tb.material.nu, tb.material.E, tb.material.nu),
                                              0.5 * tb.radius, 0.5 * m, v)
                         : linear_contact_time(tb.linear.k_n, 0.0, 0.5 * m);
  Simulation sim = test::head_on(tb, v, 0.0, t_c / 500.0);
  impact_event(sim, 20 * t_c);
  const auto& p = sim.particles();
  return (p.vx[1] - p.vx[0]) / v;
}

class Restitution : public ::testing::TestWithParam<double> {};

TEST_P(Restitution, HertzAchievesInputWithin1Percent) {
  TwoBody tb;
  tb.pair.restitution = GetParam();
  EXPECT_NEAR(rebound_ratio(tb, 5.0) / GetParam(), 1.0, 0.01);
}

TEST_P(Restitution, LinearSpringDashpotAchievesInputWithin1Percent) {
  TwoBody tb;
  tb.model = NormalModel::Linear;
  tb.linear.k_n = 1e6;
  tb.pair.restitution = GetParam();
  EXPECT_NEAR(rebound_ratio(tb, 2.0) / GetParam(), 1.0, 0.01);
}

INSTANTIATE_TEST_SUITE_P(InputE, Restitution, ::testing::Values(0.1, 0.3, 0.5, 0.7, 0.9, 0.99));

TEST(HertzImpact, ClippingTheNormalForceRaisesRestitution) {
  // method.md §3.1: with clipping e = 0.5 becomes about 0.55; without it stays 0.5.
  TwoBody tb;
  tb.pair.restitution = 0.5;
  const double unclipped = rebound_ratio(tb, 5.0);
  const double m = test::sphere_mass(tb.radius, tb.material.rho);
  SimulationConfig c = test::config_for(tb, false, 1e-8);
  c.table = ContactTable(tb.model, {tb.material}, {tb.pair}, tb.linear, true);
  Particles p;
  p.resize(2);
  for (int i = 0; i < 2; ++i) {
    const double s = i == 0 ? -1.0 : 1.0;
    p.set_body(static_cast<std::size_t>(i), tb.radius, tb.material.rho);
    p.x[static_cast<std::size_t>(i)] = 0.5 + s * (tb.radius + 5e-7);
    p.y[static_cast<std::size_t>(i)] = p.z[static_cast<std::size_t>(i)] = 0.5;
    p.vx[static_cast<std::size_t>(i)] = -s * 2.5;
  }
  Simulation sim(c, p, Ball{});
  impact_event(sim, 1e-3);
  const double clipped = (sim.particles().vx[1] - sim.particles().vx[0]) / 5.0;
  (void)m;
  EXPECT_NEAR(unclipped, 0.5, 0.005);
  EXPECT_NEAR(clipped, 0.55, 0.01);
}

struct Oblique {
  double v_t, omega, v_n;
};

Oblique oblique_on_plate(double mu, double e, double v_n, double v_t) {
  TwoBody tb;
  tb.pair = PairProps{e, mu, 0.0};
  const double m = test::sphere_mass(tb.radius, tb.material.rho);
  const double t_c = hertz_contact_time(effective_modulus(4.8e10, 0.2, 4.8e10, 0.2), tb.radius, m, v_n);
  Simulation sim = test::onto_plate(tb, v_n, v_t, t_c / 500.0);
  impact_event(sim, 20 * t_c);
  const auto& p = sim.particles();
  return {p.vx[0], p.wy[0], p.vz[0]};
}

TEST(ObliqueImpact, SlidingRegimeMatchesRigidBodyWithin2Percent) {
  const double mu = 0.1, e = 0.5, v_n = 2.0, v_t = 2.0;  // v_t/v_n = 1 >= 3.5 mu (1 + e) = 0.525
  const Oblique o = oblique_on_plate(mu, e, v_n, v_t);
  const double R = 0.01;
  const double vt_expected = v_t - mu * (1.0 + e) * v_n;
  const double w_expected = 5.0 * mu * (1.0 + e) * v_n / (2.0 * R);  // magnitude; rolls about +y for +x motion
  EXPECT_NEAR(o.v_t / vt_expected, 1.0, 0.02);
  EXPECT_NEAR(o.omega / w_expected, 1.0, 0.02);
  EXPECT_NEAR(o.v_n / v_n, e, 0.01 * e);
}

TEST(ObliqueImpact, RollingRegimeApproachesFiveSevenths) {
  // Below the sliding threshold the rigid-body limit is v_t' = 5/7 v_t. Mindlin compliance lets the
  // tangential spring give some velocity back (method.md §3.3), so across the regime (30-90% of the
  // threshold) v_t'/v_t stays within 6% of 5/7 rather than equal to it (measured: 0.68-0.74).
  const double mu = 0.5, e = 0.5, v_n = 1.0;
  const double threshold = 3.5 * mu * (1.0 + e);
  for (const double fraction : {0.3, 0.5, 0.7, 0.9}) {
    const double v_t = fraction * threshold * v_n;
    const Oblique o = oblique_on_plate(mu, e, v_n, v_t);
    EXPECT_NEAR(o.v_t / v_t, 5.0 / 7.0, 0.06 * 5.0 / 7.0) << "at " << fraction << " of the threshold";
  }
}

TEST(Conservation, ElasticFrictionlessImpactConservesEnergyTo1e6) {
  TwoBody tb;  // e = 1, mu = 0
  const double m = test::sphere_mass(tb.radius, tb.material.rho);
  const double t_c = hertz_contact_time(effective_modulus(4.8e10, 0.2, 4.8e10, 0.2), 0.5 * tb.radius, 0.5 * m, 2.0);
  // dt = t_c / 500: velocity Verlet's error is O(dt^2); at the automatic t_c / 50 it is 4e-5.
  Simulation sim = test::head_on(tb, 2.0, 0.0, t_c / 500.0);
  const double e0 = sim.particle_kinetic_energy();
  impact_event(sim, 20 * t_c);
  EXPECT_LT(std::fabs(sim.particle_kinetic_energy() - e0) / e0, 1e-6);
}

TEST(Conservation, FreeFallIsExactToRoundOff) {
  Particles p;
  p.resize(1);
  p.set_body(0, 0.001, 2500.0);
  p.x[0] = p.y[0] = 0.5;
  p.z[0] = 10.0;
  p.vz[0] = 1.5;
  SimulationConfig c;
  c.box = Box{1.0, 1.0, true};
  c.dt = 1e-4;
  c.plate = false;
  c.table = ContactTable(NormalModel::Hertz, {{1e9, 0.3, 2500}}, {{0.5, 0.3, 0.0}}, {}, false);
  Simulation sim(c, p, Ball{});
  sim.run(10000);  // 1 s
  const double t = sim.time();
  const double z = 10.0 + 1.5 * t - 0.5 * 9.81 * t * t, vz = 1.5 - 9.81 * t;
  EXPECT_NEAR(sim.particles().z[0], z, 1e-12 * 10.0);
  EXPECT_NEAR(sim.particles().vz[0], vz, 1e-12 * 10.0);
  EXPECT_EQ(sim.particles().x[0], 0.5);
}

TEST(Conservation, ParticleCollisionConservesLinearMomentum) {
  TwoBody tb;
  tb.pair = PairProps{0.5, 0.4, 0.1};  // damping, friction and rolling all on
  Particles p;
  p.resize(2);
  p.set_body(0, 0.01, 2800);
  p.set_body(1, 0.006, 2800);  // unequal sizes and masses
  p.x[0] = 0.5;
  p.y[0] = p.z[0] = 0.5;
  p.x[1] = 0.5 + 0.016 + 1e-6;
  p.y[1] = 0.503;
  p.z[1] = 0.501;
  p.vx[0] = 1.0;
  p.vy[0] = 0.3;
  p.wz[0] = 50.0;
  p.vx[1] = -2.0;
  p.wy[1] = -20.0;
  Simulation sim(test::config_for(tb, false, 2e-8), p, Ball{});
  auto momentum = [&](int k) {
    const auto& q = sim.particles();
    const auto& v = k == 0 ? q.vx : k == 1 ? q.vy : q.vz;
    return q.mass[0] * v[0] + q.mass[1] * v[1];
  };
  const double before[3] = {momentum(0), momentum(1), momentum(2)};
  const double scale = sim.particles().mass[0] * 2.0;
  impact_event(sim, 1e-3);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(momentum(k), before[k], 1e-12 * scale) << "component " << k;
}

}  // namespace
}  // namespace millkin::dem
