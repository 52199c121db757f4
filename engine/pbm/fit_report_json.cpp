#include "pbm/fit_report_json.hpp"

#include <cmath>

namespace millkin::pbm {

nlohmann::json parameter_json(const FittedParameter& p) {
  const double se = p.standard_error;
  return {{"value", p.value}, {"se", std::isfinite(se) ? nlohmann::json(se) : nlohmann::json(nullptr)},
          {"free", p.free}, {"at_bound", p.at_bound}};
}

nlohmann::json fit_report_json(const FitReport& r) {
  nlohmann::json parameters = nlohmann::json::object();
  for (const auto& p : r.parameters) parameters[p.name] = parameter_json(p);
  return {{"parameters", parameters},     {"residuals", r.residual_count}, {"rmse", r.rmse},
          {"r_squared", r.r_squared},     {"initial_cost", r.initial_cost}, {"final_cost", r.final_cost},
          {"iterations", r.iterations},   {"converged", r.converged},       {"message", r.message}};
}

}  // namespace millkin::pbm
