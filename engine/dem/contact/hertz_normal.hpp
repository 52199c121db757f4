#pragma once
// Hertz normal contact (method.md §3.1).
#include <cmath>

namespace millkin::dem {

// F_n = (4/3) E* sqrt(R*) delta^{3/2}   (Hertz 1882)
inline double hertz_normal_force(double E_star, double R_star, double delta) {
  return (4.0 / 3.0) * E_star * std::sqrt(R_star * delta) * delta;
}

// S_n = dF_n/d(delta) = 2 E* sqrt(R* delta)   (derivative of the Hertz force)
inline double hertz_normal_stiffness(double E_star, double R_star, double delta) {
  return 2.0 * E_star * std::sqrt(R_star * delta);
}

// Elastic energy stored at overlap delta: W = (8/15) E* sqrt(R*) delta^{5/2}  (integral of F_n)
inline double hertz_elastic_energy(double E_star, double R_star, double delta) {
  return (8.0 / 15.0) * E_star * std::sqrt(R_star * delta) * delta * delta;
}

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
