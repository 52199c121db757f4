#include "pbm/bounded_effectiveness.hpp"

#include <stdexcept>

namespace millkin::pbm {

BoundedEffectiveness::BoundedEffectiveness(std::shared_ptr<const EffectivenessFactor> inner, EffectivenessBounds bounds)
    : inner_(std::move(inner)), bounds_(bounds) {
  if (!inner_) throw std::invalid_argument("bounded F: no effectiveness form to bound");
  if (!(bounds_.lo >= 0.0 && bounds_.lo <= 1.0 && bounds_.hi >= 1.0))
    throw std::invalid_argument("bounded F: the bounds must satisfy 0 <= lo <= 1 <= hi");
}

BoundMask BoundedEffectiveness::clip(Eigen::VectorXd& F) const {
  BoundMask clipped = BoundMask::Constant(F.size(), false);
  for (Eigen::Index i = 0; i < F.size(); ++i) {
    // A NaN passes through unclipped: the solver treats a non-finite right-hand side as a failed step.
    if (F[i] < bounds_.lo) {
      F[i] = bounds_.lo;
      clipped[i] = true;
    } else if (F[i] > bounds_.hi) {
      F[i] = bounds_.hi;
      clipped[i] = true;
    }
  }
  return clipped;
}

bool BoundedEffectiveness::evaluate(const Eigen::VectorXd& m, Eigen::VectorXd& F) const {
  const bool floor_hit = inner_->evaluate(m, F);
  clip(F);
  return floor_hit;
}

BoundMask BoundedEffectiveness::active(const Eigen::VectorXd& m) const {
  Eigen::VectorXd F;
  inner_->evaluate(m, F);
  return clip(F);
}

void BoundedEffectiveness::jacobian(const Eigen::VectorXd& m, Eigen::MatrixXd& dF) const {
  inner_->jacobian(m, dF);
  const BoundMask clipped = active(m);
  for (Eigen::Index i = 0; i < clipped.size(); ++i)
    if (clipped[i]) dF.row(i).setZero();
}

bool BoundedEffectiveness::rank_one_jacobian(const Eigen::VectorXd& m, Eigen::VectorXd& a, Eigen::VectorXd& c) const {
  if (!inner_->rank_one_jacobian(m, a, c)) return false;
  const BoundMask clipped = active(m);
  for (Eigen::Index i = 0; i < clipped.size(); ++i)
    if (clipped[i]) a[i] = 0.0;  // row i of a c^T
  return true;
}

const BoundedEffectiveness* as_bounded(const EffectivenessFactor* F) {
  return dynamic_cast<const BoundedEffectiveness*>(F);
}

}  // namespace millkin::pbm
