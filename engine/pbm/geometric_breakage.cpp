#include "pbm/geometric_breakage.hpp"

#include <algorithm>
#include <cmath>

namespace millkin::pbm {

namespace {

// Entries of column j above the sink, t(d) = b(j + 1 + d, j), d = 0 .. N-3-j.
Eigen::VectorXd above_sink(const Eigen::MatrixXd& b, Eigen::Index j) {
  const Eigen::Index n = b.rows();
  return b.col(j).segment(j + 1, std::max<Eigen::Index>(n - 2 - j, 0));
}

// X(d, k) = rho_k^d for d < rows.
Eigen::MatrixXd powers(const double* rho, int terms, Eigen::Index rows) {
  Eigen::MatrixXd X(rows, terms);
  for (int k = 0; k < terms; ++k) {
    double p = 1.0;
    for (Eigen::Index d = 0; d < rows; ++d, p *= rho[k]) X(d, k) = p;
  }
  return X;
}

// Least-squares alpha of one column (fewer entries than terms: the leading terms only, exactly).
Eigen::Vector2d fit_alpha(const Eigen::VectorXd& t, const double* rho, int terms) {
  Eigen::Vector2d alpha = Eigen::Vector2d::Zero();
  const int used = static_cast<int>(std::min<Eigen::Index>(terms, t.size()));
  if (used == 0) return alpha;
  alpha.head(used) = powers(rho, used, t.size()).colPivHouseholderQr().solve(t);
  return alpha;
}

// rho1, rho2 and a1, a2 of t(d) ~ a1 rho1^d + a2 rho2^d refined by Gauss-Newton from Prony's estimate.
// Returns false when Prony's polynomial has no two distinct real roots.
bool fit_two_rhos(const Eigen::VectorXd& t, double* rho) {
  const Eigen::Index c = t.size();
  // Prony: t(d+2) = p t(d+1) - q t(d), rho the roots of x^2 - p x + q.
  Eigen::MatrixXd P(c - 2, 2);
  P.col(0) = t.segment(1, c - 2);
  P.col(1) = -t.head(c - 2);
  const Eigen::Vector2d pq = P.colPivHouseholderQr().solve(t.tail(c - 2));
  const double disc = pq[0] * pq[0] - 4.0 * pq[1];
  if (!(disc > 0.0)) return false;
  rho[0] = 0.5 * (pq[0] + std::sqrt(disc));
  rho[1] = pq[1] / rho[0];
  Eigen::Vector2d a = fit_alpha(t, rho, 2);
  for (int iteration = 0; iteration < 20; ++iteration) {
    Eigen::MatrixXd J(c, 4);
    Eigen::VectorXd r(c);
    for (Eigen::Index d = 0; d < c; ++d) {
      const double p0 = std::pow(rho[0], static_cast<double>(d)), p1 = std::pow(rho[1], static_cast<double>(d));
      J(d, 0) = p0;
      J(d, 1) = d == 0 ? 0.0 : a[0] * static_cast<double>(d) * p0 / rho[0];
      J(d, 2) = p1;
      J(d, 3) = d == 0 ? 0.0 : a[1] * static_cast<double>(d) * p1 / rho[1];
      r[d] = t[d] - a[0] * p0 - a[1] * p1;
    }
    const Eigen::Vector4d step = J.colPivHouseholderQr().solve(r);
    if (!step.allFinite()) return false;
    a[0] += step[0];
    rho[0] += step[1];
    a[1] += step[2];
    rho[1] += step[3];
    if (std::abs(step[1]) + std::abs(step[3]) < 1e-17) break;
  }
  if (rho[0] < rho[1]) std::swap(rho[0], rho[1]);
  return std::isfinite(rho[0]) && std::isfinite(rho[1]) && rho[0] != rho[1];
}

}  // namespace

std::optional<GeometricBreakage> GeometricBreakage::detect(const Eigen::MatrixXd& b) {
  const Eigen::Index n = b.rows();
  if (n < 6 || b.cols() != n) return std::nullopt;
  const Eigen::VectorXd t0 = above_sink(b, 0);

  // Tries rho for every column: alpha by least squares, every entry above the sink within the tolerance.
  auto try_fit = [&](const double* rho, int terms) -> std::optional<GeometricBreakage> {
    for (int k = 0; k < terms; ++k)
      if (!(rho[k] > 0.0 && rho[k] < 1.0)) return std::nullopt;
    GeometricBreakage g;
    g.n_ = n;
    g.terms_ = terms;
    for (int k = 0; k < terms; ++k) g.rho_[k] = rho[k];
    g.alpha_.setZero(n - 1, 2);
    g.sink_.setZero(n - 1);
    for (Eigen::Index j = 0; j + 1 < n; ++j) {
      const Eigen::VectorXd t = above_sink(b, j);
      const Eigen::Vector2d alpha = fit_alpha(t, rho, terms);
      const Eigen::VectorXd fitted = powers(g.rho_, 2, t.size()) * alpha;
      const double largest = b.col(j).cwiseAbs().maxCoeff();
      if (t.size() > 0 && !((fitted - t).cwiseAbs().maxCoeff() <= kFitTolerance * largest)) return std::nullopt;
      g.alpha_.row(j) = alpha.transpose();
      g.sink_[j] = 1.0 - fitted.sum();  // the sink takes the rest, so the column sums to 1 at round-off
      if (!(g.sink_[j] >= 0.0)) return std::nullopt;
    }
    return g;
  };

  const double rho1 = t0.head(t0.size() - 1).dot(t0.tail(t0.size() - 1)) / t0.head(t0.size() - 1).squaredNorm();
  if (auto one = try_fit(&rho1, 1)) return one;
  double rho2[2];
  if (fit_two_rhos(t0, rho2)) return try_fit(rho2, 2);
  return std::nullopt;
}

Eigen::MatrixXd GeometricBreakage::matrix() const {
  Eigen::MatrixXd b = Eigen::MatrixXd::Zero(n_, n_);
  for (Eigen::Index j = 0; j + 1 < n_; ++j) {
    const Eigen::Index rows = n_ - 2 - j;
    if (rows > 0) b.col(j).segment(j + 1, rows) = powers(rho_, 2, rows) * alpha_.row(j).transpose();
    b(n_ - 1, j) = sink_[j];
  }
  return b;
}

void GeometricBreakage::multiply(const double* v, double* out) const {
  double a0 = 0.0, a1 = 0.0;
  out[0] = 0.0;
  for (Eigen::Index i = 1; i + 1 < n_; ++i) {
    a0 = rho_[0] * a0 + alpha_(i - 1, 0) * v[i - 1];
    a1 = rho_[1] * a1 + alpha_(i - 1, 1) * v[i - 1];
    out[i] = a0 + a1;
  }
  double sink = 0.0;
  for (Eigen::Index j = 0; j + 1 < n_; ++j) sink += sink_[j] * v[j];
  out[n_ - 1] = sink;
}

void GeometricBreakage::solve_lower(double gamma, const double* k, const double* r, double* z) const {
  // Row i: (1 + gamma k_i) z_i - gamma sum_{j<i} b_ij k_j z_j = r_i, by forward substitution.
  double a0 = 0.0, a1 = 0.0;
  z[0] = r[0] / (1.0 + gamma * k[0]);
  for (Eigen::Index i = 1; i + 1 < n_; ++i) {
    const double kz = k[i - 1] * z[i - 1];
    a0 = rho_[0] * a0 + alpha_(i - 1, 0) * kz;
    a1 = rho_[1] * a1 + alpha_(i - 1, 1) * kz;
    z[i] = (r[i] + gamma * (a0 + a1)) / (1.0 + gamma * k[i]);
  }
  double sink = 0.0;
  for (Eigen::Index j = 0; j + 1 < n_; ++j) sink += sink_[j] * k[j] * z[j];
  z[n_ - 1] = (r[n_ - 1] + gamma * sink) / (1.0 + gamma * k[n_ - 1]);
}

}  // namespace millkin::pbm
