#pragma once
// The validated batch-milling model (method.md §2): grid, specific rates S, breakage distribution b,
// effectiveness factor F and initial PSD m0. Build one with make_problem(), which checks every invariant the
// solvers rely on; the solvers trust a Problem.
#include <memory>
#include <optional>

#include <Eigen/Dense>

#include "pbm/effectiveness_factor.hpp"
#include "pbm/geometric_breakage.hpp"
#include "pbm/grid.hpp"

namespace millkin::pbm {

// m0 whose sum is within this of 1 is renormalised (and the problem says so); beyond it is refused.
inline constexpr double kMassRenormaliseTolerance = 1e-9;

struct Problem {
  SizeGrid grid;
  Eigen::VectorXd S;  // specific breakage rates, S(N-1) = 0
  Eigen::MatrixXd b;  // b(i, j), strictly lower triangular, columns j < N-1 sum to 1
  std::shared_ptr<const EffectivenessFactor> F;
  // b as two geometric recurrences (Austin B on a geometric grid), found by make_problem: b v and the Newton
  // solves then cost O(N). Empty: the general O(N^2) path. Clearing it keeps the same answers, slower.
  std::optional<GeometricBreakage> b_recurrence;
  Eigen::VectorXd m0;              // initial mass fractions, sum 1
  double m0_sum_as_given = 1.0;    // sum of m0 before renormalisation
  bool m0_renormalised = false;

  std::size_t size() const { return grid.size(); }
  // F == 1: LTINV, solved exactly. A power law with kappa = 0 counts as linear.
  bool is_linear() const { return !F || F->is_identity(); }
};

// Checks sizes agree, S finite and >= 0 with S_N = 0, b valid (see breakage_matrix_problems), m0 finite,
// >= 0 and summing to 1 within kMassRenormaliseTolerance; renormalises m0 and the b columns (which are
// already within 1e-12 of 1) so that mass is conserved at round-off. F null means LTINV. When b is two
// geometric sequences above the sink (geometric_breakage.hpp) it is replaced by that fit (entries move by at most
// 1e-13 of their column's largest) and b_recurrence is set.
// Throws std::invalid_argument naming the first violated condition.
Problem make_problem(SizeGrid grid, Eigen::VectorXd S, Eigen::MatrixXd b, std::shared_ptr<const EffectivenessFactor> F,
                     Eigen::VectorXd m0);

}  // namespace millkin::pbm
