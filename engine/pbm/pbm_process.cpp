#include "pbm/pbm_process.hpp"

#include <cmath>
#include <cstdio>
#include <sstream>

#include "pbm/bounded_effectiveness.hpp"
#include "pbm/fit_batch_milling.hpp"
#include "pbm/fit_effectiveness.hpp"
#include "pbm/fit_report_json.hpp"
#include "pbm/solver.hpp"
#include "pbm/spec.hpp"

namespace millkin::pbm {

namespace {

using nlohmann::json;

json optional_size(const std::optional<double>& x) { return x ? json(*x) : json(nullptr); }

std::vector<double> to_vector(const Eigen::VectorXd& v) { return {v.data(), v.data() + v.size()}; }

// Row-major T x N from the solver's N x T matrices.
ResultArray time_by_class(std::string name, const Eigen::MatrixXd& per_class_by_time, std::string units,
                          std::string description) {
  ResultArray a{std::move(name),
                {static_cast<std::size_t>(per_class_by_time.cols()), static_cast<std::size_t>(per_class_by_time.rows())},
                {},
                std::move(units),
                std::move(description)};
  a.values.reserve(static_cast<std::size_t>(per_class_by_time.size()));
  for (Eigen::Index t = 0; t < per_class_by_time.cols(); ++t)
    for (Eigen::Index i = 0; i < per_class_by_time.rows(); ++i) a.values.push_back(per_class_by_time(i, t));
  return a;
}

ResultArray vector_array(std::string name, std::vector<double> values, std::string units, std::string description) {
  const std::size_t n = values.size();
  return {std::move(name), {n}, std::move(values), std::move(units), std::move(description)};
}

json stats_json(const SolverStats& s) {
  return {{"method", s.method},
          {"jacobian", s.jacobian},
          {"linear_solver", s.linear_solver},
          {"steps", s.steps},
          {"rhs_evals", s.rhs_evals},
          {"jacobian_evals", s.jacobian_evals},
          {"linear_setups", s.linear_setups},
          {"error_test_failures", s.error_test_failures},
          {"nonlinear_iterations", s.nonlinear_iterations},
          {"nonlinear_convergence_failures", s.nonlinear_convergence_failures},
          {"wall_seconds", s.wall_seconds}};
}

// Per output time the classes whose F the bound held, and the share of (breaking class, time) points.
json bounds_json(const Solution& sol) {
  json classes = json::array();
  for (Eigen::Index t = 0; t < sol.bound_active.cols(); ++t) {
    json at_t = json::array();
    for (Eigen::Index i = 0; i < sol.bound_active.rows(); ++i)
      if (sol.bound_active(i, t)) at_t.push_back(i);
    classes.push_back(at_t);
  }
  return {{"lo", sol.bounds->lo}, {"hi", sol.bounds->hi}, {"active_share", sol.bound_active_share},
          {"active_share_by_time", sol.bound_active_share_by_time}, {"active_classes", classes}};
}

// The model with the fitted parameters replaces the spec's one for the simulation that follows a fit.
Problem refit_problem(const PbmSpec& spec, const FitReport& report) {
  const Problem& p = spec.problem;
  const auto x = p.grid.representative_sizes();
  const double kappa = report.parameter("kappa").value, omega = report.parameter("omega").value;
  std::shared_ptr<const EffectivenessFactor> F = std::make_shared<PowerLawEffectiveness>(x, kappa, omega);
  if (spec.effectiveness_bounds) F = std::make_shared<BoundedEffectiveness>(F, *spec.effectiveness_bounds);
  return make_problem(p.grid, p.S, p.b, F, p.m0);
}

}  // namespace

void validate_spec(const json& spec) { parse_pbm_spec(spec); }

ProcessResult run_process(const json& spec_json, const JobContext& ctx) {
  PbmSpec spec = parse_pbm_spec(spec_json);
  ProcessResult result;
  json& summary = result.summary;
  Problem problem = spec.problem;
  double simulate_from = 0.0;
  if (spec.fit) {
    const JobContext fit_ctx = ctx.sub(0.0, 0.8);
    fit_ctx.report(0.0, "fitting");
    json fit;
    if (spec.fit->kind == FitSpec::Kind::Effectiveness) {
      PowerLawGuess guess;
      if (spec.effectiveness_form == EffectivenessForm::PowerLaw && spec.austin_model) {
        guess.kappa = spec.austin_model->kappa;
        guess.omega = spec.austin_model->omega;
      }
      const FitReport report = fit_power_law_effectiveness(problem.grid.representative_sizes(), spec.fit->observations,
                                                           guess, spec.fit->max_iterations, spec.fit->residual_scale);
      fit = fit_report_json(report);
      fit["kind"] = "effectiveness";
      fit["residual_scale"] = residual_scale_name(spec.fit->residual_scale);
      problem = refit_problem(spec, report);
    } else {
      const BatchMillingFit bm = fit_batch_milling(*spec.austin_model, spec.fit->data, spec.fit->free, spec.solver,
                                                   spec.fit->max_iterations);
      fit = fit_report_json(bm.report);
      fit["kind"] = "batch_milling";
      problem = bm.model.problem();
    }
    summary["fit"] = fit;
    simulate_from = 0.8;
  }
  const Solution sol = solve(problem, spec.times, spec.solver, ctx.sub(simulate_from, 1.0));

  const auto n = static_cast<Eigen::Index>(problem.size());
  const auto nt = static_cast<Eigen::Index>(sol.times.size());
  Eigen::MatrixXd passing(n, nt);
  json x10 = json::array(), x50 = json::array(), x90 = json::array(), mass_error = json::array();
  for (Eigen::Index t = 0; t < nt; ++t) {
    const Eigen::VectorXd m = sol.m.col(t);
    passing.col(t) = cumulative_passing(m);
    x10.push_back(optional_size(characteristic_size(problem.grid, m, 0.1)));
    x50.push_back(optional_size(characteristic_size(problem.grid, m, 0.5)));
    x90.push_back(optional_size(characteristic_size(problem.grid, m, 0.9)));
    mass_error.push_back(m.sum() - 1.0);
  }
  summary["model"] = {{"classes", n},
                      {"effectiveness", problem.is_linear() ? std::string("none") : problem.F->name()},
                      {"linear", problem.is_linear()}};
  summary["times"] = sol.times;
  summary["x10"] = x10;
  summary["x50"] = x50;
  summary["x90"] = x90;
  summary["mass_sum_minus_one"] = mass_error;
  summary["mass_balance_error"] = sol.mass_balance_error;
  summary["min_mass"] = sol.min_mass;
  summary["floor_hit"] = sol.floor_hit;
  if (sol.bounds) summary["bounds"] = bounds_json(sol);
  if (sol.floor_hit)
    summary["notes"].push_back("the effectiveness factor's floor guard was active: F was evaluated at the floor "
                               "for some class at some time");
  summary["m0_renormalised"] = problem.m0_renormalised;
  if (problem.m0_renormalised) {
    std::ostringstream msg;
    msg.precision(15);
    msg << "m0 summed to " << problem.m0_sum_as_given << " and was renormalised to 1";
    summary["notes"].push_back(msg.str());
  }
  summary["solver"] = stats_json(sol.stats);
  const Eigen::VectorXd m_end = sol.m.col(nt - 1);
  summary["final"] = {{"time", sol.times.back()},
                      {"upper_size", problem.grid.upper_sizes()},
                      {"representative_size", problem.grid.representative_sizes()},
                      {"m", to_vector(m_end)},
                      {"passing", to_vector(passing.col(nt - 1))},
                      {"F", to_vector(sol.F.col(nt - 1))},
                      {"k", to_vector(sol.k.col(nt - 1))}};

  result.arrays.push_back(vector_array("pbm/times", sol.times, "time", "output times"));
  result.arrays.push_back(vector_array("pbm/upper_sizes", problem.grid.upper_sizes(), "m", "upper size u_i of each class"));
  result.arrays.push_back(vector_array("pbm/representative_sizes", problem.grid.representative_sizes(), "m",
                                       "representative size x_i (geometric mean; sink u_N/sqrt(r))"));
  result.arrays.push_back(vector_array("pbm/specific_rate", to_vector(problem.S), "1/time", "specific breakage rate S_i"));
  result.arrays.push_back(time_by_class("pbm/mass_fraction", sol.m, "1", "m_i(t), rows times, columns classes"));
  result.arrays.push_back(time_by_class("pbm/cumulative_passing", passing, "1", "mass fraction finer than u_i"));
  result.arrays.push_back(time_by_class("pbm/effectiveness_factor", sol.F, "1", "F_i(t)"));
  result.arrays.push_back(time_by_class("pbm/breakage_rate", sol.k, "1/time", "k_i(t) = S_i F_i(t)"));
  if (sol.bounds)
    result.arrays.push_back(time_by_class("pbm/bound_active", sol.bound_active.cast<double>().matrix(), "1",
                                          "1 where the bound held F_i(t) at lo or hi"));
  ctx.report(1.0, "done");
  return result;
}

std::string text_report(const ProcessResult& result) {
  const json& s = result.summary;
  std::ostringstream out;
  char line[256];
  auto um = [](const json& v) -> std::string {
    if (v.is_null()) return "< u_N";
    char b[32];
    std::snprintf(b, sizeof b, "%.1f", v.get<double>() * 1e6);
    return b;
  };
  if (s.contains("fit")) {
    const json& f = s.at("fit");
    out << "Fit (" << f.at("kind").get<std::string>()
        << (f.value("residual_scale", "") == residual_scale_name(ResidualScale::LnF) ? ", residuals in ln F" : "") << "): " << f.at("message").get<std::string>() << "\n";
    std::snprintf(line, sizeof line, "  RMSE %.3e   R^2 %.6f   %d iterations\n", f.at("rmse").get<double>(),
                  f.at("r_squared").get<double>(), f.at("iterations").get<int>());
    out << line;
    for (const auto& [name, p] : f.at("parameters").items()) {
      if (!p.at("free").get<bool>()) continue;
      const json& se = p.at("se");
      std::snprintf(line, sizeof line, "  %-8s %14.6g  +- %.3g%s\n", name.c_str(), p.at("value").get<double>(),
                    se.is_null() ? INFINITY : se.get<double>(), p.at("at_bound").get<bool>() ? "  (at bound)" : "");
      out << line;
    }
    out << "\n";
  }
  const json& model = s.at("model");
  const json& st = s.at("solver");
  out << "PBM: " << model.at("classes").get<long>() << " classes, effectiveness "
      << model.at("effectiveness").get<std::string>() << ", method " << st.at("method").get<std::string>();
  std::snprintf(line, sizeof line, " (%ld steps, %ld RHS, %ld Jacobians, %.3f ms)\n", st.at("steps").get<long>(),
                st.at("rhs_evals").get<long>(), st.at("jacobian_evals").get<long>(),
                1e3 * st.at("wall_seconds").get<double>());
  out << line << "\n";
  out << "        time   x10 (um)   x50 (um)   x90 (um)   sum(m)-1\n";
  for (std::size_t t = 0; t < s.at("times").size(); ++t) {
    std::snprintf(line, sizeof line, "%12.5g %10s %10s %10s %10.2e\n", s.at("times")[t].get<double>(),
                  um(s.at("x10")[t]).c_str(), um(s.at("x50")[t]).c_str(), um(s.at("x90")[t]).c_str(),
                  s.at("mass_sum_minus_one")[t].get<double>());
    out << line;
  }
  const json& f = s.at("final");
  std::snprintf(line, sizeof line, "\nFinal PSD at t = %g\n", f.at("time").get<double>());
  out << line << "  class  upper (um)      x (um)         m_i    passing          F          k\n";
  for (std::size_t i = 0; i < f.at("m").size(); ++i) {
    std::snprintf(line, sizeof line, "  %5zu %11.2f %11.2f %11.4e %10.6f %10.4f %10.4e\n", i + 1,
                  f.at("upper_size")[i].get<double>() * 1e6, f.at("representative_size")[i].get<double>() * 1e6,
                  f.at("m")[i].get<double>(), f.at("passing")[i].get<double>(), f.at("F")[i].get<double>(),
                  f.at("k")[i].get<double>());
    out << line;
  }
  std::snprintf(line, sizeof line, "\nmass balance max|sum(m)-1| = %.2e, min m = %.2e%s\n",
                s.at("mass_balance_error").get<double>(), s.at("min_mass").get<double>(),
                s.at("floor_hit").get<bool>() ? ", effectiveness floor was active" : "");
  out << line;
  if (s.contains("bounds")) {
    const json& b = s.at("bounds");
    std::snprintf(line, sizeof line, "F bounded to [%g, %g]: active at %.1f %% of (class, output time) points that break and hold mass\n",
                  b.at("lo").get<double>(), b.at("hi").get<double>(), 100.0 * b.at("active_share").get<double>());
    out << line;
  }
  if (s.contains("notes"))
    for (const auto& note : s.at("notes")) out << "note: " << note.get<std::string>() << "\n";
  return out.str();
}

}  // namespace millkin::pbm
