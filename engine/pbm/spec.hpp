#pragma once
// The JSON spec of a "pbm" job (api/schemas/pbm.schema.json) parsed into a validated Problem, output times,
// solver options and an optional fit. Every bad field is reported at once by its JSON pointer and the limit
// it breaks (ValidationError); unknown fields are refused.
//
// Limits (the schema has the same): N in [2, kMaxClasses]; top_size in (0, 1] m; ratio in (1, 10];
// Austin A in [0, 1e15], alpha in [0, 5], mu > 0, Lambda in [0, 20]; phi in [0, 1], gamma in (0, 10],
// beta in (0, 20], delta in [-5, 5]; power-law kappa in [-4, 4], omega in [0, 3] (and omega * ln(x_1/x_N)
// <= 600 so the weights stay representable); saturating kappa in [0, 1e6]; floor in (0, 1];
// bounds [lo, hi] on F with 0 < lo <= 1 <= hi <= kMaxEffectivenessBound (any form but none);
// rtol in [1e-14, 1e-2], atol in [1e-20, 1e-2], max_steps in [1, 1e8]; 1..10000 output times in [0, 1e12].
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/validation.hpp"
#include "pbm/bounded_effectiveness.hpp"
#include "pbm/breakage_distribution.hpp"
#include "pbm/breakage_rate.hpp"
#include "pbm/effectiveness_forms.hpp"
#include "pbm/fit_batch_milling.hpp"
#include "pbm/fit_effectiveness.hpp"
#include "pbm/problem.hpp"
#include "pbm/solver.hpp"

namespace millkin::pbm {

inline constexpr std::size_t kMaxClasses = 1000;
inline constexpr std::size_t kMaxTimes = 10000;
inline constexpr double kMaxEffectivenessBound = 1e6;  // the largest F a table may give, too

struct FitSpec {
  enum class Kind { Effectiveness, BatchMilling };
  Kind kind = Kind::BatchMilling;
  int max_iterations = 100;
  // Effectiveness: observations and the initial (kappa, omega) (from /effectiveness when a power law), and the
  // scale of their residuals and sigmas (/fit/residual_scale "F" or "ln_F").
  std::vector<EffectivenessObservation> observations;
  ResidualScale residual_scale = ResidualScale::F;
  // BatchMilling: measured data and the free parameters; the initial model is the spec's own model.
  BatchMillingData data;
  std::vector<std::string> free;
};

struct PbmSpec {
  Problem problem;
  std::vector<double> times;
  SolverOptions solver;
  EffectivenessForm effectiveness_form = EffectivenessForm::None;  // effectiveness_forms.hpp
  std::optional<EffectivenessBounds> effectiveness_bounds;  // /effectiveness/bounds; problem.F is then bounded
  // Present when the spec uses the Austin forms and a power law or no F (what a batch-milling fit varies).
  std::optional<AustinModel> austin_model;
  std::optional<FitSpec> fit;
};

// Throws ValidationError (every bad field by JSON pointer) or nothing.
PbmSpec parse_pbm_spec(const nlohmann::json& spec);

// A bounds value [lo, hi] at `pointer`, validated as /effectiveness/bounds is (for specs that embed one, the
// study's). Empty, with the errors added, when invalid.
std::optional<EffectivenessBounds> parse_effectiveness_bounds(const nlohmann::json& value, const std::string& pointer,
                                                              FieldErrors& errors);

}  // namespace millkin::pbm
