#include "study/pbm_comparison.hpp"

#include <cmath>
#include <limits>
#include <memory>

#include "pbm/effectiveness_factor.hpp"
#include "pbm/solver.hpp"

namespace millkin::study {

PsdMeasures psd_measures(const pbm::SizeGrid& grid, const pbm::Solution& s) {
  PsdMeasures out;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (Eigen::Index t = 0; t < s.m.cols(); ++t) {
    const Eigen::VectorXd m = s.m.col(t);
    out.x10.push_back(pbm::characteristic_size(grid, m, 0.1).value_or(nan));
    out.x50.push_back(pbm::characteristic_size(grid, m, 0.5).value_or(nan));
    out.x90.push_back(pbm::characteristic_size(grid, m, 0.9).value_or(nan));
  }
  return out;
}

PbmComparison compare_with_ltinv(const pbm::PbmSpec& spec, const FittedForm& model, const JobContext& ctx) {
  PbmComparison c;
  c.model = model;
  pbm::Problem linear = spec.problem;
  linear.F = std::make_shared<pbm::NoEffectiveness>(linear.size());
  c.ltinv = pbm::solve(linear, spec.times, spec.solver, ctx.sub(0.0, 0.2));
  pbm::Problem nonlinear = spec.problem;
  nonlinear.F = make_effectiveness(model, nonlinear.grid.representative_sizes());
  c.nonlinear = pbm::solve(nonlinear, spec.times, spec.solver, ctx.sub(0.2, 1.0));
  c.ltinv_measures = psd_measures(spec.problem.grid, c.ltinv);
  c.nonlinear_measures = psd_measures(spec.problem.grid, c.nonlinear);
  return c;
}

Eigen::VectorXd ltinv_psd_at(const pbm::PbmSpec& spec, double t) {
  pbm::Problem linear = spec.problem;
  linear.F = std::make_shared<pbm::NoEffectiveness>(linear.size());
  const auto s = pbm::solve(linear, {t}, spec.solver);
  return s.m.col(0);
}

std::vector<double> map_psd_to_classes(const pbm::SizeGrid& grid, const Eigen::VectorXd& m,
                                       const std::vector<double>& class_diameters) {
  std::vector<double> f(class_diameters.size(), 0.0);
  double total = 0.0;
  for (std::size_t q = 0; q < grid.size(); ++q) {
    const double lx = std::log(grid.representative(q));
    std::size_t best = 0;
    for (std::size_t i = 1; i < class_diameters.size(); ++i)
      if (std::fabs(std::log(class_diameters[i]) - lx) < std::fabs(std::log(class_diameters[best]) - lx)) best = i;
    f[best] += m[static_cast<Eigen::Index>(q)];
    total += m[static_cast<Eigen::Index>(q)];
  }
  for (auto& v : f) v /= total;
  return f;
}

}  // namespace millkin::study
