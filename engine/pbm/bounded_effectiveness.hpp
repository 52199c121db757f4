#pragma once
// An optional bound on any effectiveness factor (issue 10 §5): F_i clipped to [lo, hi]. A form fitted on DEM
// beds is extrapolated by the PBM to compositions and sizes the DEM never saw (the study's runs reach F ~ 10³
// where the DEM measured 0.04–6.9); the bound keeps F inside a range the caller trusts.
//
// Where F_i is clipped its derivative is 0, so the Jacobian of the bounded form is the inner form's with those
// rows zeroed: a rank-one dF = a cᵀ stays rank one (a_i = 0 there) and keeps the structured linear solver.
// A value exactly at lo or hi is not clipped (the inner derivative is kept: the one-sided one).
#include <memory>
#include <string>

#include <Eigen/Dense>

#include "pbm/effectiveness_factor.hpp"

namespace millkin::pbm {

// lo <= 1 <= hi keeps a mono bed's F = 1 and LTINV (F == 1) unbounded. lo = 0 or hi = +inf: that side open.
struct EffectivenessBounds {
  double lo = 0.0;
  double hi = 1.0;
};

// Per class, whether the bound held F_i at lo or hi.
using BoundMask = Eigen::Array<bool, Eigen::Dynamic, 1>;

class BoundedEffectiveness final : public EffectivenessFactor {
 public:
  // Throws std::invalid_argument when inner is null or the bounds break 0 <= lo <= 1 <= hi (NaN included).
  BoundedEffectiveness(std::shared_ptr<const EffectivenessFactor> inner, EffectivenessBounds bounds);
  std::string name() const override { return inner_->name(); }
  // F == 1 stays inside every bound; [1, 1] makes any form F == 1.
  bool is_identity() const override { return inner_->is_identity() || (bounds_.lo == 1.0 && bounds_.hi == 1.0); }
  bool evaluate(const Eigen::VectorXd& m, Eigen::VectorXd& F) const override;  // the inner form's floor flag
  void jacobian(const Eigen::VectorXd& m, Eigen::MatrixXd& dF) const override;
  bool rank_one_jacobian(const Eigen::VectorXd& m, Eigen::VectorXd& a, Eigen::VectorXd& c) const override;

  BoundMask active(const Eigen::VectorXd& m) const;  // which classes are clipped at m
  const EffectivenessBounds& bounds() const { return bounds_; }
  const EffectivenessFactor& inner() const { return *inner_; }

 private:
  BoundMask clip(Eigen::VectorXd& F) const;  // clips F in place, returns where it did
  std::shared_ptr<const EffectivenessFactor> inner_;
  EffectivenessBounds bounds_;
};

// F as a BoundedEffectiveness, or null when F (possibly null) carries no bound.
const BoundedEffectiveness* as_bounded(const EffectivenessFactor* F);

}  // namespace millkin::pbm
