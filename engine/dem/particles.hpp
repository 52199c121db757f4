#pragma once
// Structure-of-arrays state of the particles, and the ball as a separate rigid sphere.
#include <cstddef>
#include <cstdint>
#include <vector>

namespace millkin::dem {

struct Particles {
  std::vector<double> x, y, z;      // m (x, y unwrapped between neighbour rebuilds)
  std::vector<double> vx, vy, vz;   // m/s
  std::vector<double> wx, wy, wz;   // rad/s
  std::vector<double> fx, fy, fz;   // N
  std::vector<double> tx, ty, tz;   // N m
  std::vector<double> radius;       // m
  std::vector<double> mass;         // kg
  std::vector<double> inv_mass;     // 1/kg
  std::vector<double> inv_inertia;  // 1/(kg m^2), solid sphere I = 2/5 m r^2
  std::vector<std::int32_t> klass;  // particle class index
  std::vector<std::int32_t> material;

  std::size_t size() const { return x.size(); }
  void resize(std::size_t n) {
    for (auto* v : {&x, &y, &z, &vx, &vy, &vz, &wx, &wy, &wz, &fx, &fy, &fz, &tx, &ty, &tz, &radius, &mass,
                    &inv_mass, &inv_inertia})
      v->assign(n, 0.0);
    klass.assign(n, 0);
    material.assign(n, 0);
  }
  // Sets radius, mass and inertia of particle i from its density.
  void set_body(std::size_t i, double r, double rho) {
    radius[i] = r;
    mass[i] = rho * (4.0 / 3.0) * 3.14159265358979323846 * r * r * r;
    inv_mass[i] = 1.0 / mass[i];
    inv_inertia[i] = 1.0 / (0.4 * mass[i] * r * r);
  }
};

struct Ball {
  bool present = false;
  double x[3] = {0, 0, 0}, v[3] = {0, 0, 0}, w[3] = {0, 0, 0};
  double f[3] = {0, 0, 0}, t[3] = {0, 0, 0};
  double radius = 0.0, mass = 0.0, inv_mass = 0.0, inv_inertia = 0.0;
  std::int32_t material = 0;
  void set_body(double r, double rho) {
    radius = r;
    mass = rho * (4.0 / 3.0) * 3.14159265358979323846 * r * r * r;
    inv_mass = 1.0 / mass;
    inv_inertia = 1.0 / (0.4 * mass * r * r);
  }
};

}  // namespace millkin::dem
