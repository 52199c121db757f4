// The AVX2 power of the portable build (pbm/power_avx2.hpp) against Eigen's own path, which the build takes
// on CPUs without AVX2: both must give the same F bit for bit, or results would depend on the CPU.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>

#include "pbm/power_avx2.hpp"

namespace millkin::pbm {
namespace {

TEST(PowerAvx2, MatchesEigensPortablePathBitForBitAtEveryLengthAndExponent) {
  if (!avx2_power_available()) GTEST_SKIP() << "this build or CPU has no AVX2 power; Eigen's path is the only one";
  std::mt19937_64 rng(12);
  std::uniform_real_distribution<double> exponent(-12.0, 3.0);  // s from 1e-12 to 1e3, as F's weighted sums span
  int compared = 0;
  for (const double kappa : {-4.0, -1.5, -0.3, 0.0, 0.3, 0.7, 1.0, 2.5, 4.0}) {
    for (Eigen::Index n = 1; n <= 67; ++n) {
      Eigen::VectorXd s(n);
      for (Eigen::Index i = 0; i < n; ++i) s[i] = std::pow(10.0, exponent(rng));
      Eigen::VectorXd eigen_path = s, avx2_path = s;
      eigen_path.array() = (kappa * eigen_path.array().log()).exp();
      power_in_place_avx2(kappa, avx2_path.data(), n);
      for (Eigen::Index i = 0; i < n; ++i) {
        ASSERT_EQ(0, std::memcmp(&eigen_path[i], &avx2_path[i], sizeof(double)))
            << "kappa " << kappa << ", n " << n << ", i " << i << ": " << eigen_path[i] << " vs " << avx2_path[i];
        ++compared;
      }
    }
  }
  EXPECT_EQ(compared, 9 * 67 * 68 / 2);
}

TEST(PowerAvx2, AgreesWithStdPowToAFewUlp) {
  // Whichever path runs, F = exp(kappa ln s) = s^kappa as std::pow gives it, within the error of that form: ln s
  // rounded to an ulp is amplified by |kappa ln s| in the exponent, so (4 + |kappa ln s|) ulp relative.
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> exponent(-12.0, 3.0);
  Eigen::VectorXd s(41);
  for (Eigen::Index i = 0; i < s.size(); ++i) s[i] = std::pow(10.0, exponent(rng));
  for (const double kappa : {-4.0, -0.5, 0.7, 2.0}) {
    Eigen::VectorXd F = s;
    power_in_place_avx2(kappa, F.data(), F.size());
    for (Eigen::Index i = 0; i < s.size(); ++i) {
      const double expected = std::pow(s[i], kappa);
      const double ulps = 4.0 + std::abs(kappa * std::log(s[i]));
      EXPECT_NEAR(F[i], expected, ulps * std::numeric_limits<double>::epsilon() * std::abs(expected)) << kappa << " " << s[i];
    }
  }
}

}  // namespace
}  // namespace millkin::pbm
