#pragma once
// The parametric batch-milling model the inverse problem varies (fit_batch_milling.hpp) and whose forward
// sensitivities are taken (austin_sensitivities.hpp): Austin S (A, alpha, mu, Lambda), Austin B (phi, gamma,
// beta) and the power-law F (kappa, omega; kappa = 0: LTINV) on one grid, and its nine parameters by index.
#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "pbm/bounded_effectiveness.hpp"
#include "pbm/breakage_distribution.hpp"
#include "pbm/breakage_rate.hpp"
#include "pbm/effectiveness_factor.hpp"
#include "pbm/grid.hpp"
#include "pbm/problem.hpp"

namespace millkin::pbm {

struct AustinModel {
  SizeGrid grid;
  AustinRateParams rate;
  AustinDistributionParams distribution;
  double kappa = 0.0;
  double omega = 0.0;
  double floor = kDefaultFloor;
  Eigen::VectorXd m0;
  std::optional<EffectivenessBounds> bounds{};  // on F, kept through the fit (bounded_effectiveness.hpp)

  Problem problem() const;  // throws std::invalid_argument when the parameters give no valid model
};

// The nine parameters, in the order of batch_milling_parameter_names().
enum class AustinParameter : std::size_t { A, alpha, mu, Lambda, phi, gamma, beta, kappa, omega };
inline constexpr std::size_t kAustinParameterCount = 9;
using AustinParameterValues = std::array<double, kAustinParameterCount>;

// Names accepted in a batch-milling fit's `free`: A, alpha, mu, Lambda, phi, gamma, beta, kappa, omega.
inline const std::vector<std::string>& batch_milling_parameter_names() {
  static const std::vector<std::string> names = {"A", "alpha", "mu", "Lambda", "phi", "gamma", "beta", "kappa", "omega"};
  return names;
}

AustinParameterValues parameter_values(const AustinModel& model);
AustinModel with_parameter_values(AustinModel model, const AustinParameterValues& values);

}  // namespace millkin::pbm
