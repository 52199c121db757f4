#pragma once
// The one JSON form of a FitReport, in the pbm process's summary ("fit") and in the study's ("fit.forms[k]"):
//   {"parameters": {"kappa": {"value", "se", "free", "at_bound"}, ...}, "residuals", "rmse", "r_squared",
//    "initial_cost", "final_cost", "iterations", "converged", "message"}
// Parameters are keyed by name (the web page and docs/study.md read fit.forms[k].parameters.<name>); se is
// null where the standard error is infinite (J^T J singular).
#include <nlohmann/json.hpp>

#include "pbm/fit_report.hpp"

namespace millkin::pbm {

nlohmann::json parameter_json(const FittedParameter& parameter);
nlohmann::json fit_report_json(const FitReport& report);

}  // namespace millkin::pbm
