#pragma once
// Viscous damping of the Hertz-Mindlin model (method.md §3.1; Tsuji et al. 1992 in the EDEM form), and its
// correction for the velocity-Verlet step.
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

// The coefficient to apply in a velocity-Verlet step of length dt so that the step reproduces c:
//   c' = c / (1 + c dt / (4 m*)) = c m* / (m* + c dt / 4).
// Why: the force of step n+1 is evaluated with the half-kicked velocity u = v(t) - (dt/2) a(t), so the
// applied damping is -c v + (c dt/2) a with a = -(F_el + c v)/m*: to first order in eps = c dt/(2 m*) the
// contact sees damping c (1 + eps) and stiffness S (1 + eps), i.e. a damping ratio c/(2 sqrt(S m*)) raised
// by (1 + eps)/(1 + eps)^{1/2} = 1 + eps/2, and restitution too low (-4.7 % at e = 0.1, dt = t_c/50). Dividing
// by 1 + eps/2 removes the first-order term; Hertz's local damping ratio sqrt(5/6)|beta| is constant, so the
// same local factor holds along the whole contact and for every impact speed. Measured residual of the mean
// over onset phases at dt = t_c/50: +0.3 % at e = 0.1 (docs/dem.md, "Restitution at the automatic step").
inline double verlet_damping_coefficient(double c, double m_star, double dt) {
  return c * m_star / (m_star + 0.25 * c * dt);
}

}  // namespace millkin::dem
