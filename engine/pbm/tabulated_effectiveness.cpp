#include "pbm/tabulated_effectiveness.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

namespace millkin::pbm {

namespace {
// Below this squared distance a composition is taken as the table point itself.
constexpr double kCoincidentSquaredDistance = 1e-28;
}  // namespace

TabulatedEffectiveness::TabulatedEffectiveness(std::size_t n_classes, std::vector<TabulatedPoint> points,
                                               Interpolation interpolation, double power, std::size_t fines_class)
    : n_(n_classes), interpolation_(interpolation), power_(power), fines_class_(fines_class) {
  if (points.empty()) throw std::invalid_argument("tabulated F: at least one point");
  if (!(power_ > 1.0)) throw std::invalid_argument("tabulated F: inverse-distance power must be > 1");
  if (interpolation_ == Interpolation::FinesFraction && (fines_class_ < 1 || fines_class_ >= n_))
    throw std::invalid_argument("tabulated F: fines class must be in [1, N-1]");
  identity_ = true;
  for (const auto& p : points) {
    if (p.composition.size() != n_ || p.F.size() != n_)
      throw std::invalid_argument("tabulated F: every composition and F vector needs N values");
    Eigen::VectorXd c = Eigen::Map<const Eigen::VectorXd>(p.composition.data(), static_cast<Eigen::Index>(n_));
    Eigen::VectorXd F = Eigen::Map<const Eigen::VectorXd>(p.F.data(), static_cast<Eigen::Index>(n_));
    if (!c.allFinite() || !F.allFinite() || (F.array() < 0.0).any())
      throw std::invalid_argument("tabulated F: values must be finite, F >= 0");
    identity_ = identity_ && (F.array() == 1.0).all();
    c_.push_back(std::move(c));
    F_.push_back(std::move(F));
  }
  if (interpolation_ == Interpolation::FinesFraction) {
    std::vector<std::size_t> order(c_.size());
    std::iota(order.begin(), order.end(), 0);
    auto phi_of = [&](std::size_t k) { return fines_fraction(c_[k]); };
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return phi_of(a) < phi_of(b); });
    std::vector<Eigen::VectorXd> c_sorted, F_sorted;
    for (std::size_t k : order) {
      const double phi = phi_of(k);
      if (!phi_.empty() && phi - phi_.back() < 1e-12)
        throw std::invalid_argument("tabulated F: two points share the same fines fraction");
      phi_.push_back(phi);
      c_sorted.push_back(c_[k]);
      F_sorted.push_back(F_[k]);
    }
    c_ = std::move(c_sorted);
    F_ = std::move(F_sorted);
  }
}

double TabulatedEffectiveness::fines_fraction(const Eigen::VectorXd& m) const {
  const auto first = static_cast<Eigen::Index>(fines_class_);
  return m.tail(m.size() - first).sum();
}

std::size_t TabulatedEffectiveness::segment(double phi, bool& outside) const {
  outside = phi_.size() < 2 || phi <= phi_.front() || phi >= phi_.back();
  if (phi_.size() < 2 || phi <= phi_.front()) return 0;
  if (phi >= phi_.back()) return phi_.size() - 2;
  const auto it = std::upper_bound(phi_.begin(), phi_.end(), phi);
  return static_cast<std::size_t>(it - phi_.begin()) - 1;
}

void TabulatedEffectiveness::evaluate_inverse_distance(const Eigen::VectorXd& m, Eigen::VectorXd& F,
                                                       Eigen::MatrixXd* dF) const {
  const auto n = static_cast<Eigen::Index>(n_);
  std::vector<double> w(c_.size()), d2(c_.size());
  for (std::size_t p = 0; p < c_.size(); ++p) {
    d2[p] = (m - c_[p]).squaredNorm();
    if (d2[p] < kCoincidentSquaredDistance) {  // on a table point: its value, gradient 0 (Shepard, power > 1)
      F = F_[p];
      if (dF) dF->setZero(n, n);
      return;
    }
    w[p] = std::pow(d2[p], -0.5 * power_);
  }
  const double wsum = std::accumulate(w.begin(), w.end(), 0.0);
  F.setZero(n);
  for (std::size_t p = 0; p < c_.size(); ++p) F += (w[p] / wsum) * F_[p];
  if (!dF) return;
  // dw_p/dm_q = -power w_p (m_q - c_pq) / d_p^2;  dF_i/dm_q = sum_p dw_p/dm_q (F_pi - F_i) / sum_p w_p
  dF->setZero(n, n);
  for (std::size_t p = 0; p < c_.size(); ++p) {
    const Eigen::VectorXd dw = (-power_ * w[p] / d2[p]) * (m - c_[p]);
    *dF += ((F_[p] - F) / wsum) * dw.transpose();
  }
}

bool TabulatedEffectiveness::evaluate(const Eigen::VectorXd& m, Eigen::VectorXd& F) const {
  if (interpolation_ == Interpolation::InverseDistance) {
    evaluate_inverse_distance(m, F, nullptr);
    return false;
  }
  if (F_.size() == 1) {
    F = F_[0];
    return false;
  }
  const double phi = fines_fraction(m);
  bool outside = false;
  const std::size_t k = segment(phi, outside);
  const double t = std::clamp((phi - phi_[k]) / (phi_[k + 1] - phi_[k]), 0.0, 1.0);
  F = (1.0 - t) * F_[k] + t * F_[k + 1];
  return false;
}

bool TabulatedEffectiveness::rank_one_jacobian(const Eigen::VectorXd& m, Eigen::VectorXd& a,
                                               Eigen::VectorXd& c) const {
  if (interpolation_ != Interpolation::FinesFraction) return false;
  // F depends on m only through phi = sum_{q >= fines_class} m_q: dF = (dF/dphi) 1_{q >= fines}^T.
  const auto n = static_cast<Eigen::Index>(n_);
  c.setZero(n);
  c.tail(n - static_cast<Eigen::Index>(fines_class_)).setOnes();
  bool outside = false;
  const std::size_t k = F_.size() == 1 ? 0 : segment(fines_fraction(m), outside);
  if (F_.size() == 1 || outside) a.setZero(n);
  else a = (F_[k + 1] - F_[k]) / (phi_[k + 1] - phi_[k]);
  return true;
}

void TabulatedEffectiveness::jacobian(const Eigen::VectorXd& m, Eigen::MatrixXd& dF) const {
  if (interpolation_ == Interpolation::InverseDistance) {
    Eigen::VectorXd F;
    evaluate_inverse_distance(m, F, &dF);
    return;
  }
  Eigen::VectorXd a, c;
  rank_one_jacobian(m, a, c);
  dF = a * c.transpose();
}

}  // namespace millkin::pbm
