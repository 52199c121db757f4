#pragma once
// The non-linear PBM with the fitted F against LTINV (method.md §4.3 step 5), and the PSD a
// polydisperse bed takes from a PBM solution.
#include <vector>

#include "common/job_context.hpp"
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
};

PsdMeasures psd_measures(const pbm::SizeGrid& grid, const pbm::Solution& solution);

// Solves the spec's problem twice: F = 1 and the fitted form over the PBM grid's representative sizes.
PbmComparison compare_with_ltinv(const pbm::PbmSpec& spec, const FittedForm& model, const JobContext& ctx);

// The LTINV PSD at time t (solved exactly).
Eigen::VectorXd ltinv_psd_at(const pbm::PbmSpec& spec, double t);

// PBM mass fractions onto the study's DEM classes: each PBM class goes to the DEM class nearest in log
// size (the sink to the finest); the result is normalised to 1.
std::vector<double> map_psd_to_classes(const pbm::SizeGrid& grid, const Eigen::VectorXd& m,
                                       const std::vector<double>& class_diameters);

}  // namespace millkin::study
