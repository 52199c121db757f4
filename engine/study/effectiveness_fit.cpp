#include "study/effectiveness_fit.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace millkin::study {

int free_parameter_count(EffectivenessForm f) { return pbm::kEffectivenessForms.of(f).free_parameters; }

namespace {
// A form the study fits: one with a law and a fit (pbm/effectiveness_forms.hpp); the spec offers no other.
const pbm::EffectivenessFormEntry& fitted(EffectivenessForm f) {
  const auto& entry = pbm::kEffectivenessForms.of(f);
  if (!entry.make || !entry.fit) throw std::logic_error("effectiveness fit: the form " + std::string(entry.name) + " is not fitted");
  return entry;
}
}  // namespace

std::shared_ptr<pbm::EffectivenessFactor> make_effectiveness(const FittedForm& f, const std::vector<double>& x) {
  return fitted(f.form).make(x, {f.kappa, f.omega, f.omega_d});
}

double model_F(const FittedForm& f, const std::vector<double>& x, const std::vector<double>& m, std::size_t i) {
  Eigen::VectorXd F;
  make_effectiveness(f, x)->evaluate(Eigen::Map<const Eigen::VectorXd>(m.data(), static_cast<Eigen::Index>(m.size())), F);
  return F[static_cast<Eigen::Index>(i)];
}

std::vector<pbm::EffectivenessObservation> binary_observations(const std::vector<BedSpec>& beds,
                                                               const std::vector<BedResult>& results, bool weighted) {
  std::vector<pbm::EffectivenessObservation> obs;
  const std::size_t classes = beds.empty() ? 0 : beds.front().mass_fractions.size();
  const std::vector<int> mono = mono_bed_of_class(beds, classes);
  for (std::size_t b = 0; b < beds.size(); ++b) {
    if (beds[b].family != BedFamily::Binary) continue;
    for (std::size_t i = 0; i < beds[b].mass_fractions.size(); ++i) {
      if (!(beds[b].mass_fractions[i] > 0.0)) continue;
      const auto& f = results[b].F[i];
      // ln F needs F > 0: a class no impact broke in this bed has F = 0 and no relative error to weigh it by.
      if (!std::isfinite(f.mean) || !(f.mean > 0.0)) continue;
      pbm::EffectivenessObservation o{beds[b].mass_fractions, i, f.mean, 1.0, {}};
      if (weighted && std::isfinite(f.se)) {
        // The SE of ln F, se(F)/F (mechanistic_effectiveness.hpp): the two k's relative SEs combined, which does
        // not depend on where this draw of F fell.
        o.sigma = std::max(f.se / f.mean, kMinSigma);
        // The mono bed's part, se(k_mono)/k_mono: the same in every ln F of class i. Kept below sigma, so each
        // point has an error of its own.
        if (mono[i] >= 0) {
          const auto reference = results[static_cast<std::size_t>(mono[i])].k.per_class()[i].estimate();
          const double shared = reference.se / reference.mean;
          if (std::isfinite(shared) && shared > 0.0) o.shared.push_back({i, std::min(shared, kSharedShareMax * o.sigma)});
        }
      }
      obs.push_back(std::move(o));
    }
  }
  return obs;
}

pbm::FitReport fit_form(EffectivenessForm form, const std::vector<double>& x,
                        const std::vector<pbm::EffectivenessObservation>& data, pbm::EffectivenessGuess guess) {
  return fitted(form).fit(x, data, guess, kResidualScale);
}

// The parameters by the names the form's fit reports them (those of its pbm spec section).
FittedForm fitted_form(EffectivenessForm form, const pbm::FitReport& report) {
  const auto& entry = fitted(form);
  const double omega_d = entry.omega_d.empty() ? 0.0 : report.parameter(std::string(entry.omega_d)).value;
  return {form, report.parameter("kappa").value, report.parameter(std::string(entry.omega)).value, omega_d};
}

