#pragma once
// Fits of the parametric effectiveness factors of method.md §2.2 to observed F values, e.g. the
// mechanistic F of DEM bed impacts (issue 4). Residuals (F_model - F) / sigma, one Ceres set-up for both:
// - power law   F_i = (sum_q (x_q/x_i)^omega m_q)^kappa
// - split power law  F_i = (sum_{q<i} (x_q/x_i)^omega_a m_q + m_i + sum_{q>i} (x_q/x_i)^omega_d m_q)^kappa
// - saturating  F_i = 1 / (1 + kappa sum_{q>i} (x_q/x_i)^omega m_q)
//
// Bounds come from the forms, not from a fixed box (see kFCap):
// - Power law: only the product lambda = kappa omega sets how strongly F depends on size; as omega -> 0 at
//   fixed lambda the form tends to F_i = (x_g/x_i)^lambda, ln x_g = sum_q m_q ln x_q (mass-weighted geometric
//   mean size), where kappa alone is not identifiable. The fit therefore runs in (lambda, omega):
//   |lambda| ln(x_1/x_N) <= ln kFCap (every F the form can give on these classes lies in [1/kFCap, kFCap]),
//   omega in [kOmegaMin, kOmegaMax]; kappa = lambda / omega is reported with its delta-method SE, and a
//   report with omega at kOmegaMin means "the geometric-mean limit" (kappa as large as the bound allows).
// - Saturating: kappa >= 0 (kappa < 0 lets the denominator reach 0) and kappa <= kFCap - 1 (finer weights
//   are <= 1 for omega >= 0, so F >= 1/(1 + kappa) >= 1/kFCap); omega in [0, kOmegaMax].
// - Split power law (effectiveness_factor.hpp): like the power law, only lambda_a = kappa omega_a and
//   lambda_d = kappa omega_d set the size dependence; the fit runs in (lambda_a, lambda_d, tau = 1/kappa),
//   both lambdas in the power law's cap box, tau in [kTauMin, kTauMax] (kappa > 0; tau at kTauMin is the
//   two-exponent limit F_i = exp(lambda_a sum_{q<i} m_q ln(x_q/x_i) + lambda_d sum_{q>i} m_q ln(x_q/x_i))).
//   s_i is a mass-weighted mean of the weights, so F_i lies between the smallest and largest (x_q/x_i)^lambda:
//   inside the cap.
// A parameter whose optimum lies on a bound is flagged FittedParameter::at_bound.
//
// Observations whose errors are correlated (every mechanistic F of a class divides by the same mono bed's k,
// mechanistic_effectiveness.hpp) name the shared parts of their error (SharedError): the fit is then
// generalised least squares, residuals whitened by the Cholesky factor of their covariance C
// (C_aa = sigma_a², C_ab = sum over the sources a and b share of their shared sigmas' products). With no
// shared part, C is diagonal and this is the weighted fit (F_model - F) / sigma.
//
// Residuals are in F or in ln F (ResidualScale). ln F is the scale F acts on (the kinetics multiply k by F) and
// the one on which a mechanistic F's error has a size independent of F: F = k_bed / k_mono, so the SE of ln F is
// the two k's relative SEs combined and the mono's part, se(k_mono)/k_mono, is the same number for every point
// of its class. In F the same errors are sigma = F × that, and since only the observed F is known, a low draw
// gets a small sigma and a large weight: on the paper's layout (4 / 1 mm binaries, errors 7 % and 12 %) that
// biased kappa omega_a by -2 % (0.3 of its scatter over a sweep), where ln F and a fit given the true F's
// sigmas are both within 0.3 % of the truth (FitEffectivenessLnF.*).
#include <cstddef>
#include <vector>

#include "pbm/fit_report.hpp"

