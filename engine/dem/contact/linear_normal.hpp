#pragma once
// Linear spring-dashpot normal contact (method.md §3.1, Cundall & Strack 1979).
#include <cmath>
#include <numbers>

namespace millkin::dem {

// F_n = k delta
inline double linear_normal_force(double k, double delta) { return k * delta; }

// Elastic energy stored at overlap delta: W = (1/2) F_n delta = (1/2) k delta^2
inline double linear_elastic_energy(double F_n, double delta) { return 0.5 * F_n * delta; }

// Damping ratio giving restitution e: e = exp(-zeta pi / sqrt(1 - zeta^2))  =>  zeta = -ln e / sqrt(pi^2 + ln^2 e)
inline double linear_damping_ratio(double e) {
  const double l = std::log(e);
  return -l / std::sqrt(std::numbers::pi * std::numbers::pi + l * l);
}

// c = 2 zeta sqrt(k m*)
inline double linear_damping_coefficient(double zeta, double k, double m_star) {
  return 2.0 * zeta * std::sqrt(k * m_star);
}

// t_c = pi / sqrt(k/m* - (c / 2m*)^2)
inline double linear_contact_time(double k, double c, double m_star) {
  const double w = c / (2.0 * m_star);
  return std::numbers::pi / std::sqrt(k / m_star - w * w);
}

}  // namespace millkin::dem
