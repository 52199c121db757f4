#pragma once
// Forward sensitivities dm(t)/dp of the Austin model (austin_model.hpp) for any of its nine parameters, by
// CVODES (cvode_solver.hpp) with the analytic df/dp of the right-hand side f(m) = (b - I) g, g = S o F(m) o m, in
// the two parts of sensitivity_equations.hpp:
//   rates A, alpha, mu, Lambda:     dg = dS/dp o F o m,   S = A (x/x0)^alpha / (1 + (x/mu)^Lambda)
//   distribution phi, gamma, beta:  (db/dp) g,            db_ij = dB_ij - dB_{i+1,j}, columns summing to 0
//   effectiveness kappa, omega:     dg = S o dF/dp o m,   F_i = s_i^kappa, s_i = sum_q (x_q/x_i)^omega m_q:
//                                   dF_i/dkappa = F_i ln s_i, dF_i/domega = (kappa F_i / s_i) sum_q ln(x_q/x_i) W_iq m_q
// Where s_i is held at the floor only dF/dkappa passes (F_i = floor^kappa); where a bound clips F_i nothing
// does. At kappa = 0 (LTINV, no F in the problem) dF/dkappa = ln s is still the derivative towards kappa != 0.
#include <vector>

#include <Eigen/Dense>

#include "pbm/austin_model.hpp"
#include "pbm/cvode_solver.hpp"

namespace millkin::pbm {

class AustinRhsDerivatives final : public RhsParameterDerivatives {
 public:
  // problem: model.problem(), which must outlive this object.
  AustinRhsDerivatives(const AustinModel& model, const Problem& problem, std::vector<AustinParameter> parameters);
  std::size_t count() const override { return parameters_.size(); }
  void evaluate(const Eigen::VectorXd& m, const JacobianInner& state, Eigen::MatrixXd& dg,
                Eigen::MatrixXd& dbg) const override;
  std::vector<double> scales() const override;  // |p_j|, 1 where p_j = 0

 private:
  const Problem& problem_;
  std::vector<AustinParameter> parameters_;
  AustinParameterValues values_;
  std::vector<Eigen::VectorXd> dS_;  // per parameter: dS/dp for the rate parameters, else empty
  std::vector<Eigen::MatrixXd> db_;  // per parameter: db/dp for the distribution parameters, else empty
  PowerLawEffectiveness weights_;    // s_i at the model's omega (whatever kappa)
  Eigen::VectorXd centred_log_x_;    // ln x_i minus its mean: ln(x_q/x_i) as a difference of small numbers
  double kappa_, floor_;
  mutable Eigen::VectorXd s_, km_;   // buffers (one solve uses one object)
};

// The solution (CVODES, whatever the problem's linearity) and dm/dp_j for each parameter asked for.
SensitivitySolution solve_austin_sensitivities(const AustinModel& model, const std::vector<double>& times,
                                               const std::vector<AustinParameter>& parameters,
                                               const SolverOptions& options = {},
                                               const SensitivityOptions& sensitivity = {});

}  // namespace millkin::pbm
