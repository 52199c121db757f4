// Uniform kinetics time warp (method.md §2.3): when F_i = F(t) is the same for every class,
// m(t) = m_LTINV(tau(t)) with dtau/dt = F[m_LTINV(tau)]. tau is integrated here by classical RK4 with
// fine steps on the exact LTINV solution, independently of CVODE.
#include <cmath>

#include <gtest/gtest.h>

#include "pbm/solver.hpp"
#include "test_problems.hpp"

namespace millkin::pbm {
namespace {

// F_i = 1 / (1 + c * (mass finer than the boundary class)) for every i: uniform, and it changes in time as
// fines accumulate. dF_i/dm_q = -c F^2 for q >= boundary: rank one.
class UniformCushioning final : public EffectivenessFactor {
 public:
  UniformCushioning(double c, Eigen::Index boundary) : c_(c), boundary_(boundary) {}
  std::string name() const override { return "uniform-test"; }
  bool is_identity() const override { return false; }
  double value(const Eigen::VectorXd& m) const { return 1.0 / (1.0 + c_ * m.tail(m.size() - boundary_).sum()); }
  bool evaluate(const Eigen::VectorXd& m, Eigen::VectorXd& F) const override {
    F.setConstant(m.size(), value(m));
    return false;
  }
  void jacobian(const Eigen::VectorXd& m, Eigen::MatrixXd& dF) const override {
    Eigen::VectorXd a, c;
    rank_one_jacobian(m, a, c);
    dF = a * c.transpose();
  }
  bool rank_one_jacobian(const Eigen::VectorXd& m, Eigen::VectorXd& a, Eigen::VectorXd& c) const override {
    const double F = value(m);
    a.setConstant(m.size(), -c_ * F * F);
    c.setZero(m.size());
    c.tail(m.size() - boundary_).setOnes();
    return true;
  }

 private:
  double c_;
  Eigen::Index boundary_;
};

TEST(TimeWarp, NonLinearSolverMatchesWarpedLinearSolution) {
  const Problem linear = testing::austin_problem(14);
  const auto F = std::make_shared<UniformCushioning>(3.0, 6);
  const Problem nonlinear = testing::with_effectiveness(linear, F);
  const std::vector<double> times = {0.5, 1, 2, 5, 10, 20};

  SolverOptions tight;
  tight.rtol = 1e-10;
  tight.atol = 1e-14;
  const Solution cvode = solve(nonlinear, times, tight);
  ASSERT_EQ(cvode.stats.method, "cvode-bdf");

  auto m_linear = [&](double tau) -> Eigen::VectorXd { return solve(linear, {tau}).m.col(0); };
  auto dtau = [&](double tau) { return F->value(m_linear(tau)); };
  double tau = 0.0, t = 0.0;
  const double h = 1e-3;
  Eigen::MatrixXd warped(linear.size(), static_cast<Eigen::Index>(times.size()));
  for (std::size_t k = 0; k < times.size(); ++k) {
    while (t < times[k] - 1e-12) {
      const double step = std::min(h, times[k] - t);
      const double k1 = dtau(tau), k2 = dtau(tau + 0.5 * step * k1), k3 = dtau(tau + 0.5 * step * k2),
                   k4 = dtau(tau + step * k3);
      tau += step / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4);
      t += step;
    }
    warped.col(static_cast<Eigen::Index>(k)) = m_linear(tau);
  }
  EXPECT_LE((cvode.m - warped).cwiseAbs().maxCoeff(), 1e-6);
  // The warp is not trivial: the non-linear answer is far from the LTINV one at the same t.
  EXPECT_GT((cvode.m - solve(linear, times).m).cwiseAbs().maxCoeff(), 1e-2);
}

}  // namespace
}  // namespace millkin::pbm
