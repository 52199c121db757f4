#pragma once
// Breakage distribution b_ij (method.md §2.1): mass fraction of what breaks out of class j that lands in
// class i > j. Stored as a dense N x N matrix, b(i, j) = 0 for i <= j; every column j < N-1 sums to 1.
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "pbm/grid.hpp"

namespace millkin::pbm {

inline constexpr double kColumnSumTolerance = 1e-12;

struct AustinDistributionParams {
  double phi = 0.6;    // fraction of the fine (gamma) component, for class 1 when delta != 0
  double gamma = 1.0;  // exponent of the fine component
  double beta = 3.5;   // exponent of the coarse component
  double delta = 0.0;  // 0: normalised (phi the same for every j); else phi_j = phi (u_1/u_j)^delta
};

// Austin cumulative breakage function: B = phi y^gamma + (1 - phi) y^beta, y = u_i / u_{j+1}.
double austin_cumulative_breakage(double phi, double gamma, double beta, double y);

// phi_j of the non-normalised form, phi_j = phi_1 (u_1/u_j)^delta.
double austin_phi(const AustinDistributionParams& p, const SizeGrid& grid, std::size_t j);

// b_ij = B_ij - B_{i+1,j}, with B_{N+1,j} = 0 so the sink takes the rest. Throws std::invalid_argument when
// the non-normalised phi_j leaves [0, 1] (B would not be a distribution).
Eigen::MatrixXd austin_breakage_matrix(const AustinDistributionParams& p, const SizeGrid& grid);

// The problems of a full b matrix, one message per offending column or entry (empty when valid): entries
// finite and >= 0, zero on and above the diagonal, columns j < N-1 summing to 1 within kColumnSumTolerance.
std::vector<std::string> breakage_matrix_problems(const Eigen::MatrixXd& b);

}  // namespace millkin::pbm
