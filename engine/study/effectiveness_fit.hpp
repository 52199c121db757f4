#pragma once
// From the DEM F table to the phenomenological form and back (method.md §4.3 steps 4): fit (κ, ω) of
// the power law F_i = (Σ_q (x_q/x_i)^ω m_q)^κ to the binary beds (the PBM engine's fit), then predict the
// ternary and polydisperse beds and compare with their DEM F.
#include <string>
#include <vector>

#include "pbm/fit_effectiveness.hpp"
#include "study/bed_sweep.hpp"

namespace millkin::study {

// Power-law F of class i in a bed of composition m, x the class sizes (method.md §2.2).
double power_law_F(const std::vector<double>& x, const std::vector<double>& m, std::size_t i, double kappa, double omega);

// One (bed, class) point of the binary data, weighted by its standard error when asked (floored at
// kMinSigma so a replicate set without spread cannot take all the weight).
inline constexpr double kMinSigma = 1e-3;
std::vector<pbm::EffectivenessObservation> binary_observations(const std::vector<BedSpec>& beds,
                                                               const std::vector<BedResult>& results, bool weighted);

struct PredictedPoint {
  std::string bed;
  std::size_t class_index;
  double F_dem, se_dem, F_model;
};
struct PredictionSummary {
  std::vector<PredictedPoint> points;
  double rmse = 0.0, max_abs_error = 0.0;
  double within_2se = 0.0;  // fraction of points with |F_model − F_dem| ≤ 2 se
};
// Every class of every ternary and polydisperse bed.
PredictionSummary predict_mixtures(const std::vector<double>& x, const std::vector<BedSpec>& beds,
                                   const std::vector<BedResult>& results, double kappa, double omega);

}  // namespace millkin::study
