#pragma once
// Fit of the power-law effectiveness factor (kappa, omega) of method.md §2.2 to observed F values, e.g. the
// mechanistic F of DEM bed impacts (issue 4): F_i(m) = (sum_q (x_q/x_i)^omega m_q)^kappa.
// Residuals (F_model - F) / sigma; kappa bounded to [-4, 4], omega to [0, 3].
#include <vector>

#include "pbm/fit_report.hpp"

namespace millkin::pbm {

struct EffectivenessObservation {
  std::vector<double> composition;  // bed composition m (N mass fractions)
  std::size_t class_index = 0;      // i, 0-based
  double F = 1.0;                   // observed F_i at that composition
  double sigma = 1.0;               // its standard error (weights the residual); > 0
};

struct PowerLawGuess {
  double kappa = 0.5;
  double omega = 1.0;
};

// x: representative sizes of the N classes. Throws std::invalid_argument on inconsistent input (wrong
// lengths, class index out of range, sigma <= 0, fewer than 2 observations).
FitReport fit_power_law_effectiveness(const std::vector<double>& x, const std::vector<EffectivenessObservation>& data,
                                      PowerLawGuess guess = {}, int max_iterations = 200);

}  // namespace millkin::pbm
