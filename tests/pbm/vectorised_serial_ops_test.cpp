// CVODE's vector ops as millkin installs them (pbm/vectorised_serial_ops.hpp): each element-wise op gives, bit for
// bit, the one IEEE expression per element that plain baseline code gives (so the AVX2 clone that runs on this CPU
// fuses nothing and reorders nothing), in place too; the norms agree with a long-double sum to round-off.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>
#include <vector>

#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>

#include "pbm/vectorised_serial_ops.hpp"

namespace {

using millkin::pbm::use_vectorised_serial_ops;

struct Vectors {
  SUNContext context = nullptr;
  std::vector<N_Vector> v;
  Vectors(sunindextype n, int count, std::mt19937& rng) {
    SUNContext_Create(nullptr, &context);
    std::uniform_real_distribution<double> value(-3.0, 3.0);
    for (int k = 0; k < count; ++k) {
      N_Vector x = N_VNew_Serial(n, context);
      use_vectorised_serial_ops(x);
      for (sunindextype i = 0; i < n; ++i) NV_Ith_S(x, i) = value(rng);
      v.push_back(x);
    }
  }
  ~Vectors() {
    for (N_Vector x : v) N_VDestroy(x);
    SUNContext_Free(&context);
  }
  std::vector<double> copy(int k) const { return {NV_DATA_S(v[k]), NV_DATA_S(v[k]) + NV_LENGTH_S(v[k])}; }
};

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

void expect_bits(N_Vector z, const std::vector<double>& expected, const char* op, long n) {
  for (long i = 0; i < n; ++i)
    ASSERT_TRUE(same_bits(NV_Ith_S(z, i), expected[static_cast<std::size_t>(i)]))
        << op << " at length " << n << ", element " << i << ": " << NV_Ith_S(z, i) << " vs " << expected[static_cast<std::size_t>(i)];
}

// volatile keeps the compiler from fusing or reordering the reference (this file is baseline code anyway)
double mul_add(double a, double x, double b, double y) {
  volatile double ax = a * x, by = b * y;
  return ax + by;
}

TEST(VectorisedSerialOps, ElementWiseOpsGiveThePlainExpressionBitForBitAtEveryLength) {
  std::mt19937 rng(20261225);
  for (long n = 1; n <= 67; ++n) {
    Vectors w(n, 3, rng);
    const auto x = w.copy(0), y = w.copy(1);
    std::vector<double> e(static_cast<std::size_t>(n));
    const double a = 0.731, b = -1.29;
    auto each = [&](auto f) {
      for (long i = 0; i < n; ++i) e[static_cast<std::size_t>(i)] = f(static_cast<std::size_t>(i));
    };
    N_VLinearSum(a, w.v[0], b, w.v[1], w.v[2]);
    each([&](std::size_t i) { return mul_add(a, x[i], b, y[i]); });
    expect_bits(w.v[2], e, "N_VLinearSum", n);
    N_VLinearSum(a, w.v[0], a, w.v[1], w.v[2]);  // a == b: SUNDIALS' own op would take a (x + y) here
    each([&](std::size_t i) { return mul_add(a, x[i], a, y[i]); });
    expect_bits(w.v[2], e, "N_VLinearSum a == b", n);
    N_VConst(2.5, w.v[2]);
    each([&](std::size_t) { return 2.5; });
    expect_bits(w.v[2], e, "N_VConst", n);
    N_VProd(w.v[0], w.v[1], w.v[2]);
    each([&](std::size_t i) { volatile double p = x[i] * y[i]; return p; });
    expect_bits(w.v[2], e, "N_VProd", n);
    N_VDiv(w.v[0], w.v[1], w.v[2]);
    each([&](std::size_t i) { volatile double q = x[i] / y[i]; return q; });
    expect_bits(w.v[2], e, "N_VDiv", n);
    N_VScale(-0.37, w.v[0], w.v[2]);
    each([&](std::size_t i) { volatile double s = -0.37 * x[i]; return s; });
    expect_bits(w.v[2], e, "N_VScale", n);
    N_VAbs(w.v[0], w.v[2]);
    each([&](std::size_t i) { return std::fabs(x[i]); });
    expect_bits(w.v[2], e, "N_VAbs", n);
    N_VInv(w.v[0], w.v[2]);
    each([&](std::size_t i) { volatile double r = 1.0 / x[i]; return r; });
    expect_bits(w.v[2], e, "N_VInv", n);
    N_VAddConst(w.v[0], 0.125, w.v[2]);
    each([&](std::size_t i) { volatile double s = x[i] + 0.125; return s; });
    expect_bits(w.v[2], e, "N_VAddConst", n);
  }
}

TEST(VectorisedSerialOps, InPlaceLinearSumReadsEachElementBeforeItWritesIt) {
  std::mt19937 rng(7);
  for (long n = 1; n <= 67; ++n) {
    Vectors w(n, 2, rng);
    const auto x = w.copy(0), y = w.copy(1);
    N_VLinearSum(1.0, w.v[0], 1.0, w.v[1], w.v[0]);  // z is x
    std::vector<double> e(static_cast<std::size_t>(n));
    for (std::size_t i = 0; i < e.size(); ++i) e[i] = mul_add(1.0, x[i], 1.0, y[i]);
    expect_bits(w.v[0], e, "N_VLinearSum in place (z = x)", n);
    N_VLinearSum(0.5, w.v[1], -2.0, w.v[0], w.v[1]);  // z is x again, the other operand order
    for (std::size_t i = 0; i < e.size(); ++i) e[i] = mul_add(0.5, y[i], -2.0, mul_add(1.0, x[i], 1.0, y[i]));
    expect_bits(w.v[1], e, "N_VLinearSum in place (z = x, second)", n);
  }
}

TEST(VectorisedSerialOps, FusedCombinationsAddTheirTermsInOrder) {
  std::mt19937 rng(11);
  for (long n = 1; n <= 41; n += 4) {
    for (int terms = 1; terms <= 6; ++terms) {
      Vectors w(n, 2 * terms + 1, rng);
      std::vector<double> c(static_cast<std::size_t>(terms));
      for (int k = 0; k < terms; ++k) c[static_cast<std::size_t>(k)] = 0.3 * (k + 1) - 0.8;
      // z = sum c_k X_k, z being X_0 (as CVODE calls it): c_0 X_0, then + c_k X_k in ascending k
      std::vector<std::vector<double>> X;
      for (int k = 0; k < terms; ++k) X.push_back(w.copy(k));
      std::vector<double> e(static_cast<std::size_t>(n));
      for (std::size_t i = 0; i < e.size(); ++i) {
        volatile double s = c[0] * X[0][i];
        for (int k = 1; k < terms; ++k) {
          volatile double t = c[static_cast<std::size_t>(k)] * X[static_cast<std::size_t>(k)][i];
          s = s + t;
        }
        e[i] = s;
      }
      N_VLinearCombination(terms, c.data(), w.v.data(), w.v[0]);
      expect_bits(w.v[0], e, "N_VLinearCombination", n);
      // Z_k = a_k x + Y_k, in place (Z_k is Y_k)
      const auto x = w.copy(terms);
      std::vector<N_Vector> Y(w.v.begin() + terms + 1, w.v.end());
      std::vector<std::vector<double>> y0;
      for (N_Vector v : Y) y0.push_back({NV_DATA_S(v), NV_DATA_S(v) + n});
      N_VScaleAddMulti(terms, c.data(), w.v[static_cast<std::size_t>(terms)], Y.data(), Y.data());
      for (int k = 0; k < terms; ++k) {
        for (std::size_t i = 0; i < e.size(); ++i)
          e[i] = mul_add(c[static_cast<std::size_t>(k)], x[i], 1.0, y0[static_cast<std::size_t>(k)][i]);
        expect_bits(Y[static_cast<std::size_t>(k)], e, "N_VScaleAddMulti", n);
      }
    }
  }
}

TEST(VectorisedSerialOps, NormsAgreeWithALongDoubleSumToRoundOff) {
  std::mt19937 rng(3);
  for (long n = 1; n <= 67; ++n) {
    Vectors w(n, 2, rng);
    const auto x = w.copy(0), y = w.copy(1);
    long double sq = 0.0L;
    double max_abs = 0.0;
    for (std::size_t i = 0; i < x.size(); ++i) {
      sq += static_cast<long double>(x[i] * y[i]) * static_cast<long double>(x[i] * y[i]);
      max_abs = std::max(max_abs, std::fabs(x[i]));
    }
    EXPECT_EQ(N_VMaxNorm(w.v[0]), max_abs);
    EXPECT_NEAR(N_VWSqrSumLocal(w.v[0], w.v[1]), static_cast<double>(sq), 1e-14 * static_cast<double>(sq));
    const double wrms = std::sqrt(static_cast<double>(sq) / static_cast<double>(n));
    EXPECT_NEAR(N_VWrmsNorm(w.v[0], w.v[1]), wrms, 1e-14 * wrms);
  }
}

}  // namespace
