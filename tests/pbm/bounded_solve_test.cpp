// The PBM solved with a bound on F against exact references: where the bound holds every breaking class's F at
// lo (or hi) all along, the non-linear PBM is LTINV on a clock running at lo (hi): m(t) = m_LTINV(lo t), solved
// exactly (Reid). The result says where the bound was active.
#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include "pbm/bounded_effectiveness.hpp"
#include "pbm/solver.hpp"
#include "pbm/tabulated_effectiveness.hpp"
#include "test_problems.hpp"

namespace millkin::pbm {
namespace {

// Half the mass starts in the sink, the rest in the top class. The sink's mass never decreases, so every
// class above it always sees at least 0.5 of finer mass: that is what keeps F beyond the bound everywhere.
Problem half_in_the_sink(std::size_t n, std::shared_ptr<const EffectivenessFactor> F) {
  const Problem base = testing::austin_problem(n);
  Eigen::VectorXd m0 = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(n));
  m0[0] = 0.5;
  m0[static_cast<Eigen::Index>(n) - 1] = 0.5;
  return make_problem(base.grid, base.S, base.b, std::move(F), m0);
}

// m_LTINV(scale * t) at every t, by the exact solver.
Eigen::MatrixXd ltinv_on_scaled_clock(const Problem& p, const std::vector<double>& times, double scale) {
  const Problem linear = make_problem(p.grid, p.S, p.b, nullptr, p.m0);
  std::vector<double> scaled;
  for (double t : times) scaled.push_back(scale * t);
  const Solution exact = solve(linear, scaled);
  EXPECT_EQ(exact.stats.method.rfind("exact", 0), 0u);
  return exact.m;
}

SolverOptions tight() {
  SolverOptions o;
  o.rtol = 1e-10;
  o.atol = 1e-14;
  return o;
}

const std::vector<double> kTimes = {0.0, 0.5, 1, 2, 5, 10, 30};

TEST(BoundedSolve, LowerBoundActiveEverywhereIsLtinvAtLoTimesT) {
  // Saturating, omega 0: F_i = 1 / (1 + kappa * finer mass) <= 1 / (1 + 18 * 0.5) = 0.1 < lo = 0.2.
  const std::size_t n = 14;
  const std::vector<double> x = testing::austin_problem(n).grid.representative_sizes();
  const auto inner = std::make_shared<SaturatingEffectiveness>(x, 18.0, 0.0);
  const Problem p = half_in_the_sink(n, std::make_shared<BoundedEffectiveness>(inner, EffectivenessBounds{0.2, 5.0}));
  const Solution s = solve(p, kTimes, tight());
  ASSERT_EQ(s.stats.method, "cvode-bdf");
  EXPECT_EQ(s.stats.linear_solver, "sundials-dense");  // saturating dF is not rank one
  EXPECT_LE((s.m - ltinv_on_scaled_clock(p, kTimes, 0.2)).cwiseAbs().maxCoeff(), 1e-7);
  ASSERT_TRUE(s.bounds.has_value());
  EXPECT_EQ(s.bounds->lo, 0.2);
  EXPECT_EQ(s.bound_active_share, 1.0);
  EXPECT_TRUE(s.bound_active.topRows(n - 1).all());  // every breaking class at every output
  EXPECT_FALSE(s.bound_active(n - 1, 0));            // the sink sees no finer mass: F = 1, inside
  // Unbounded, the same problem runs at F <= 0.1: far from the bounded answer.
  const Solution free = solve(half_in_the_sink(n, inner), kTimes, tight());
  EXPECT_GT((free.m - s.m).cwiseAbs().maxCoeff(), 1e-2);
  EXPECT_FALSE(free.bounds.has_value());
  EXPECT_EQ(free.bound_active_share, 0.0);
}

TEST(BoundedSolve, LowerBoundOnARankOneTableIsLtinvAtLoTimesTOnTheStructuredSolver) {
  // Fines-fraction table, F in [0.1, 0.15] over phi in [0.5, 1] and constant outside; phi = 1 - m_0 >= 0.5 always.
  const std::size_t n = 14;
  std::vector<TabulatedPoint> points;
  for (const auto& [phi, F] : {std::pair{0.5, 0.1}, std::pair{1.0, 0.15}}) {
    std::vector<double> c(n, 0.0);
    c[0] = 1.0 - phi;
    c[n - 1] = phi;
    points.push_back({c, std::vector<double>(n, F)});
  }
  const auto inner = std::make_shared<TabulatedEffectiveness>(n, points, TabulatedEffectiveness::Interpolation::FinesFraction,
                                                              2.0, 1);
  const Problem p = half_in_the_sink(n, std::make_shared<BoundedEffectiveness>(inner, EffectivenessBounds{0.2, 5.0}));
  const Solution s = solve(p, kTimes, tight());
  EXPECT_EQ(s.stats.linear_solver, "structured");
  EXPECT_LE((s.m - ltinv_on_scaled_clock(p, kTimes, 0.2)).cwiseAbs().maxCoeff(), 1e-7);
  EXPECT_EQ(s.bound_active_share, 1.0);
}

TEST(BoundedSolve, UpperBoundActiveEverywhereIsLtinvAtHiTimesT) {
  // Split power law, kappa -4, omega_a 0, omega_d 3: coarser mass weighs 1, finer mass (x_q/x_i)^3 <= 2^-1.5 (one
  // sqrt(2) step at least), so s_i <= 1 - 0.5 (1 - 2^-1.5) = 0.68 and F_i = s_i^-4 >= 4.7 > hi = 4 above the sink.
  const std::size_t n = 14;
  const std::vector<double> x = testing::austin_problem(n).grid.representative_sizes();
  const auto inner = std::make_shared<SplitPowerLawEffectiveness>(x, -4.0, 0.0, 3.0);
  const Problem p = half_in_the_sink(n, std::make_shared<BoundedEffectiveness>(inner, EffectivenessBounds{0.5, 4.0}));
  const Solution s = solve(p, kTimes, tight());
  ASSERT_EQ(s.stats.method, "cvode-bdf");
  EXPECT_LE((s.m - ltinv_on_scaled_clock(p, kTimes, 4.0)).cwiseAbs().maxCoeff(), 1e-7);
  EXPECT_EQ(s.bound_active_share, 1.0);
  EXPECT_TRUE((s.F.topRows(n - 1).array() == 4.0).all());
}

TEST(BoundedSolve, StructuredAndDenseSolversAgreeWithTheBoundActiveOnSomeClasses) {
  // Feed in the top class: F starts at 1 everywhere it matters and the power law's acceleration of the coarse
  // classes reaches the bound part of the way; the Sherman-Morrison path (a_i = 0 where clipped) against LU.
  const Problem base = testing::austin_problem(20);
  const auto inner = testing::power_law(base, 2.0, 1.0);
  const Problem p = testing::with_effectiveness(base, std::make_shared<BoundedEffectiveness>(inner, EffectivenessBounds{0.5, 1.3}));
  SolverOptions o = tight();
  const Solution structured = solve(p, kTimes, o);
  ASSERT_EQ(structured.stats.linear_solver, "structured");
  o.linear_solver = LinearSolver::SundialsDense;
  const Solution dense = solve(p, kTimes, o);
  o.jacobian = JacobianKind::DifferenceQuotient;
  const Solution dq = solve(p, kTimes, o);
  EXPECT_LE((structured.m - dense.m).cwiseAbs().maxCoeff(), 1e-7);
  EXPECT_LE((structured.m - dq.m).cwiseAbs().maxCoeff(), 1e-7);
  EXPECT_GT(structured.bound_active_share, 0.05);
  EXPECT_LT(structured.bound_active_share, 0.95);
  EXPECT_FALSE(structured.bound_active(0, 0));  // t = 0: the feed is a mono bed, F = 1 ...
  EXPECT_TRUE(structured.bound_active(1, 0));   // ... while the empty class below it is held at hi (not counted)
  ASSERT_EQ(structured.bound_active_share_by_time.size(), kTimes.size());
  EXPECT_EQ(structured.bound_active_share_by_time[0], 0.0);
  EXPECT_GT(*std::max_element(structured.bound_active_share_by_time.begin(), structured.bound_active_share_by_time.end()),
            structured.bound_active_share);
  // Where the report says active, F sits on a bound; where it says inactive, F lies inside.
  for (Eigen::Index t = 0; t < structured.F.cols(); ++t)
    for (Eigen::Index i = 0; i < structured.F.rows(); ++i) {
      const double F = structured.F(i, t);
      if (structured.bound_active(i, t)) EXPECT_TRUE(F == 0.5 || F == 1.3) << i << ", " << t;
      else EXPECT_TRUE(F >= 0.5 && F <= 1.3) << i << ", " << t;
    }
  // The bound changes the answer: the unbounded solve differs.
  EXPECT_GT((solve(testing::with_effectiveness(base, inner), kTimes, tight()).m - structured.m).cwiseAbs().maxCoeff(),
            1e-3);
}

}  // namespace
}  // namespace millkin::pbm
