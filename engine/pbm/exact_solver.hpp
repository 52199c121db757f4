#pragma once
// Exact solution of the linear (LTINV) PBM dm/dt = K m, K = (b - I) diag(S) lower triangular.
// Reid (1965): m_i(t) = sum_{j<=i} a_ij exp(-S_j t), the eigen-decomposition of K. Where Reid's coefficients
// are ill-conditioned (equal or near-equal rates, relative gap below kReidMinRelativeGap, or a rounding
// bound eps * sum_j |a_ij exp(-S_j t)| above kReidRoundingTolerance), the matrix exponential exp(K t) m0
// (Eigen's scaling-and-squaring Pade, unsupported/Eigen/MatrixFunctions) is used instead.
#include <vector>

#include "common/job_context.hpp"
#include "pbm/problem.hpp"
#include "pbm/solution.hpp"

namespace millkin::pbm {

inline constexpr double kReidMinRelativeGap = 1e-6;
inline constexpr double kReidRoundingTolerance = 1e-13;

// Fills times, m and stats of a Solution (F and k are added by solve()).
Solution solve_exact(const Problem& problem, const std::vector<double>& times, const JobContext& ctx);

}  // namespace millkin::pbm
