#pragma once
// Tabulated effectiveness factor: F vectors known at a set of bed compositions (from DEM, issue 4) and
// interpolated in between. Two interpolations, chosen by the caller:
//
//  * InverseDistance (general compositions): Shepard interpolation in composition space,
//      F_i(m) = sum_p w_p F_{p,i} / sum_p w_p,   w_p = |m - c_p|^(-power)   (Euclidean norm, power > 1)
//    exact at the table points, bounded by the table values, with an analytic Jacobian. Away from the
//    table it tends to the mean of the nearest points; it has flat spots at the nodes (gradient 0).
//  * FinesFraction (binary beds): the points are ordered by the fines fraction
//      phi(m) = sum_{q >= fines_class} m_q
//    and F is interpolated linearly in phi between neighbouring points, held constant outside the range.
//    This is how a binary sweep (coarse class + fines, fines fraction 0 -> 1) is used in a PBM where mass
//    spreads over every class: only the mass below the boundary matters.
#include <vector>

#include "pbm/effectiveness_factor.hpp"

namespace millkin::pbm {

struct TabulatedPoint {
  std::vector<double> composition;  // m at which F was measured, N values
  std::vector<double> F;            // F_i at that composition, N values
};

class TabulatedEffectiveness final : public EffectivenessFactor {
 public:
  enum class Interpolation { InverseDistance, FinesFraction };

  // Throws std::invalid_argument when a vector has the wrong length, a value is not finite, F < 0, or (for
  // FinesFraction) two points share a fines fraction.
  TabulatedEffectiveness(std::size_t n_classes, std::vector<TabulatedPoint> points, Interpolation interpolation,
                         double power = 2.0, std::size_t fines_class = 1);
  std::string name() const override { return "table"; }
  bool is_identity() const override { return identity_; }
  bool evaluate(const Eigen::VectorXd& m, Eigen::VectorXd& F) const override;
  void jacobian(const Eigen::VectorXd& m, Eigen::MatrixXd& dF) const override;
  bool rank_one_jacobian(const Eigen::VectorXd& m, Eigen::VectorXd& a, Eigen::VectorXd& c) const override;
  double fines_fraction(const Eigen::VectorXd& m) const;

 private:
  void evaluate_inverse_distance(const Eigen::VectorXd& m, Eigen::VectorXd& F, Eigen::MatrixXd* dF) const;
  // Index k of the segment [phi_k, phi_{k+1}] holding phi, and whether phi lies outside the table.
  std::size_t segment(double phi, bool& outside) const;

  std::size_t n_;
  Interpolation interpolation_;
  double power_;
  std::size_t fines_class_;
  std::vector<Eigen::VectorXd> c_;  // compositions
  std::vector<Eigen::VectorXd> F_;  // F vectors
  std::vector<double> phi_;         // fines fractions (FinesFraction), ascending
  bool identity_ = false;
};

}  // namespace millkin::pbm
