#pragma once
// Hertz normal contact (method.md §3.1). The laws are written in the contact radius a = sqrt(R* delta), as
// Di Renzo & Di Maio (2004) do, so the pair loop takes one square root per contact for the normal and the
// tangential stiffness together.
#include <cmath>

namespace millkin::dem {

// a = sqrt(R* delta)   (Hertz 1882: radius of the contact circle)
inline double hertz_contact_radius(double R_star, double delta) { return std::sqrt(R_star * delta); }

// S_n = dF_n/d(delta) = 2 E* a
inline double hertz_normal_stiffness(double E_star, double a) { return 2.0 * E_star * a; }

// F_n = (2/3) S_n delta = (4/3) E* sqrt(R*) delta^{3/2}
inline double hertz_normal_force_from_stiffness(double S_n, double delta) { return (2.0 / 3.0) * S_n * delta; }

inline double hertz_normal_force(double E_star, double R_star, double delta) {
  return hertz_normal_force_from_stiffness(hertz_normal_stiffness(E_star, hertz_contact_radius(R_star, delta)), delta);
}

// Elastic energy stored at overlap delta, the integral of F_n: W = (2/5) F_n delta = (8/15) E* sqrt(R*) delta^{5/2}
inline double hertz_elastic_energy(double F_n, double delta) { return 0.4 * F_n * delta; }

// Analytic elastic impact (method.md §3.3, Chung & Ooi 2011):
// delta_max = (15 m* v^2 / (16 E* sqrt(R*)))^{2/5}
inline double hertz_max_overlap(double E_star, double R_star, double m_star, double v) {
  return std::pow(15.0 * m_star * v * v / (16.0 * E_star * std::sqrt(R_star)), 0.4);
}
// t_c = 2.868 (m*^2 / (R* E*^2 v))^{1/5}
inline double hertz_contact_time(double E_star, double R_star, double m_star, double v) {
  return 2.868 * std::pow(m_star * m_star / (R_star * E_star * E_star * v), 0.2);
}

}  // namespace millkin::dem
