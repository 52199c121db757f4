#pragma once
// Viscous damping of the Hertz-Mindlin model (method.md §3.1; Tsuji et al. 1992 in the EDEM form).
#include <cmath>
#include <numbers>

namespace millkin::dem {

// beta = ln e / sqrt(ln^2 e + pi^2)   (negative for e < 1, zero for e = 1)
inline double damping_beta(double e) {
  const double l = std::log(e);
  return l / std::sqrt(l * l + std::numbers::pi * std::numbers::pi);
}

// Damping coefficient c = -2 sqrt(5/6) beta sqrt(S m*) (>= 0), so that F_d = -c v along the relative velocity.
inline double hertz_damping_coefficient(double beta, double stiffness, double m_star) {
  return -2.0 * std::sqrt(5.0 / 6.0) * beta * std::sqrt(stiffness * m_star);
}

// The same law at another stiffness S' = r^2 S of the same pair: c' = c r. Hertz-Mindlin's S_t / S_n =
// 4 G* / E* is constant per pair, so the tangential coefficient costs a multiply, not a square root.
inline double damping_coefficient_at_scaled_stiffness(double c, double sqrt_stiffness_ratio) {
  return c * sqrt_stiffness_ratio;
}

}  // namespace millkin::dem
