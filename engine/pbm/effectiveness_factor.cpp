#include "pbm/effectiveness_factor.hpp"

#include <cmath>
#include <stdexcept>

#include "pbm/power_avx2.hpp"

namespace millkin::pbm {

namespace {

Eigen::VectorXd log_sizes(const std::vector<double>& x) {
  Eigen::VectorXd lx(static_cast<Eigen::Index>(x.size()));
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (!(x[i] > 0.0)) throw std::invalid_argument("effectiveness factor: representative sizes must be > 0");
    lx[static_cast<Eigen::Index>(i)] = std::log(x[i]);
  }
  return lx;
}

// (x_{i+1}/x_i)^omega for i < N-1: the factor that carries a sum of W_iq from one class to the next.
Eigen::VectorXd neighbour_steps(const Eigen::VectorXd& log_x, double omega) {
  const Eigen::Index n = log_x.size();
  Eigen::VectorXd step = Eigen::VectorXd::Ones(n);
  for (Eigen::Index i = 0; i + 1 < n; ++i) step[i] = std::exp(omega * (log_x[i + 1] - log_x[i]));
  return step;
}

// D_i = sum_{q>i} (x_q/x_i)^omega m_q by D_i = (D_{i+1} + m_{i+1}) (x_{i+1}/x_i)^omega: O(N), never overflows.
Eigen::VectorXd finer_weighted_sums(const Eigen::VectorXd& step, const Eigen::VectorXd& m) {
  const Eigen::Index n = m.size();
  Eigen::VectorXd D = Eigen::VectorXd::Zero(n);
  for (Eigen::Index i = n - 2; i >= 0; --i) D[i] = (D[i + 1] + m[i + 1]) * step[i];
  return D;
}

// s_i = C_i + D_i (this runs at every right-hand side), D as above with the finer weights and
// C_i = sum_{q<=i} (x_q/x_i)^omega m_q by C_i = C_{i-1} / step_{i-1} + m_i with the coarser ones: O(N), never
// overflows. The two recurrences are independent chains (C's a division deep per class), so they run in one loop,
// C forwards into c, D backwards into s, their latencies overlapping; then s += c: the same operations as one
// chain after the other, so the same bits. c is kept per thread: no allocation per right-hand side.
void weighted_sums_into(const Eigen::VectorXd& step_coarser, const Eigen::VectorXd& step_finer, const Eigen::VectorXd& m,
                        Eigen::VectorXd& s) {
  thread_local Eigen::VectorXd c;
  const Eigen::Index n = m.size();
  s.resize(n);
  c.resize(n);
  s[n - 1] = 0.0;
  double C = 0.0, D = 0.0;
  for (Eigen::Index k = 0; k < n; ++k) {
    C = (k == 0 ? 0.0 : C / step_coarser[k - 1]) + m[k];
    c[k] = C;
    const Eigen::Index i = n - 2 - k;
    if (i >= 0) s[i] = D = (D + m[i + 1]) * step_finer[i];
  }
  s += c;
}

// F_i = max(s_i, floor)^kappa; true when the floor was active for some class. The power is taken as
// exp(kappa ln s) by Eigen's vectorised exp and log (agrees with std::pow to a few ulp), four wide where the CPU
// has AVX2 (power_avx2.hpp, same bits): one pow per class per right-hand side was the largest single cost of a
// step on the O(N) path (callgrind, docs/pbm.md).
// F holds s on entry (in place: no temporary).
bool floored_power_in_place(double kappa, double floor, Eigen::VectorXd& F) {
  bool floor_hit = false;
  for (Eigen::Index i = 0; i < F.size(); ++i) {
    if (!(F[i] >= floor)) {
      F[i] = floor;
      floor_hit = true;
    }
  }
  if (avx2_power_available()) power_in_place_avx2(kappa, F.data(), F.size());
  else F.array() = (kappa * F.array().log()).exp();
  return floor_hit;
}

// dF_i/dm_q = kappa s_i^(kappa-1) (x_q/x_i)^omega, omega = omega_coarser for q < i, omega_finer for q >= i
// (the diagonal weight is 1 either way); 0 where the floor is active.
void power_jacobian(const Eigen::VectorXd& s, double kappa, double floor, const Eigen::VectorXd& log_x,
                    double omega_coarser, double omega_finer, Eigen::MatrixXd& dF) {
  const Eigen::Index n = s.size();
  dF.resize(n, n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const double lead = s[i] >= floor ? kappa * std::pow(s[i], kappa - 1.0) : 0.0;
    for (Eigen::Index q = 0; q < n; ++q)
      dF(i, q) = lead * std::exp((q < i ? omega_coarser : omega_finer) * (log_x[q] - log_x[i]));
  }
}

}  // namespace

bool NoEffectiveness::evaluate(const Eigen::VectorXd& m, Eigen::VectorXd& F) const {
  F.setOnes(m.size());
  return false;
}

void NoEffectiveness::jacobian(const Eigen::VectorXd& m, Eigen::MatrixXd& dF) const {
  dF.setZero(m.size(), m.size());
}

