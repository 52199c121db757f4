#include "pbm/exact_solver.hpp"

#include <chrono>
#include <cmath>
#include <limits>

#include <unsupported/Eigen/MatrixFunctions>

#include "pbm/kinetics.hpp"

namespace millkin::pbm {

namespace {

bool rates_well_separated(const Eigen::VectorXd& S) {
  for (Eigen::Index i = 0; i < S.size(); ++i)
    for (Eigen::Index j = 0; j < i; ++j) {
      const double scale = std::max(S[i], S[j]);
      if (std::abs(S[i] - S[j]) <= kReidMinRelativeGap * scale) return false;
    }
  return true;
}

// Reid's coefficients: a_ij (S_i - S_j) = sum_{k=j}^{i-1} b_ik S_k a_kj, a_ii = m0_i - sum_{j<i} a_ij.
Eigen::MatrixXd reid_coefficients(const Problem& p) {
  const Eigen::Index n = static_cast<Eigen::Index>(p.size());
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(n, n);
  for (Eigen::Index i = 0; i < n; ++i) {
    double off_diagonal = 0.0;
    for (Eigen::Index j = 0; j < i; ++j) {
      double sum = 0.0;
      for (Eigen::Index k = j; k < i; ++k) sum += p.b(i, k) * p.S[k] * a(k, j);
      a(i, j) = sum / (p.S[i] - p.S[j]);
      off_diagonal += a(i, j);
    }
    a(i, i) = p.m0[i] - off_diagonal;
  }
  return a;
}

// m(t) from Reid's sum; false when its rounding bound is too large to trust.
bool reid_at(const Problem& p, const Eigen::MatrixXd& a, double t, Eigen::Ref<Eigen::VectorXd> m) {
  const Eigen::Index n = a.rows();
  Eigen::VectorXd decay(n);
  for (Eigen::Index j = 0; j < n; ++j) decay[j] = std::exp(-p.S[j] * t);
  constexpr double eps = std::numeric_limits<double>::epsilon();
  for (Eigen::Index i = 0; i < n; ++i) {
    double value = 0.0, magnitude = 0.0;
    for (Eigen::Index j = 0; j <= i; ++j) {
      const double term = a(i, j) * decay[j];
      value += term;
      magnitude += std::abs(term);
    }
    if (!std::isfinite(value) || eps * static_cast<double>(i + 1) * magnitude > kReidRoundingTolerance) return false;
    m[i] = value;
  }
  return true;
}

}  // namespace

Solution solve_exact(const Problem& p, const std::vector<double>& times, const JobContext& ctx) {
  const auto start = std::chrono::steady_clock::now();
  const auto n = static_cast<Eigen::Index>(p.size());
  Solution sol;
  sol.times = times;
  sol.m.resize(n, static_cast<Eigen::Index>(times.size()));
  const bool try_reid = rates_well_separated(p.S);
  const Eigen::MatrixXd a = try_reid ? reid_coefficients(p) : Eigen::MatrixXd();
  bool used_exponential = false;
  Eigen::MatrixXd K;  // built only if Reid is not trusted somewhere
  for (std::size_t t = 0; t < times.size(); ++t) {
    ctx.throw_if_cancelled();
    auto column = sol.m.col(static_cast<Eigen::Index>(t));
    if (!try_reid || !reid_at(p, a, times[t], column)) {
      if (K.size() == 0) K = linear_rate_matrix(p);
      column = (K * times[t]).exp() * p.m0;
      used_exponential = true;
    }
    ctx.report(static_cast<double>(t + 1) / static_cast<double>(times.size()), "exact LTINV solution");
  }
  sol.stats.method = used_exponential ? "exact-matrix-exponential" : "exact-reid";
  sol.stats.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return sol;
}

}  // namespace millkin::pbm
