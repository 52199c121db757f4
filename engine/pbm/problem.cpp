#include "pbm/problem.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "pbm/breakage_distribution.hpp"

namespace millkin::pbm {

Problem make_problem(SizeGrid grid, Eigen::VectorXd S, Eigen::MatrixXd b, std::shared_ptr<const EffectivenessFactor> F,
                     Eigen::VectorXd m0) {
  const auto n = static_cast<Eigen::Index>(grid.size());
  if (S.size() != n || b.rows() != n || b.cols() != n || m0.size() != n)
    throw std::invalid_argument("problem: S, b and m0 must all have N = " + std::to_string(n) + " classes");
  for (Eigen::Index i = 0; i < n; ++i)
    if (!std::isfinite(S[i]) || S[i] < 0.0)
      throw std::invalid_argument("problem: S[" + std::to_string(i) + "] must be finite and >= 0");
  if (S[n - 1] != 0.0) throw std::invalid_argument("problem: the sink's rate S[N-1] must be 0");
  if (const auto issues = breakage_matrix_problems(b); !issues.empty())
    throw std::invalid_argument("problem: " + issues.front());
  for (Eigen::Index i = 0; i < n; ++i)
    if (!std::isfinite(m0[i]) || m0[i] < 0.0)
      throw std::invalid_argument("problem: m0[" + std::to_string(i) + "] must be finite and >= 0");
  const double sum = m0.sum();
  if (std::abs(sum - 1.0) > kMassRenormaliseTolerance) {
    std::ostringstream msg;
    msg.precision(12);
    msg << "problem: m0 sums to " << sum << ", must be 1 within " << kMassRenormaliseTolerance;
    throw std::invalid_argument(msg.str());
  }
  Problem p{std::move(grid), std::move(S), std::move(b), std::move(F), std::nullopt, std::move(m0)};
  p.m0_sum_as_given = sum;
  p.m0_renormalised = sum != 1.0;
  p.m0 /= sum;
  for (Eigen::Index j = 0; j + 1 < n; ++j) p.b.col(j) /= p.b.col(j).sum();
  p.b_recurrence = GeometricBreakage::detect(p.b);
  if (p.b_recurrence) p.b = p.b_recurrence->matrix();  // the dense and the O(N) paths then share one b
  return p;
}

}  // namespace millkin::pbm
