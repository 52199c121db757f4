#include "study/effectiveness_fit.hpp"

#include <algorithm>
#include <cmath>

namespace millkin::study {

double power_law_F(const std::vector<double>& x, const std::vector<double>& m, std::size_t i, double kappa, double omega) {
  double s = 0.0;
  for (std::size_t q = 0; q < m.size(); ++q) s += std::pow(x[q] / x[i], omega) * m[q];  // W_iq = (x_q/x_i)^ω
  return std::pow(s, kappa);
}

std::vector<pbm::EffectivenessObservation> binary_observations(const std::vector<BedSpec>& beds,
                                                               const std::vector<BedResult>& results, bool weighted) {
  std::vector<pbm::EffectivenessObservation> obs;
  for (std::size_t b = 0; b < beds.size(); ++b) {
    if (beds[b].family != BedFamily::Binary) continue;
    for (std::size_t i = 0; i < beds[b].mass_fractions.size(); ++i) {
      if (!(beds[b].mass_fractions[i] > 0.0)) continue;
      const auto& f = results[b].F[i];
      if (!std::isfinite(f.mean)) continue;
      const double sigma = weighted && std::isfinite(f.se) ? std::max(f.se, kMinSigma) : 1.0;
      obs.push_back({beds[b].mass_fractions, i, f.mean, sigma});
    }
  }
  return obs;
}

PredictionSummary predict_mixtures(const std::vector<double>& x, const std::vector<BedSpec>& beds,
                                   const std::vector<BedResult>& results, double kappa, double omega) {
  PredictionSummary s;
  double ss = 0.0;
  std::size_t within = 0;
  for (std::size_t b = 0; b < beds.size(); ++b) {
    if (beds[b].family != BedFamily::Ternary && beds[b].family != BedFamily::Polydisperse) continue;
    for (std::size_t i = 0; i < x.size(); ++i) {
      if (!(beds[b].mass_fractions[i] > 0.0) || !std::isfinite(results[b].F[i].mean)) continue;
      const PredictedPoint p{beds[b].name, i, results[b].F[i].mean, results[b].F[i].se,
                             power_law_F(x, beds[b].mass_fractions, i, kappa, omega)};
      const double err = p.F_model - p.F_dem;
      ss += err * err;
      s.max_abs_error = std::max(s.max_abs_error, std::fabs(err));
      within += std::fabs(err) <= 2.0 * p.se_dem;
      s.points.push_back(p);
    }
  }
  if (!s.points.empty()) {
    s.rmse = std::sqrt(ss / s.points.size());
    s.within_2se = double(within) / s.points.size();
  }
  return s;
}

}  // namespace millkin::study
