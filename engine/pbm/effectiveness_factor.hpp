#pragma once
// Effectiveness factor F_i(m) of the non-linear PBM, k_i = S_i F_i (method.md §2.2), behind one small
// interface: the value for every class and its analytic Jacobian dF_i/dm_q. Forms here: none (LTINV), the
// two-parameter power law (default), the split power law (separate exponents for coarser and finer
// neighbours) and the saturating cushioning form; tabulated F is in
// tabulated_effectiveness.hpp.
//
// Floor guard: where a form divides by or raises to a negative power a quantity that may approach 0, that
// quantity is clamped at a floor (default kDefaultFloor) and the derivative through it is 0. evaluate()
// returns true when the floor was active for any class, so a solve can say so in its result.
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Dense>

namespace millkin::pbm {

inline constexpr double kDefaultFloor = 1e-6;

class EffectivenessFactor {
 public:
  virtual ~EffectivenessFactor() = default;
  virtual std::string name() const = 0;
  // True when F == 1 for every composition: the model is linear (LTINV) and takes the exact path.
  virtual bool is_identity() const = 0;
  // F(i) = F_i(m). Returns true when the floor guard was active for at least one class.
  virtual bool evaluate(const Eigen::VectorXd& m, Eigen::VectorXd& F) const = 0;
  // dF(i, q) = dF_i/dm_q at m (dense N x N).
  virtual void jacobian(const Eigen::VectorXd& m, Eigen::MatrixXd& dF) const = 0;
  // Forms whose Jacobian is rank one, dF = a c^T, say so here (the PBM Jacobian then costs O(N^2)).
  virtual bool rank_one_jacobian(const Eigen::VectorXd& /*m*/, Eigen::VectorXd& /*a*/, Eigen::VectorXd& /*c*/) const {
    return false;
  }
};

// F == 1: the linear time-invariant model.
class NoEffectiveness final : public EffectivenessFactor {
 public:
  explicit NoEffectiveness(std::size_t n) : n_(n) {}
  std::string name() const override { return "none"; }
  bool is_identity() const override { return true; }
  bool evaluate(const Eigen::VectorXd& m, Eigen::VectorXd& F) const override;
  void jacobian(const Eigen::VectorXd& m, Eigen::MatrixXd& dF) const override;

 private:
  std::size_t n_;
};

// Power law (method.md §2.2): s_i = sum_q (x_q/x_i)^omega m_q over all classes, F_i = max(s_i, floor)^kappa.
// W_iq = (x_q/x_i)^omega factorises, so s is computed in O(N) by two recurrences and dF is rank one.
class PowerLawEffectiveness final : public EffectivenessFactor {
 public:
  PowerLawEffectiveness(std::vector<double> representative_sizes, double kappa, double omega,
                        double floor = kDefaultFloor);
  std::string name() const override { return "power_law"; }
  bool is_identity() const override { return kappa_ == 0.0; }
  bool evaluate(const Eigen::VectorXd& m, Eigen::VectorXd& F) const override;
  void jacobian(const Eigen::VectorXd& m, Eigen::MatrixXd& dF) const override;
  bool rank_one_jacobian(const Eigen::VectorXd& m, Eigen::VectorXd& a, Eigen::VectorXd& c) const override;
  // s_i for every class (before the floor).
  Eigen::VectorXd weighted_sums(const Eigen::VectorXd& m) const;
  double kappa() const { return kappa_; }
  double omega() const { return omega_; }

 private:
  Eigen::VectorXd log_x_;
  Eigen::VectorXd step_;  // (x_{i+1}/x_i)^omega
  double log_x_ref_;      // middle of the log-size range, keeps (x/x_ref)^omega representable
  double kappa_, omega_, floor_;
};

// Split power law (an extension of method.md §2.2, docs/pbm.md): the power law with one weight exponent for
// the coarser neighbours (acceleration) and another for the finer ones (deceleration):
//   s_i = sum_{q<i} (x_q/x_i)^omega_a m_q + m_i + sum_{q>i} (x_q/x_i)^omega_d m_q,   F_i = max(s_i, floor)^kappa.
// omega_a == omega_d is the power law; a mono bed has s_i = 1, F_i = 1. As omega_a, omega_d -> 0 at fixed
// lambda_a = kappa omega_a, lambda_d = kappa omega_d (and sum m = 1) it tends to
//   F_i = exp(lambda_a sum_{q<i} m_q ln(x_q/x_i) + lambda_d sum_{q>i} m_q ln(x_q/x_i)).
// s is O(N) by the two recurrences of the power law; dF_i/dm_q = kappa s_i^(kappa-1) W_iq is rank one in each
// triangle but not overall, so no rank_one_jacobian: the CVODE Newton solve uses the dense direct solver.
class SplitPowerLawEffectiveness final : public EffectivenessFactor {
 public:
  SplitPowerLawEffectiveness(std::vector<double> representative_sizes, double kappa, double omega_a, double omega_d,
                             double floor = kDefaultFloor);
  std::string name() const override { return "split_power_law"; }
  bool is_identity() const override { return kappa_ == 0.0; }
  bool evaluate(const Eigen::VectorXd& m, Eigen::VectorXd& F) const override;
  void jacobian(const Eigen::VectorXd& m, Eigen::MatrixXd& dF) const override;
  Eigen::VectorXd weighted_sums(const Eigen::VectorXd& m) const;  // s_i (before the floor)

 private:
  Eigen::VectorXd log_x_;
  Eigen::VectorXd step_a_, step_d_;  // (x_{i+1}/x_i)^omega_a, (x_{i+1}/x_i)^omega_d
  double kappa_, omega_a_, omega_d_, floor_;
};

// Saturating cushioning (method.md §2.2): F_i = 1 / (1 + kappa sum_{q>i} (x_q/x_i)^omega m_q), kappa >= 0.
// The denominator is clamped at the floor.
class SaturatingEffectiveness final : public EffectivenessFactor {
 public:
  SaturatingEffectiveness(std::vector<double> representative_sizes, double kappa, double omega,
                          double floor = kDefaultFloor);
  std::string name() const override { return "saturating"; }
  bool is_identity() const override { return kappa_ == 0.0; }
  bool evaluate(const Eigen::VectorXd& m, Eigen::VectorXd& F) const override;
  void jacobian(const Eigen::VectorXd& m, Eigen::MatrixXd& dF) const override;

 private:
  Eigen::VectorXd finer_sums(const Eigen::VectorXd& m) const;  // sum_{q>i} (x_q/x_i)^omega m_q
  Eigen::VectorXd log_x_;
  Eigen::VectorXd step_;
  double kappa_, omega_, floor_;
};

}  // namespace millkin::pbm
