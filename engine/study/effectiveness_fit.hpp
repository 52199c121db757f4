#pragma once
// From the DEM F table to a phenomenological form and back (method.md §4.3 step 4): fit one of the PBM
// engine's parametric F forms (power law, split power law or saturating, §2.2) to the binary beds, or each of them and pick
// by AICc, then predict the ternary and polydisperse beds and compare with their DEM F.
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "pbm/effectiveness_factor.hpp"
#include "pbm/effectiveness_forms.hpp"
#include "pbm/fit_effectiveness.hpp"
#include "study/bed_sweep.hpp"

namespace millkin::study {

// The PBM engine's forms, their names, laws and fits: engine/pbm/effectiveness_forms.hpp.
using pbm::EffectivenessForm;
int free_parameter_count(EffectivenessForm f);  // the AIC's p: 2, or 3 for the split power law

struct FittedForm {
  EffectivenessForm form = EffectivenessForm::PowerLaw;
  double kappa = 0.0, omega = 0.0;  // split power law: omega is omega_a (coarser neighbours)
  double omega_d = 0.0;             // split power law only: exponent of the finer neighbours
};

// The PBM engine's F of that form over classes of sizes x (coarse to fine).
std::shared_ptr<pbm::EffectivenessFactor> make_effectiveness(const FittedForm& f, const std::vector<double>& x);

// F of class i in a bed of composition m, x the class sizes, by the PBM engine's implementation of the form.
double model_F(const FittedForm& f, const std::vector<double>& x, const std::vector<double>& m, std::size_t i);

// One (bed, class) point of the binary data with F > 0, for a fit in ln F (kResidualScale), weighted
// by the SE of its ln F when asked (se(F)/F, floored at kMinSigma so a replicate set without spread cannot take
// all the weight; unweighted: sigma 1, equal relative errors). Weighted points also name the part of their
// error that comes from their class's mono bed (source = class index, sigma se(k_mono)/k_mono): every F_i
// divides by the same k_i(mono), so the fit weighs them by their covariance (pbm/fit_effectiveness.hpp), not
// as independent points. That part is capped at kSharedShareMax of sigma (a bed whose packings agree exactly
// would otherwise leave two points of a class perfectly correlated).
inline constexpr pbm::ResidualScale kResidualScale = pbm::ResidualScale::LnF;
inline constexpr double kMinSigma = 1e-3;
inline constexpr double kSharedShareMax = 0.99;
std::vector<pbm::EffectivenessObservation> binary_observations(const std::vector<BedSpec>& beds,
                                                               const std::vector<BedResult>& results, bool weighted);

// The PBM engine's fit of one form to binary_observations, in ln F (its bounds: engine/pbm/fit_effectiveness.hpp).
pbm::FitReport fit_form(EffectivenessForm form, const std::vector<double>& x,
                        const std::vector<pbm::EffectivenessObservation>& data, pbm::EffectivenessGuess guess);
FittedForm fitted_form(EffectivenessForm form, const pbm::FitReport& report);

// Akaike information criterion of a least-squares fit with p free parameters, n points and unknown common
// scale of the (weighted) residuals: n ln(chi²/n) + 2p, chi² = 2 × Ceres' final cost. Lower is better.
double akaike(const pbm::FitReport& report, int free_parameters);
// AICc, the small-sample correction (Hurvich & Tsai 1989): AIC + 2p(p + 1)/(n − p − 1); +∞ when n ≤ p + 1.
// With 6 binary points and 2–3 parameters the correction (4 or 12) is as large as the differences AIC sees.
double akaike_corrected(const pbm::FitReport& report, int free_parameters);

// Leave-one-out error on the binary beds: each point refitted without it and predicted, RMSE of
// F_model − F_dem over the held-out points (and the largest error): how the form predicts a bed it
// has not seen, beside its error on the mixtures.
struct LeaveOneOut {
  double rmse = 0.0, max_abs_error = 0.0;
  std::size_t points = 0;  // held-out points that could be refitted (a refit needs 2 points left)
};
LeaveOneOut leave_one_out(EffectivenessForm form, const std::vector<double>& x,
                          const std::vector<pbm::EffectivenessObservation>& data, pbm::EffectivenessGuess guess);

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
                                   const std::vector<BedResult>& results, const FittedForm& model);

// One form fitted to the binary beds and its prediction of the mixtures.
struct FormFit {
  FittedForm model;
  pbm::FitReport report;
  double aic = 0.0, aicc = 0.0;
  LeaveOneOut loo;
  PredictionSummary prediction;
};
// Fits each of `forms` to the binary beds; `chosen` is the index of the lowest AICc. Throws
// std::invalid_argument as the PBM engine's fit does (e.g. fewer than 2 binary F values).
struct FitSelection {
  std::vector<FormFit> fits;
  std::size_t chosen = 0;
};
FitSelection fit_and_select(const std::vector<EffectivenessForm>& forms, const std::vector<double>& x,
                            const std::vector<BedSpec>& beds, const std::vector<BedResult>& results, bool weighted,
                            pbm::EffectivenessGuess guess);

}  // namespace millkin::study
