// The power laws' weighted sums s_i = C_i + D_i run their two recurrences interleaved in one loop
// (effectiveness_factor.cpp); each must still get exactly the operations of one chain after the other, written
// out here as the reference, so F does not move by a bit.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstring>
#include <random>
#include <vector>

#include "pbm/effectiveness_factor.hpp"

namespace millkin::pbm {
namespace {

// D backwards (finer neighbours), then C forwards (coarser ones) added in place, as the loops were.
Eigen::VectorXd one_chain_after_the_other(const std::vector<double>& x, double omega_coarser, double omega_finer,
                                          const Eigen::VectorXd& m) {
  const Eigen::Index n = m.size();
  auto steps = [&](double omega) {
    Eigen::VectorXd step = Eigen::VectorXd::Ones(n);
    for (Eigen::Index i = 0; i + 1 < n; ++i) step[i] = std::exp(omega * (std::log(x[i + 1]) - std::log(x[i])));
    return step;
  };
  const Eigen::VectorXd sc = steps(omega_coarser), sf = steps(omega_finer);
  Eigen::VectorXd s(n);
  s[n - 1] = 0.0;
  for (Eigen::Index i = n - 2; i >= 0; --i) s[i] = (s[i + 1] + m[i + 1]) * sf[i];
  double C = 0.0;
  for (Eigen::Index i = 0; i < n; ++i) {
    C = (i == 0 ? 0.0 : C / sc[i - 1]) + m[i];
    s[i] += C;
  }
  return s;
}

bool same_bits(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), sizeof(double) * static_cast<std::size_t>(a.size())) == 0;
}

TEST(WeightedSums, InterleavedChainsEqualOneChainAfterTheOtherBitForBit) {
  std::mt19937_64 rng(29);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (Eigen::Index n = 2; n <= 41; ++n) {
    std::vector<double> x;
    for (Eigen::Index i = 0; i < n; ++i) x.push_back(4e-3 * std::pow(0.5 + 0.3 * u(rng), static_cast<double>(i)));
    Eigen::VectorXd m = Eigen::VectorXd::NullaryExpr(n, [&] { return u(rng); });
    m /= m.sum();
    for (const double omega : {0.0, 0.7, 1.0, 2.5}) {
      const PowerLawEffectiveness power(x, 0.8, omega, 1e-12);
      EXPECT_TRUE(same_bits(power.weighted_sums(m), one_chain_after_the_other(x, omega, omega, m))) << "n " << n << " omega " << omega;
      const SplitPowerLawEffectiveness split(x, 0.8, omega, 1.7, 1e-12);
      EXPECT_TRUE(same_bits(split.weighted_sums(m), one_chain_after_the_other(x, omega, 1.7, m))) << "split, n " << n;
    }
  }
}

}  // namespace
}  // namespace millkin::pbm
