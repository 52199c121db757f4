#pragma once
// Mindlin no-slip tangential spring with Coulomb cap (method.md §3.1; Mindlin 1949, Di Renzo & Di Maio 2004).
#include <cmath>

namespace millkin::dem {

// S_t = 8 G* sqrt(R* delta)
inline double mindlin_tangential_stiffness(double G_star, double R_star, double delta) {
  return 8.0 * G_star * std::sqrt(R_star * delta);
}

// Rotates the spring xi onto the tangent plane of normal n, keeping its length (as LAMMPS granular does).
inline void project_onto_tangent_plane(double xi[3], const double n[3]) {
  const double len2 = xi[0] * xi[0] + xi[1] * xi[1] + xi[2] * xi[2];
  if (len2 == 0.0) return;
  const double dn = xi[0] * n[0] + xi[1] * n[1] + xi[2] * n[2];
  for (int k = 0; k < 3; ++k) xi[k] -= dn * n[k];
  const double p2 = xi[0] * xi[0] + xi[1] * xi[1] + xi[2] * xi[2];
  if (p2 > 0.0) {
    const double s = std::sqrt(len2 / p2);
    for (int k = 0; k < 3; ++k) xi[k] *= s;
  }
}

// F_t = -S_t xi - c_t v_t, capped at mu |F_n| (Coulomb). On sliding xi is rescaled so that the spring alone
// carries the capped force minus damping: xi = -(F_t + c_t v_t) / S_t. Returns true when sliding.
// xi must already include this step's increment v_t dt.
inline bool mindlin_tangential_force(double S_t, double c_t, double mu, double f_n_abs, double xi[3],
                                     const double v_t[3], double f_t[3]) {
  for (int k = 0; k < 3; ++k) f_t[k] = -S_t * xi[k] - c_t * v_t[k];
  const double f2 = f_t[0] * f_t[0] + f_t[1] * f_t[1] + f_t[2] * f_t[2];
  const double cap = mu * f_n_abs;
  if (f2 <= cap * cap) return false;
  const double scale = cap / std::sqrt(f2);
  for (int k = 0; k < 3; ++k) {
    f_t[k] *= scale;
    xi[k] = S_t > 0.0 ? -(f_t[k] + c_t * v_t[k]) / S_t : 0.0;
  }
  return true;
}

}  // namespace millkin::dem
