#include "study/pbm_comparison.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>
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

std::optional<pbm::EffectivenessBounds> observed_F_range(const std::vector<BedResult>& beds) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const auto& bed : beds)
    for (std::size_t i = 0; i < bed.F.size(); ++i)
      // Not from a class with a handful of particles (an F of 0 from 3 particles would lift the lower bound).
      if (std::isfinite(bed.F[i].mean) && bed.fewest_particles[i] >= kFewParticles) {
        lo = std::min(lo, bed.F[i].mean);
        hi = std::max(hi, bed.F[i].mean);
      }
  if (!(lo <= hi)) return std::nullopt;
  // The bound must hold F = 1 (a mono bed, LTINV); with mono beds in the sweep it always does.
  return pbm::EffectivenessBounds{std::clamp(lo, 0.0, 1.0), std::max(hi, 1.0)};
}

std::optional<pbm::EffectivenessBounds> comparison_bounds(const PbmBounds& setting, const std::vector<BedResult>& beds) {
  switch (setting.source) {
    case PbmBounds::Source::DemRange: return observed_F_range(beds);
    case PbmBounds::Source::Given: return setting.given;
    case PbmBounds::Source::None: break;
  }
  return std::nullopt;
}

PbmComparison compare_with_ltinv(const pbm::PbmSpec& spec, const FittedForm& model, const JobContext& ctx,
                                 std::optional<pbm::EffectivenessBounds> bounds, PbmBounds::Source source) {
  PbmComparison c;
  c.model = model;
  pbm::Problem linear = spec.problem;
  linear.F = std::make_shared<pbm::NoEffectiveness>(linear.size());
  c.ltinv = pbm::solve(linear, spec.times, spec.solver, ctx.sub(0.0, 0.2));
  pbm::Problem nonlinear = spec.problem;
  nonlinear.F = make_effectiveness(model, nonlinear.grid.representative_sizes());
  c.nonlinear = pbm::solve(nonlinear, spec.times, spec.solver, ctx.sub(0.2, bounds ? 0.6 : 1.0));
  c.ltinv_measures = psd_measures(spec.problem.grid, c.ltinv);
  c.nonlinear_measures = psd_measures(spec.problem.grid, c.nonlinear);
  if (bounds) {
    c.bounds = bounds;
    c.bounds_source = source;
    pbm::Problem bounded = nonlinear;
    bounded.F = std::make_shared<pbm::BoundedEffectiveness>(nonlinear.F, *bounds);
    c.bounded = pbm::solve(bounded, spec.times, spec.solver, ctx.sub(0.6, 1.0));
    c.bounded_measures = psd_measures(spec.problem.grid, c.bounded);
  }
  return c;
}

namespace {

nlohmann::json nan_as_null(const std::vector<double>& v) {
  nlohmann::json a = nlohmann::json::array();
  for (double x : v) a.push_back(std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr));
  return a;
}

std::string source_name(PbmBounds::Source s) {
  switch (s) {
    case PbmBounds::Source::DemRange: return "dem_range";
    case PbmBounds::Source::Given: return "spec";
    case PbmBounds::Source::None: break;
  }
  return "none";
}

// A size in mm, or "—" where it lies in the sink (null).
std::string mm(const nlohmann::json& v) {
  if (!v.is_number() || !std::isfinite(v.get<double>())) return "—";
  char b[32];
  std::snprintf(b, sizeof b, "%.4g", v.get<double>() * 1e3);
  return b;
}

}  // namespace

nlohmann::json bounded_json(const PbmComparison& c) {
  if (!c.bounds) return {{"source", "none"}};
  const pbm::Solution& s = c.bounded;
  nlohmann::json classes = nlohmann::json::array();
  for (Eigen::Index t = 0; t < s.bound_active.cols(); ++t) {
    nlohmann::json at_t = nlohmann::json::array();
    for (Eigen::Index i = 0; i < s.bound_active.rows(); ++i)
      if (s.bound_active(i, t)) at_t.push_back(i);
    classes.push_back(at_t);
  }
  return {{"source", source_name(c.bounds_source)},
          {"bounds", {c.bounds->lo, c.bounds->hi}},
          {"x10", nan_as_null(c.bounded_measures.x10)},
          {"x50", nan_as_null(c.bounded_measures.x50)},
          {"x90", nan_as_null(c.bounded_measures.x90)},
          {"active_share", s.bound_active_share},
          {"active_share_by_time", s.bound_active_share_by_time},
          {"active_classes", classes},
          {"method", s.stats.method},
          {"floor_hit", s.floor_hit},
          {"mass_balance_error", s.mass_balance_error}};
}

std::string pbm_comparison_report(const nlohmann::json& p) {
  std::ostringstream o;
  const nlohmann::json& b = p.contains("bounded") ? p["bounded"] : nlohmann::json{{"source", "none"}};
  const bool bounded = b.contains("bounds");
  o << "\nPBM with the fitted F (" << p.value("form", "") << ") against LTINV (sizes in mm)";
  if (bounded) {
    char line[200];
    std::snprintf(line, sizeof line, "; bounded: F clipped to [%.3g, %.3g] (%s)", b["bounds"][0].get<double>(),
                  b["bounds"][1].get<double>(),
                  b["source"] == "dem_range" ? "the range of F the DEM measured" : "from the spec");
    o << line;
  } else {
    o << "; no bound on F";
  }
  o << "\n      t    x10 LTINV    x50 LTINV    x90 LTINV  x10 non-lin  x50 non-lin  x90 non-lin";
  if (bounded) o << "  x10 bounded  x50 bounded  x90 bounded  at bound";
  o << "\n";
  for (std::size_t t = 0; t < p["times"].size(); ++t) {
    char line[256];
    std::snprintf(line, sizeof line, "%7.4g  %11s  %11s  %11s  %11s  %11s  %11s", p["times"][t].get<double>(),
                  mm(p["ltinv"]["x10"][t]).c_str(), mm(p["ltinv"]["x50"][t]).c_str(), mm(p["ltinv"]["x90"][t]).c_str(),
                  mm(p["nonlinear"]["x10"][t]).c_str(), mm(p["nonlinear"]["x50"][t]).c_str(),
                  mm(p["nonlinear"]["x90"][t]).c_str());
    o << line;
    if (bounded) {
      std::snprintf(line, sizeof line, "  %11s  %11s  %11s  %6.0f %%", mm(b["x10"][t]).c_str(), mm(b["x50"][t]).c_str(),
                    mm(b["x90"][t]).c_str(), 100.0 * b["active_share_by_time"][t].get<double>());
      o << line;
    }
    o << "\n";
  }
  if (bounded) {
    char line[200];
    std::snprintf(line, sizeof line,
                  "at bound: share of the classes that break and hold mass; %.1f %% of those (class, output time) "
                  "points in all\n",
                  100.0 * b["active_share"].get<double>());
    o << line;
  }
  return o.str();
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