namespace millkin::pbm {

inline constexpr double kFCap = 100.0;      // no fitted form may give F outside [1/kFCap, kFCap] on its classes
inline constexpr double kOmegaMin = 1e-3;   // power law: below this it equals its omega -> 0 limit to ~1e-3 in ln F
inline constexpr double kOmegaMax = 10.0;   // at 10 a class sqrt(2) finer weighs 1/32: the weights are a step

// The fit whitens by a dense n × n Cholesky factor (O(n²) memory, O(n³) time): at this many points 32 MB and
// about a second (FitEffectivenessSharedErrors.TheLargestFitAllowedFits; a study of 12 classes, every pair at 12
// fines fractions, has 1,584). More are refused (std::invalid_argument).
inline constexpr std::size_t kMaxObservations = 2000;

inline constexpr int kFitIterations = 200;  // Ceres iterations a fit may take unless told otherwise

inline constexpr double kTauMin = 1e-4;    // split power law, tau = 1/kappa: ln F within ~tau (lambda ln(x_q/x_i))^2 of its limit
inline constexpr double kTauMax = 100.0;   // kappa >= 0.01

// The part of an observation's error that every observation naming the same source shares (e.g. the error
// of the mono bed's k for each F of its class): standard deviation `sigma` in units of F.
struct SharedError {
  std::size_t source = 0;
  double sigma = 0.0;
};

// What the residuals and the sigmas measure: F_model - F with sigmas in units of F, or ln F_model - ln F with
// sigmas of ln F (relative errors of F; every observed F must then be > 0).
enum class ResidualScale { F, LnF };
inline const char* residual_scale_name(ResidualScale s) { return s == ResidualScale::LnF ? "ln_F" : "F"; }  // as specs write it

struct EffectivenessObservation {
  std::vector<double> composition;  // bed composition m (N mass fractions)
  std::size_t class_index = 0;      // i, 0-based
  double F = 1.0;                   // observed F_i at that composition
  double sigma = 1.0;               // its whole standard error on the fit's scale (weights the residual); > 0
  std::vector<SharedError> shared;  // parts of sigma shared with other observations: sum of their squares < sigma²
};

// Starting point of either fit; clamped into the form's bounds.
struct EffectivenessGuess {
  double kappa = 0.5;
  double omega = 1.0;
};
using PowerLawGuess = EffectivenessGuess;
struct SplitPowerLawGuess {
  double kappa = 0.5;
  double omega_a = 1.0, omega_d = 1.0;
};

// x: representative sizes of the N classes, coarse to fine. Throws std::invalid_argument on inconsistent
// input (wrong lengths, class index out of range, sigma <= 0, shared parts not below sigma or a source named
// twice by one observation, fewer than 2 or more than kMaxObservations observations, an F <= 0 in ln F).
// The report's rmse and r_squared are of F itself on either scale.
// Power law: parameters kappa, omega and kappa_omega (= lambda).
FitReport fit_power_law_effectiveness(const std::vector<double>& x, const std::vector<EffectivenessObservation>& data,
                                      EffectivenessGuess guess = {}, int max_iterations = kFitIterations,
                                      ResidualScale residuals = ResidualScale::F);
// Split power law: parameters kappa, omega_a, omega_d, kappa_omega_a (= lambda_a), kappa_omega_d (= lambda_d).
FitReport fit_split_power_law_effectiveness(const std::vector<double>& x,
                                            const std::vector<EffectivenessObservation>& data,
                                            SplitPowerLawGuess guess = {}, int max_iterations = kFitIterations,
                                            ResidualScale residuals = ResidualScale::F);
// Saturating: parameters kappa, omega. Note: binary beds of a single size ratio constrain only
// kappa (x_fine/x_coarse)^omega; kappa and omega separately need two ratios or more (SE infinite otherwise).
FitReport fit_saturating_effectiveness(const std::vector<double>& x, const std::vector<EffectivenessObservation>& data,
                                       EffectivenessGuess guess = {1.0, 1.0}, int max_iterations = kFitIterations,
                                       ResidualScale residuals = ResidualScale::F);

}  // namespace millkin::pbm
