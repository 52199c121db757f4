// The general-b product and Newton substitution take four columns of b per pass (axpy4); each element must still
// get its columns' contributions in ascending order, so the results equal, bit for bit, the one-column-at-a-time
// loops they replaced (written out here as the reference).
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cstring>
#include <random>

#include "pbm/axpy.hpp"
#include "pbm/kinetics.hpp"
#include "pbm/problem.hpp"
#include "pbm/structured_linear_solver.hpp"

namespace millkin::pbm {
namespace {

bool same_bits(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  if (a.size() != b.size()) return false;
  // An empty vector's data() is null, which memcmp must not get even for 0 bytes (UBSan).
  return a.size() == 0 || std::memcmp(a.data(), b.data(), sizeof(double) * static_cast<std::size_t>(a.size())) == 0;
}

Problem random_lower_b(Eigen::Index n, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  // Only b is read; the rest is there because a Problem has it.
  Problem p{SizeGrid::geometric(1.0, 2.0, static_cast<std::size_t>(n)), Eigen::VectorXd::Zero(n), Eigen::MatrixXd::Zero(n, n),
            nullptr, std::nullopt, Eigen::VectorXd::Zero(n)};
  for (Eigen::Index j = 0; j < n; ++j)
    for (Eigen::Index i = j + 1; i < n; ++i) p.b(i, j) = u(rng);  // any b: the loops do not rely on its sums
  return p;
}

TEST(BlockedColumns, Axpy4IsFourAxpysBitForBit) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> g;
  for (std::ptrdiff_t n : {0, 1, 3, 4, 5, 7, 8, 31, 64, 239}) {
    Eigen::VectorXd x[4], y = Eigen::VectorXd::NullaryExpr(n, [&] { return g(rng); });
    for (auto& xi : x) xi = Eigen::VectorXd::NullaryExpr(n, [&] { return g(rng); });
    const double a[4] = {g(rng), g(rng), g(rng), g(rng)};
    Eigen::VectorXd one_by_one = y, blocked = y;
    for (int c = 0; c < 4; ++c) axpy(n, a[c], x[c].data(), one_by_one.data());
    axpy4(n, a, x[0].data(), x[1].data(), x[2].data(), x[3].data(), blocked.data());
    EXPECT_TRUE(same_bits(one_by_one, blocked)) << "n " << n;
  }
}

TEST(BlockedColumns, GeneralBProductAndNewtonSubstitutionEqualTheOneColumnLoops) {
  std::mt19937_64 rng(17);
  std::normal_distribution<double> g;
  std::uniform_real_distribution<double> u(0.0, 2.0);
  for (Eigen::Index n = 2; n <= 70; ++n) {  // a grid has at least two classes
    const Problem p = random_lower_b(n, rng);
    const Eigen::VectorXd v = Eigen::VectorXd::NullaryExpr(n, [&] { return g(rng); });
    // (b - I) v, one column at a time
    Eigen::VectorXd reference = Eigen::VectorXd::Zero(n);
    for (Eigen::Index j = 0; j + 1 < n; ++j) axpy(n - 1 - j, v[j], p.b.col(j).data() + j + 1, reference.data() + j + 1);
    reference -= v;
    EXPECT_TRUE(same_bits(apply_b_minus_identity(p, v), reference)) << "b product, n " << n;
    // (I - gamma (b - I) K) z = r by forward substitution, one column at a time
    const double gamma = u(rng);
    const Eigen::VectorXd k = Eigen::VectorXd::NullaryExpr(n, [&] { return u(rng); });
    Eigen::VectorXd expected = v, z = v;
    for (Eigen::Index j = 0; j < n; ++j) {
      expected[j] /= 1.0 + gamma * k[j];
      axpy(n - 1 - j, gamma * k[j] * expected[j], p.b.col(j).data() + j + 1, expected.data() + j + 1);
    }
    solve_newton_lower(p, gamma, k, z);
    EXPECT_TRUE(same_bits(z, expected)) << "substitution, n " << n;
  }
}

}  // namespace
}  // namespace millkin::pbm
