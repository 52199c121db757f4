// The Mindlin tangential stiffness S_t = 8 G* sqrt(R* delta) (method.md §3.1), pinned by the period of the
// tangential oscillation of a sphere pressed onto the plate by its weight (issue 10 §4: the rolling-regime
// test passes with 4x, 16x or a rigid spring, so it does not pin S_t).
//
// Analytic expectation. The sphere rests at the Hertz overlap of its weight, m g = (4/3) E* sqrt(R) d0^{3/2},
// and is given a small horizontal speed v0 (no spin, mu large so it sticks, e = 1 so no damping). The
// spring xi is the contact point's displacement; its velocity u = v + R w_y obeys
//   m dv/dt = F_t,  I dw/dt = R F_t,  F_t = -S_t xi   =>   d^2 xi/dt^2 = -S_t (1/m + R^2/I) xi,
// so with I = (2/5) m R^2 the contact oscillates at omega_t = sqrt(7 S_t / (2 m)), S_t = 8 G* sqrt(R d0),
// and the centre's speed is v(t) = (5/7) v0 + (2/7) v0 cos(omega_t t) (angular momentum about the
// contact point is conserved). The period T = 2 pi / omega_t is measured from the crossings of v = (5/7) v0
// over four periods at dt = T/2000 and must agree within 1 % (S_t within 2 %); 4 S_t halves T, S_t/4
// doubles it.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "dem/contact/effective_properties.hpp"
#include "dem/contact/hertz_normal.hpp"
#include "two_body.hpp"

namespace millkin::dem {
namespace {

TEST(MindlinTangential, PressedSphereOscillatesAtTheMindlinStiffness) {
  test::TwoBody tb;  // glass, E 4.8e10, nu 0.2, R 10 mm
  tb.pair = PairProps{1.0, 1.0, 0.0};  // e = 1 (no damping), mu = 1 (sticks)
  const double R = tb.radius, g = 9.81;
  const double m = test::sphere_mass(R, tb.material.rho);
  const MaterialProps& p = tb.material;
  const double E_star = effective_modulus(p.E, p.nu, p.E, p.nu), G_star = effective_shear_modulus(p.E, p.nu, p.E, p.nu);
  const double d0 = std::pow(3.0 * m * g / (4.0 * E_star * std::sqrt(R)), 2.0 / 3.0);
  const double S_t = 8.0 * G_star * std::sqrt(R * d0);
  const double T = 2.0 * std::numbers::pi / std::sqrt(7.0 * S_t / (2.0 * m));
  ASSERT_NEAR(hertz_normal_force(E_star, R, d0), m * g, 1e-9 * m * g);

  const double v0 = 1e-6;  // m/s: peak F_t = S_t v0 / omega_t is ~1e-3 of mu m g, far from sliding
  const double dt = T / 2000.0;
  SimulationConfig c = test::config_for(tb, true, dt);
  c.gravity[2] = -g;
  Particles q;
  q.resize(1);
  q.set_body(0, R, p.rho);
  q.x[0] = q.y[0] = 0.5;
  q.z[0] = R - d0;
  q.vx[0] = v0;
  Simulation sim(c, q, Ball{});

  std::vector<double> crossings;  // times where v - (5/7) v0 changes sign (interpolated)
  double t_prev = 0.0, f_prev = v0 - 5.0 / 7.0 * v0;
  while (sim.time() < 4.2 * T) {
    sim.step();
    const double f = sim.particles().vx[0] - 5.0 / 7.0 * v0;
    if ((f < 0.0) != (f_prev < 0.0)) crossings.push_back(t_prev + (sim.time() - t_prev) * f_prev / (f_prev - f));
    t_prev = sim.time();
    f_prev = f;
  }
  ASSERT_GE(crossings.size(), 8u) << "no tangential oscillation";
  const double period = 2.0 * (crossings.back() - crossings.front()) / static_cast<double>(crossings.size() - 1);
  EXPECT_NEAR(period / T, 1.0, 0.01) << "period " << period << " s, Mindlin " << T << " s";
  // The centre's speed swings between v0 and (3/7) v0: the contact sticks and rolls back.
  EXPECT_NEAR(sim.particles().z[0], R - d0, 1e-3 * d0) << "the sphere left its static overlap";
}

}  // namespace
}  // namespace millkin::dem
