#pragma once
// The breakage distribution as a recurrence, when every column is a sum of (at most) two geometric sequences in
// i - j above the sink:
//   b_ij = alpha1_j rho1^(i-j-1) + alpha2_j rho2^(i-j-1)   for j < i < N-1,   b_{N-1, j} = sink_j,
// with rho1, rho2 in (0, 1) shared by all columns. Austin's B on a geometric grid (ratio r) is of this form:
// y = u_i/u_{j+1} = r^-(i-j-1), so b_ij = phi_j (1 - r^-gamma) (r^-gamma)^(i-j-1) + (1 - phi_j)(1 - r^-beta)
// (r^-beta)^(i-j-1) above the sink (normalised or not: phi_j only scales the columns); the sink row
// B_{N-1,j} is not of the form and is kept as a vector. Then b v and the lower-triangular solves of the
// Newton systems take O(N) by two running sums A_k(i) = rho_k (A_k(i-1) + alpha_k(i-1) v(i-1)).
//
// detect() finds the structure in a given b (no parameters needed, so every source of b benefits): rho's by
// Prony's method on column 0 refined by Gauss-Newton, alpha's per column by least squares, then every entry
// above the sink checked against the fit to kFitTolerance of its column's largest entry. It refuses any other b.
#include <optional>

#include <Eigen/Dense>

namespace millkin::pbm {

class GeometricBreakage {
 public:
  // Largest |b_ij - fit_ij| accepted, relative to the largest entry of column j.
  static constexpr double kFitTolerance = 1e-13;

  // The structure of b (strictly lower triangular, columns j < N-1 summing to 1), or nothing when b does not
  // have it within kFitTolerance (or N < 6, where there is nothing to gain).
  static std::optional<GeometricBreakage> detect(const Eigen::MatrixXd& b);

  // The dense b this structure stands for; its columns j < N-1 sum to 1 at round-off (the sink takes the rest
  // of the fitted entries above it). make_problem stores it as the problem's b, so that the dense and the O(N)
  // paths use the same matrix.
  Eigen::MatrixXd matrix() const;

  // out = b v (strictly lower triangular product), O(N). out may not alias v.
  void multiply(const double* v, double* out) const;

  // Solves (I - gamma (b - I) diag(k)) z = r, O(N). z may alias r.
  void solve_lower(double gamma, const double* k, const double* r, double* z) const;

  Eigen::Index size() const { return n_; }
  int terms() const { return terms_; }  // 1 or 2 geometric sequences
  double rho(int term) const { return rho_[term]; }

 private:
  Eigen::Index n_ = 0;
  int terms_ = 0;
  double rho_[2] = {0.0, 0.0};
  Eigen::MatrixXd alpha_;  // (N-1) x 2, alpha_(j, term)
  Eigen::VectorXd sink_;   // b_{N-1, j}, j < N-1
};

}  // namespace millkin::pbm
