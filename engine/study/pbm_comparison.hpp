#pragma once
// The non-linear PBM with the fitted F against LTINV (method.md §4.3 step 5), and the PSD a
// polydisperse bed takes from a PBM solution. The fitted form is also run with F bounded (issue 10 §5), by
// default to the range of F the study's DEM measured: the PBM drives the form to compositions and sizes the
// DEM never saw, and the bound says how much of the prediction rests on that extrapolation.
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/job_context.hpp"
#include "pbm/bounded_effectiveness.hpp"
#include "pbm/solution.hpp"
#include "pbm/spec.hpp"
#include "study/effectiveness_fit.hpp"

namespace millkin::study {

struct PsdMeasures {
  std::vector<double> x10, x50, x90;  // m per output time; NaN where the size lies in the sink
};

struct PbmComparison {
  pbm::Solution ltinv, nonlinear;
  PsdMeasures ltinv_measures, nonlinear_measures;
  FittedForm model;  // the F of the non-linear solve
  // The same form with F clipped to `bounds` (when there are bounds); bounded.bound_active_share is the share
  // of (class, output time) points where the bound held F (pbm/solution.hpp).
  std::optional<pbm::EffectivenessBounds> bounds;
  PbmBounds::Source bounds_source = PbmBounds::Source::None;
  pbm::Solution bounded;
  PsdMeasures bounded_measures;
};

// Smallest and largest finite F over every bed and class of the sweep (mono beds hold 1), leaving out F from
// classes with fewer than kFewParticles particles in some packing; empty when there is none. lo may be 0 (a
// well-populated class that never broke in some bed): no lower bound then.
std::optional<pbm::EffectivenessBounds> observed_F_range(const std::vector<BedResult>& beds);

// The bound the comparison uses: the DEM's range, the spec's [lo, hi], or none.
std::optional<pbm::EffectivenessBounds> comparison_bounds(const PbmBounds& setting, const std::vector<BedResult>& beds);

PsdMeasures psd_measures(const pbm::SizeGrid& grid, const pbm::Solution& solution);

// Solves the spec's problem with F = 1 and with the fitted form over the PBM grid's representative sizes, and
// with that form bounded when `bounds` is given (source: where the bound came from, for the report).
PbmComparison compare_with_ltinv(const pbm::PbmSpec& spec, const FittedForm& model, const JobContext& ctx,
                                 std::optional<pbm::EffectivenessBounds> bounds = std::nullopt,
                                 PbmBounds::Source source = PbmBounds::Source::None);

// The bounded solve for the study's JSON summary (pbm/bounded): bounds, where they came from, x10/x50/x90, the
// share of (class, output time) points at the bound, overall and per output time, and the classes at it per output
// time (every class, empty ones too); {source: none} without.
nlohmann::json bounded_json(const PbmComparison& c);

// The text report's PBM section from the summary's pbm object: x10/x50/x90 of LTINV, the fitted F and the
// bounded F per output time, and how much of the bounded run sat on the bound.
std::string pbm_comparison_report(const nlohmann::json& pbm);

// The LTINV PSD at time t (solved exactly).
Eigen::VectorXd ltinv_psd_at(const pbm::PbmSpec& spec, double t);

// PBM mass fractions onto the study's DEM classes: each PBM class goes to the DEM class nearest in log
// size (the sink to the finest); the result is normalised to 1.
std::vector<double> map_psd_to_classes(const pbm::SizeGrid& grid, const Eigen::VectorXd& m,
                                       const std::vector<double>& class_diameters);

}  // namespace millkin::study
