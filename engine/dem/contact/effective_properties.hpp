#pragma once
// Effective properties of a contact pair (method.md §3.1). A wall or plate is the limit R, m -> infinity.
#include <limits>

namespace millkin::dem {

inline constexpr double kInfinite = std::numeric_limits<double>::infinity();

// A body's share of the normal compliance of a Hertz contact, (1-nu^2)/E in 1/Pa; 0 for E = infinity.
inline double normal_compliance(double E, double nu) { return (1.0 - nu * nu) / E; }

// 1/E* = (1-nu1^2)/E1 + (1-nu2^2)/E2  (Hertz 1882; Johnson, Contact Mechanics, eq. 4.22)
inline double effective_modulus(double E1, double nu1, double E2, double nu2) {
  return 1.0 / (normal_compliance(E1, nu1) + normal_compliance(E2, nu2));
}

// 1/G* = 2(2-nu1)(1+nu1)/E1 + 2(2-nu2)(1+nu2)/E2  (Mindlin 1949, as in method.md §3.1)
inline double effective_shear_modulus(double E1, double nu1, double E2, double nu2) {
  return 1.0 / (2.0 * (2.0 - nu1) * (1.0 + nu1) / E1 + 2.0 * (2.0 - nu2) * (1.0 + nu2) / E2);
}

// R* = R1 R2 / (R1 + R2), m* likewise; an infinite second body gives the first one's value.
inline double reduced(double a, double b) {
  if (b == kInfinite) return a;
  if (a == kInfinite) return b;
  return a * b / (a + b);
}

}  // namespace millkin::dem
