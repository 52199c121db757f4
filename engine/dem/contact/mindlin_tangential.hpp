#pragma once
// Mindlin no-slip tangential spring with Coulomb cap (method.md §3.1; Mindlin 1949, Di Renzo & Di Maio 2004).
#include <cmath>

namespace millkin::dem {

// S_t = 8 G* a, a = sqrt(R* delta) the Hertz contact radius (hertz_normal.hpp)
inline double mindlin_tangential_stiffness(double G_star, double a) { return 8.0 * G_star * a; }

// Projects the spring xi onto the tangent plane of normal n (removes the component along n). Without a
// rescale to the old length, as LIGGGHTS does: the length lost is second order in the rotation per step,
// and a rescale costs a square root and a division per contact per step.
inline void project_onto_tangent_plane(double xi[3], const double n[3]) {
  const double dn = xi[0] * n[0] + xi[1] * n[1] + xi[2] * n[2];
  for (int k = 0; k < 3; ++k) xi[k] -= dn * n[k];
}

// F_t = -S_t xi - c_t v_t, capped at mu |F_n| (Coulomb). On sliding xi is rescaled to the cap: the spring
// alone carries the sliding force, xi = -F_t / S_t (as MercuryDPM does). Folding the damping into xi instead
// (xi = -(F_t + c_t v_t) / S_t, LAMMPS granular) makes the spring point backwards during fast sliding, so
// the contact falls below the cap when F_n grows: the friction impulse then comes out 6% short of
// mu (1 + e) m v_n in the rigid-body sliding test. Returns true when sliding.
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
    xi[k] = S_t > 0.0 ? -f_t[k] / S_t : 0.0;
  }
  return true;
}

}  // namespace millkin::dem