double akaike(const pbm::FitReport& r, int free_parameters) {
  const double n = static_cast<double>(r.residual_count), chi2 = 2.0 * r.final_cost;
  return n * std::log(std::max(chi2 / n, 1e-300)) + 2.0 * free_parameters;
}

double akaike_corrected(const pbm::FitReport& r, int p) {
  const double n = static_cast<double>(r.residual_count);
  if (n <= p + 1.0) return std::numeric_limits<double>::infinity();
  return akaike(r, p) + 2.0 * p * (p + 1.0) / (n - p - 1.0);
}

LeaveOneOut leave_one_out(EffectivenessForm form, const std::vector<double>& x,
                          const std::vector<pbm::EffectivenessObservation>& data, pbm::EffectivenessGuess guess) {
  LeaveOneOut out;
  if (data.size() < 3) return out;
  double ss = 0.0;
  for (std::size_t k = 0; k < data.size(); ++k) {
    std::vector<pbm::EffectivenessObservation> rest;
    for (std::size_t q = 0; q < data.size(); ++q)
      if (q != k) rest.push_back(data[q]);
    try {
      const FittedForm model = fitted_form(form, fit_form(form, x, rest, guess));
      const double err = model_F(model, x, data[k].composition, data[k].class_index) - data[k].F;
      ss += err * err;
      out.max_abs_error = std::max(out.max_abs_error, std::fabs(err));
      ++out.points;
    } catch (const std::invalid_argument&) {
      // too few points left for this form: the point is not counted
    }
  }
  if (out.points > 0) out.rmse = std::sqrt(ss / static_cast<double>(out.points));
  return out;
}

PredictionSummary predict_mixtures(const std::vector<double>& x, const std::vector<BedSpec>& beds,
                                   const std::vector<BedResult>& results, const FittedForm& model) {
  PredictionSummary s;
  const auto F = make_effectiveness(model, x);
  double ss = 0.0;
  std::size_t within = 0;
  for (std::size_t b = 0; b < beds.size(); ++b) {
    if (beds[b].family != BedFamily::Ternary && beds[b].family != BedFamily::Polydisperse) continue;
    const auto& m = beds[b].mass_fractions;
    Eigen::VectorXd F_bed;
    F->evaluate(Eigen::Map<const Eigen::VectorXd>(m.data(), static_cast<Eigen::Index>(m.size())), F_bed);
    for (std::size_t i = 0; i < x.size(); ++i) {
      if (!(m[i] > 0.0) || !std::isfinite(results[b].F[i].mean)) continue;
      const PredictedPoint p{beds[b].name, i, results[b].F[i].mean, results[b].F[i].se,
                             F_bed[static_cast<Eigen::Index>(i)]};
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

FitSelection fit_and_select(const std::vector<EffectivenessForm>& forms, const std::vector<double>& x,
                            const std::vector<BedSpec>& beds, const std::vector<BedResult>& results, bool weighted,
                            pbm::EffectivenessGuess guess) {
  if (forms.empty()) throw std::invalid_argument("effectiveness fit: no form to fit");
  const auto observations = binary_observations(beds, results, weighted);
  FitSelection sel;
  for (const EffectivenessForm form : forms) {
    FormFit f;
    f.report = fit_form(form, x, observations, guess);
    f.model = fitted_form(form, f.report);
    f.aic = akaike(f.report, free_parameter_count(form));
    f.aicc = akaike_corrected(f.report, free_parameter_count(form));
    f.loo = leave_one_out(form, x, observations, guess);
    f.prediction = predict_mixtures(x, beds, results, f.model);
    sel.fits.push_back(std::move(f));
  }
  for (std::size_t k = 1; k < sel.fits.size(); ++k)
    if (sel.fits[k].aicc < sel.fits[sel.chosen].aicc) sel.chosen = k;
  return sel;
}

}  // namespace millkin::study