PowerLawEffectiveness::PowerLawEffectiveness(std::vector<double> representative_sizes, double kappa, double omega,
                                             double floor)
    : log_x_(log_sizes(representative_sizes)), kappa_(kappa), omega_(omega), floor_(floor) {
  step_ = neighbour_steps(log_x_, omega_);
  log_x_ref_ = 0.5 * (log_x_[0] + log_x_[log_x_.size() - 1]);
}

Eigen::VectorXd PowerLawEffectiveness::weighted_sums(const Eigen::VectorXd& m) const {
  Eigen::VectorXd s;
  weighted_sums_into(step_, step_, m, s);
  return s;
}

bool PowerLawEffectiveness::evaluate(const Eigen::VectorXd& m, Eigen::VectorXd& F) const {
  weighted_sums_into(step_, step_, m, F);
  return floored_power_in_place(kappa_, floor_, F);
}

bool PowerLawEffectiveness::rank_one_jacobian(const Eigen::VectorXd& m, Eigen::VectorXd& a, Eigen::VectorXd& c) const {
  // dF_i/dm_q = kappa s_i^(kappa-1) (x_q/x_i)^omega = [kappa s_i^(kappa-1) (x_ref/x_i)^omega] [(x_q/x_ref)^omega]
  const double max_exponent = omega_ * 0.5 * (log_x_[0] - log_x_[log_x_.size() - 1]);
  if (max_exponent > 600.0) return false;  // (x/x_ref)^omega would not be representable
  const Eigen::VectorXd s = weighted_sums(m);
  const Eigen::Index n = m.size();
  a.resize(n);
  c.resize(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const double w_ref = std::exp(omega_ * (log_x_[i] - log_x_ref_));
    c[i] = w_ref;
    a[i] = s[i] >= floor_ ? kappa_ * std::pow(s[i], kappa_ - 1.0) / w_ref : 0.0;
  }
  return true;
}

void PowerLawEffectiveness::jacobian(const Eigen::VectorXd& m, Eigen::MatrixXd& dF) const {
  power_jacobian(weighted_sums(m), kappa_, floor_, log_x_, omega_, omega_, dF);
}

SplitPowerLawEffectiveness::SplitPowerLawEffectiveness(std::vector<double> representative_sizes, double kappa,
                                                       double omega_a, double omega_d, double floor)
    : log_x_(log_sizes(representative_sizes)), kappa_(kappa), omega_a_(omega_a), omega_d_(omega_d), floor_(floor) {
  step_a_ = neighbour_steps(log_x_, omega_a_);
  step_d_ = neighbour_steps(log_x_, omega_d_);
}

Eigen::VectorXd SplitPowerLawEffectiveness::weighted_sums(const Eigen::VectorXd& m) const {
  Eigen::VectorXd s;
  weighted_sums_into(step_a_, step_d_, m, s);
  return s;
}

bool SplitPowerLawEffectiveness::evaluate(const Eigen::VectorXd& m, Eigen::VectorXd& F) const {
  weighted_sums_into(step_a_, step_d_, m, F);
  return floored_power_in_place(kappa_, floor_, F);
}

void SplitPowerLawEffectiveness::jacobian(const Eigen::VectorXd& m, Eigen::MatrixXd& dF) const {
  power_jacobian(weighted_sums(m), kappa_, floor_, log_x_, omega_a_, omega_d_, dF);
}

SaturatingEffectiveness::SaturatingEffectiveness(std::vector<double> representative_sizes, double kappa, double omega,
                                                 double floor)
    : log_x_(log_sizes(representative_sizes)), kappa_(kappa), omega_(omega), floor_(floor) {
  step_ = neighbour_steps(log_x_, omega_);
}

Eigen::VectorXd SaturatingEffectiveness::finer_sums(const Eigen::VectorXd& m) const {
  return finer_weighted_sums(step_, m);
}

bool SaturatingEffectiveness::evaluate(const Eigen::VectorXd& m, Eigen::VectorXd& F) const {
  const Eigen::VectorXd D = finer_sums(m);
  F.resize(m.size());
  bool floor_hit = false;
  for (Eigen::Index i = 0; i < m.size(); ++i) {
    double denominator = 1.0 + kappa_ * D[i];
    if (!(denominator >= floor_)) {
      denominator = floor_;
      floor_hit = true;
    }
    F[i] = 1.0 / denominator;
  }
  return floor_hit;
}

void SaturatingEffectiveness::jacobian(const Eigen::VectorXd& m, Eigen::MatrixXd& dF) const {
  const Eigen::VectorXd D = finer_sums(m);
  const Eigen::Index n = m.size();
  dF.setZero(n, n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const double denominator = 1.0 + kappa_ * D[i];
    if (!(denominator >= floor_)) continue;
    const double lead = -kappa_ / (denominator * denominator);
    for (Eigen::Index q = i + 1; q < n; ++q) dF(i, q) = lead * std::exp(omega_ * (log_x_[q] - log_x_[i]));
  }
}

}  // namespace millkin::pbm
