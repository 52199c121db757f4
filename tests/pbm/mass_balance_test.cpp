// Mass balance without the projection's help (issue 10 §6). The right-hand side dm/dt = (b - I)(k o m) conserves
// mass for any state because every column of b sums to 1 (the sink's k is 0): sum_i dm_i/dt = 0 to round-off, on
// the simplex and off it, whatever F. And a solve with positivity none, where nothing re-imposes sum m = 1, keeps
// it within the solver tolerance (BDF preserves linear invariants; the Newton corrections do too as long as the
// Jacobian's columns sum to 0).
#include <cmath>
#include <functional>
#include <random>

#include <gtest/gtest.h>

#include "pbm/bounded_effectiveness.hpp"
#include "pbm/kinetics.hpp"
#include "pbm/solver.hpp"
#include "pbm/tabulated_effectiveness.hpp"
#include "test_problems.hpp"

namespace millkin::pbm {
namespace {

constexpr std::size_t kClasses = 16;

Eigen::VectorXd uniform(std::mt19937& rng, double lo, double hi) {
  std::uniform_real_distribution<double> u(lo, hi);
  Eigen::VectorXd m(static_cast<Eigen::Index>(kClasses));
  for (auto& v : m) v = u(rng);
  return m;
}

// Every form with and without a bound that clips some classes on these states (the bounds are inside the range
// F takes for random compositions: checked below, so the bounded variants do differ from the unbounded ones).
std::vector<std::shared_ptr<const EffectivenessFactor>> every_form(const Problem& base) {
  const auto& x = base.grid.representative_sizes();
  std::vector<TabulatedPoint> points;
  std::mt19937 rng(3);
  for (int k = 0; k < 3; ++k) {
    Eigen::VectorXd c = uniform(rng, 0.0, 1.0);
    c /= c.sum();
    const Eigen::VectorXd F = uniform(rng, 0.1, 5.0);
    points.push_back({{c.data(), c.data() + kClasses}, {F.data(), F.data() + kClasses}});
  }
  std::vector<std::shared_ptr<const EffectivenessFactor>> forms = {
      std::make_shared<NoEffectiveness>(kClasses),
      std::make_shared<PowerLawEffectiveness>(x, 1.5, 1.0),
      std::make_shared<SplitPowerLawEffectiveness>(x, -2.0, 0.5, 2.0),
      std::make_shared<SaturatingEffectiveness>(x, 3.0, 1.0),
      std::make_shared<TabulatedEffectiveness>(kClasses, points, TabulatedEffectiveness::Interpolation::InverseDistance),
      std::make_shared<TabulatedEffectiveness>(kClasses, points, TabulatedEffectiveness::Interpolation::FinesFraction,
                                               2.0, 4)};
  const std::size_t unbounded = forms.size();
  for (std::size_t k = 1; k < unbounded; ++k)
    forms.push_back(std::make_shared<BoundedEffectiveness>(forms[k], EffectivenessBounds{0.7, 1.4}));
  return forms;
}

// sum_i dm_i/dt against the scale of its terms: sum_j k_j |m_j| (sum_i b_ij + 1), summed in N^2 products.
void expect_rhs_conserves_mass(const Problem& p, const Eigen::VectorXd& m, const std::string& what) {
  Eigen::VectorXd dmdt, k, F;
  pbm_rhs(p, m, dmdt);
  breakage_rates(p, m, k, F);
  const double scale = 2.0 * k.cwiseProduct(m).cwiseAbs().sum();
  ASSERT_GT(scale, 0.0);
  EXPECT_LE(std::abs(dmdt.sum()), 4.0 * kClasses * 2.2e-16 * scale) << what << ": sum dm/dt = " << dmdt.sum();
}

// The example's b with each column off by a relative 5e-13, inside breakage_matrix_problems' 1e-12: make_problem
// renormalises it, and without that the right-hand side would lose 5e-13 of the broken mass.
Problem with_nearly_normalised_b(const Problem& p) {
  Eigen::MatrixXd b = p.b;
  for (Eigen::Index j = 0; j + 1 < b.cols(); ++j) b.col(j) *= 1.0 + (j % 2 ? 5e-13 : -5e-13);
  return make_problem(p.grid, p.S, b, p.F, p.m0);
}

TEST(MassBalance, RightHandSideSumsToZeroOnRandomStatesForEveryFormBoundedOrNot) {
  const Problem base = with_nearly_normalised_b(testing::austin_problem(kClasses));
  std::mt19937 rng(42);
  int clipped_states = 0;
  for (const auto& F : every_form(base)) {
    const Problem p = testing::with_effectiveness(base, F);
    const BoundedEffectiveness* bounded = as_bounded(F.get());
    for (int trial = 0; trial < 20; ++trial) {
      Eigen::VectorXd on = uniform(rng, 0.0, 1.0);
      on /= on.sum();                                    // on the simplex
      const Eigen::VectorXd off = uniform(rng, -0.05, 2.0);  // off it: sum ~ 16, some entries negative
      for (const auto& [m, where] : {std::pair{on, "simplex"}, std::pair{off, "off the simplex"}}) {
        expect_rhs_conserves_mass(p, m, F->name() + (bounded ? " bounded" : "") + ", " + where + ", trial " +
                                            std::to_string(trial));
        if (bounded && bounded->active(m).any()) ++clipped_states;
      }
    }
  }
  EXPECT_GT(clipped_states, 100);  // the bounded forms were exercised with the bound active
}

// Non-linear solves with positivity none: |sum m - 1| stays below the solver's tolerance all along.
TEST(MassBalance, NoProjectionKeepsUnitMassWithinTheSolverTolerance) {
  const Problem base = testing::austin_problem(kClasses);
  std::vector<double> times;
  for (int k = 0; k <= 40; ++k) times.push_back(1e-2 * std::pow(1e5, k / 40.0));
  for (const double rtol : {1e-4, 1e-8})
    for (const auto& F : every_form(base)) {
      if (F->is_identity()) continue;
      SolverOptions o;
      o.positivity = Positivity::None;
      o.rtol = rtol;
      o.atol = rtol * 1e-4;
      const Solution s = solve(testing::with_effectiveness(base, F), times, o);
      const std::string what = F->name() + (as_bounded(F.get()) ? " bounded" : "") + ", rtol " + std::to_string(rtol);
      ASSERT_EQ(s.stats.method, "cvode-bdf") << what;
      EXPECT_LE(s.mass_balance_error, rtol) << what;
      // Sharper, what BDF gives when f and J conserve mass: round-off per step (measured 4e-16 .. 6e-14).
      EXPECT_LE(s.mass_balance_error, 10.0 * 2.2e-16 * static_cast<double>(s.stats.steps)) << what;
      EXPECT_GT(s.m(kClasses - 1, times.size() - 1), 0.5) << what;  // a solve that actually ground the feed
    }
}

}  // namespace
}  // namespace millkin::pbm
