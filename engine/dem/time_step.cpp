#include "dem/time_step.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>
#include <vector>

#include "common/validation.hpp"
#include "dem/contact/contact_models.hpp"
#include "dem/contact/effective_properties.hpp"

namespace millkin::dem {

double rayleigh_time(double radius, const MaterialProps& m) {
  const double G = m.E / (2.0 * (1.0 + m.nu));
  return std::numbers::pi * radius * std::sqrt(m.rho / G) / (0.1631 * m.nu + 0.8766);
}

namespace {

// The fastest collision an impact expects: the ball's speed, at least 1 m/s (slow scenes).
double expected_speed(const Scene& scene) { return std::max(scene.ball.speed, 1.0); }

// r_min: smallest particle radius present (0: from the classes); v: the fastest collision expected.
TimeStepLimit limit_for(const Scene& scene, double r_min, double v) {
  TimeStepLimit L;
  const ContactModelEntry& law = kContactModels.of(scene.contact.model);
  L.speed = v;
  double tR = 1e300, tc = 1e300;
  double tc_scaled = 1e300;  // min over pairs of restitution_step_factor(e) t_c
  bool low_e = false;
  auto mass = [](double r, const MaterialProps& m) { return m.rho * 4.0 / 3.0 * std::numbers::pi * r * r * r; };
  const auto& mats = scene.materials;
  const MaterialProps& ball = mats[static_cast<std::size_t>(scene.ball.material)].props;
  const MaterialProps& plate = mats[static_cast<std::size_t>(scene.bed.plate_material)].props;
  const double rb = 0.5 * scene.ball.diameter, mb = mass(rb, ball);
  for (const auto& c : scene.classes) {
    const MaterialProps& m = mats[static_cast<std::size_t>(c.material)].props;
    const double r = r_min > 0.0 ? std::min(r_min, 0.5 * c.diameter * (1.0 - c.spread)) : 0.5 * c.diameter * (1.0 - c.spread);
    const double mp = mass(r, m);
    tR = std::min(tR, rayleigh_time(r, m));
    struct Partner {
      double R, m;
      const MaterialProps* props;
      int material;
    };
    // The ball, the plate and the smallest particle of every class (this one included): the pairs that can
    // meet. (Walls are as hard as the plate or softer for the same material: not listed, as before.)
    std::vector<Partner> partners = {{rb, mb, &ball, scene.ball.material},
                                     {kInfinite, kInfinite, &plate, scene.bed.plate_material}};
    for (const auto& o : scene.classes) {
      const MaterialProps& om = mats[static_cast<std::size_t>(o.material)].props;
      const double ro = r_min > 0.0 ? std::min(r_min, 0.5 * o.diameter * (1.0 - o.spread)) : 0.5 * o.diameter * (1.0 - o.spread);
      partners.push_back({ro, mass(ro, om), &om, o.material});
    }
    for (const auto& o : partners) {
      const double m_star = reduced(mp, o.m);
      const double t = law.contact_time(m, *o.props, reduced(r, o.R), m_star, v, scene.contact.linear);
      tc = std::min(tc, t);
      const double f = restitution_step_factor(scene.pair(c.material, o.material).restitution);
      if (f * t < tc_scaled) tc_scaled = f * t, low_e = f < 1.0;
    }
  }
  L.rayleigh_time = law.rayleigh_limited ? tR : 0.0;
  L.contact_time = tc;
  const double a = law.rayleigh_limited ? scene.time_step.rayleigh_fraction * tR : 1e300;
  const double b = scene.time_step.contact_fraction * tc_scaled;
  L.low_restitution = low_e;
  L.limit = std::min(a, b);
  L.governed_by = a <= b ? "rayleigh" : "contact";
  return L;
}

}  // namespace

TimeStepLimit scene_time_step_limit(const Scene& scene) { return limit_for(scene, 0.0, expected_speed(scene)); }

TimeStepLimit time_step_limit_at_speed(const Scene& scene, double speed) { return limit_for(scene, 0.0, speed); }

TimeStepLimit bed_time_step_limit(const Scene& scene, double r_min) { return limit_for(scene, r_min, expected_speed(scene)); }

double choose_time_step(const Scene& scene, const TimeStepLimit& L) {
  if (scene.time_step.dt <= 0.0) return L.limit;
  if (scene.time_step.check && scene.time_step.dt > L.limit) {
    std::ostringstream s;
    s << "must be <= " << L.limit << " s = min(" << scene.time_step.rayleigh_fraction << " t_R, "
      << scene.time_step.contact_fraction << (L.low_restitution ? " t_c x restitution_step_factor(e) for a pair with e < 0.45" : " t_c")
      << ") with Rayleigh time t_R = " << L.rayleigh_time
      << " s and contact time t_c = " << L.contact_time << " s at " << L.speed << " m/s; got " << scene.time_step.dt
      << " (set time_step.check false to force it)";
    FieldErrors e;
    e.add("/time_step/dt", s.str());
    e.throw_if_any();
  }
  return scene.time_step.dt;
}

}  // namespace millkin::dem
