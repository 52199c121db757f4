#pragma once
// The whole study (method.md §4.3): DEM sweep → F table → fit of the spec's F form(s) on the binary beds →
// prediction of the ternary and polydisperse beds → non-linear PBM with the fitted F against LTINV.
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "common/job_context.hpp"
#include "common/process_result.hpp"
#include "pbm/fit_report.hpp"
#include "study/bed_sweep.hpp"
#include "study/effectiveness_fit.hpp"
#include "study/impact_executor.hpp"
#include "study/pbm_comparison.hpp"
#include "study/study_spec.hpp"

namespace millkin::study {

struct StudyOutcome {
  StudySpec spec;  // with from_pbm beds filled in
  std::vector<BedResult> beds;
  std::optional<FitSelection> fit;  // every form fitted (one unless the spec asks for auto) and the chosen one
  std::string fit_note;             // why there is no fit, when there is none
  std::optional<PbmComparison> pbm;  // with the chosen form
  std::vector<PsdMeasures> pbm_by_form;  // non-linear PSD measures with each fitted form, as fit->fits
  std::vector<std::pair<double, double>> F_range_by_form;  // min, max F on the PBM grid along that solution
  std::string pbm_note;

  const FormFit& chosen_fit() const { return fit->fits[fit->chosen]; }
  double sweep_seconds = 0.0, total_seconds = 0.0;
  std::size_t impacts = 0;
  std::size_t impacts_from_cache = 0;  // of them: read from the impact cache, not simulated (study/impact_cache.hpp)
};

StudyOutcome run_study(StudySpec spec, ImpactExecutor& executor, const JobContext& ctx);

// JSON summary and result arrays of an outcome (the server writes the arrays to HDF5); in study_result.cpp.
ProcessResult study_result(const StudyOutcome& outcome);

// Smallest and largest F_i the fitted form gives on the PBM grid along a solution m(i, t), over the classes that
// hold mass (> 1e-12).
std::pair<double, double> F_range_along(const FittedForm& model, const std::vector<double>& sizes,
                                        const Eigen::MatrixXd& m);

}  // namespace millkin::study
