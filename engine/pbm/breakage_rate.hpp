#pragma once
// Specific breakage rates S_i (method.md §2.1): the Austin form or a table. S of the sink is always 0.
// Rates are in 1/(time unit of the job); sizes in metres.
#include <vector>

#include <Eigen/Dense>

#include "pbm/grid.hpp"

namespace millkin::pbm {

struct AustinRateParams {
  double A = 1.0;       // rate at x = x0, 1/time
  double alpha = 1.0;   // size exponent
  double mu = 0.0;      // size of the maximum (m); <= 0 means no maximum term (mu -> infinity)
  double Lambda = 3.0;  // steepness of the fall beyond mu
  double x0 = 1e-3;     // reference size, 1 mm
};

// Austin, Klimpel & Luckie (1984): S(x) = A (x/x0)^alpha / (1 + (x/mu)^Lambda).
double austin_specific_rate(const AustinRateParams& p, double x);

// S_i at the representative sizes, S_N = 0.
Eigen::VectorXd austin_rates(const AustinRateParams& p, const SizeGrid& grid);

// A table of S_i: either N values (the last must be 0) or N-1 values (the sink's 0 is appended).
// Throws std::invalid_argument on a negative, non-finite or wrongly sized table.
Eigen::VectorXd tabulated_rates(const std::vector<double>& table, const SizeGrid& grid);

}  // namespace millkin::pbm
