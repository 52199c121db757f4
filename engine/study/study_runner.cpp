#include "study/study_runner.hpp"

#include <chrono>
#include <cmath>
#include <limits>

#include "study/dem_scene.hpp"

namespace millkin::study {

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

// Smallest and largest F_i the fitted form gives on the PBM grid along a solution m(i, t), over the classes that
// hold mass (> 1e-12): the extrapolation of a form fitted on the DEM classes to the PBM's wider size range.
std::pair<double, double> F_range_along(const FittedForm& model, const std::vector<double>& sizes,
                                        const Eigen::MatrixXd& m) {
  const auto F = make_effectiveness(model, sizes);
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  Eigen::VectorXd Ft;
  for (Eigen::Index t = 0; t < m.cols(); ++t) {
    F->evaluate(m.col(t), Ft);
    for (Eigen::Index i = 0; i < m.rows(); ++i)
      if (m(i, t) > 1e-12) {
        lo = std::min(lo, Ft[i]);
        hi = std::max(hi, Ft[i]);
      }
  }
  return {lo, hi};
}

StudyOutcome run_study(StudySpec spec, ImpactExecutor& executor, const JobContext& ctx) {
  const auto t0 = std::chrono::steady_clock::now();
  StudyOutcome out;
  for (auto& bed : spec.beds)
    if (bed.from_pbm_time)
      bed.mass_fractions = map_psd_to_classes(spec.pbm->problem.grid, ltinv_psd_at(*spec.pbm, *bed.from_pbm_time),
                                              spec.class_diameters);

  const SceneBuilder scene = [&](std::size_t b, std::size_t r) { return dem_scene_for(spec, spec.beds[b], b, r); };
  const double sweep_share = spec.pbm ? 0.9 : 0.98;
  out.beds = run_bed_sweep(spec, scene, executor, ctx.sub(0.0, sweep_share));
  out.sweep_seconds = seconds_since(t0);
  for (const auto& r : out.beds) out.impacts += r.replicates();

  if (binary_observations(spec.beds, out.beds, spec.fit.weighted).size() < 2) {
    out.fit_note = "fewer than 2 binary F values: no fit";
  } else {
    try {
      out.fit = fit_and_select(spec.fit.forms, spec.class_diameters, spec.beds, out.beds, spec.fit.weighted,
                               {spec.fit.kappa0, spec.fit.omega0});
    } catch (const std::exception& e) {
      out.fit_note = std::string("fit failed: ") + e.what();
    }
  }
  if (out.fit && spec.pbm) {
    // Every fitted form through the PBM (a few ms each); the chosen one's solution is kept whole.
    const auto& fits = out.fit->fits;
    const auto bounds = comparison_bounds(spec.pbm_bounds, out.beds);  // F bounded in the PBM (issue 10 §5)
    for (std::size_t k = 0; k < fits.size(); ++k) {
      const double from = sweep_share + (1.0 - sweep_share) * k / fits.size();
      const double to = sweep_share + (1.0 - sweep_share) * (k + 1) / fits.size();
      PbmComparison c = compare_with_ltinv(*spec.pbm, fits[k].model, ctx.sub(from, to), bounds, spec.pbm_bounds.source);
      out.pbm_by_form.push_back(c.nonlinear_measures);
      out.F_range_by_form.push_back(F_range_along(fits[k].model, spec.pbm->problem.grid.representative_sizes(),
                                                  c.nonlinear.m));
      if (k == out.fit->chosen) out.pbm = std::move(c);
    }
  } else if (spec.pbm) {
    out.pbm_note = "no fitted F: the PBM comparison was not run";
  }
  ctx.report(1.0, "study finished");
  out.spec = std::move(spec);
  out.total_seconds = seconds_since(t0);
  return out;
}

}  // namespace millkin::study
