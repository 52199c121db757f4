#pragma once
// Particle-scale breakage of Vogel & Peukert (2003), method.md §4.1, as small pure functions.
#include <cmath>

namespace millkin::breakage {

// Material parameters of the Vogel–Peukert master curve.
struct BreakageMaterial {
  double f_mat = 0.0;    // kg J^-1 m^-1, material strength parameter
  double x_w_min = 0.0;  // J m kg^-1, size-independent product x · W_min
};

// Threshold mass-specific energy of a particle of size x: W_min = (x W_min) / x   [J/kg].
inline double threshold_energy(const BreakageMaterial& mat, double x) { return mat.x_w_min / x; }

// The part of one stressing event's mass-specific energy above the threshold: (W − W_min)⁺   [J/kg].
inline double excess_energy(const BreakageMaterial& mat, double x, double w) {
  const double excess = w - threshold_energy(mat, x);
  return excess > 0.0 ? excess : 0.0;
}

// Vogel & Peukert (2003): P = 1 − exp(−f_Mat · x · k · (W − W_min)) for W > W_min, else 0.
inline double breakage_probability(const BreakageMaterial& mat, double x, double stress_events, double w) {
  return -std::expm1(-mat.f_mat * x * stress_events * excess_energy(mat, x, w));
}

// Same law for a particle stressed by several events of different energies: the exponent adds up,
// P = 1 − exp(−f_Mat · x · Σ_c (W_c − W_min)⁺), given the sum of excess energies.
inline double breakage_probability_from_excess(const BreakageMaterial& mat, double x, double summed_excess) {
  return -std::expm1(-mat.f_mat * x * summed_excess);
}

}  // namespace millkin::breakage
