#pragma once
// Builders for small analytic test systems: two spheres or one sphere and the plate, no gravity.
#include <cmath>
#include <numbers>

#include "dem/contact/contact_table.hpp"
#include "dem/simulation.hpp"

namespace millkin::dem::test {

struct TwoBody {
  MaterialProps material{4.8e10, 0.2, 2800.0};
  PairProps pair{1.0, 0.0, 0.0};
  NormalModel model = NormalModel::Hertz;
  LinearModelParams linear{};
  double radius = 0.01;
  double dt = 0.0;  // 0: t_c / 1000 of the Hertz estimate
};

inline double sphere_mass(double r, double rho) { return rho * 4.0 / 3.0 * std::numbers::pi * r * r * r; }

inline SimulationConfig config_for(const TwoBody& tb, bool plate, double dt) {
  SimulationConfig c;
  c.box = Box{1.0, 1.0, true};
  c.gravity[0] = c.gravity[1] = c.gravity[2] = 0.0;
  c.dt = dt;
  c.plate = plate;
  c.record_events = true;
  c.table = ContactTable(tb.model, {tb.material}, {tb.pair}, tb.linear, false);
  return c;
}

// Sphere 0 at x = 0.5 - gap/2 - r moving +v/2, sphere 1 mirrored moving -v/2 (relative speed v); with
// tangential velocity vt split likewise along y.
inline Simulation head_on(const TwoBody& tb, double v, double vt, double dt, double gap = 1e-6) {
  Particles p;
  p.resize(2);
  const double r = tb.radius;
  for (int i = 0; i < 2; ++i) {
    const double s = i == 0 ? -1.0 : 1.0;
    p.set_body(static_cast<std::size_t>(i), r, tb.material.rho);
    p.x[static_cast<std::size_t>(i)] = 0.5 + s * (r + 0.5 * gap);
    p.y[static_cast<std::size_t>(i)] = 0.5;
    p.z[static_cast<std::size_t>(i)] = 0.5;
    p.vx[static_cast<std::size_t>(i)] = -s * 0.5 * v;
    p.vy[static_cast<std::size_t>(i)] = -s * 0.5 * vt;
  }
  return Simulation(config_for(tb, false, dt), p, Ball{});
}

// One sphere just above the plate moving down at v_n with tangential speed v_t along x.
inline Simulation onto_plate(const TwoBody& tb, double v_n, double v_t, double dt, double gap = 1e-6) {
  Particles p;
  p.resize(1);
  p.set_body(0, tb.radius, tb.material.rho);
  p.x[0] = p.y[0] = 0.5;
  p.z[0] = tb.radius + gap;
  p.vz[0] = -v_n;
  p.vx[0] = v_t;
  return Simulation(config_for(tb, true, dt), p, Ball{});
}

}  // namespace millkin::dem::test
