#include "pbm/vectorised_serial_ops.hpp"

#include <cmath>
#include <cstddef>

#include <Eigen/Dense>

#include "common/avx2_clone.hpp"

namespace millkin::pbm {

namespace {

using Vector = Eigen::Map<Eigen::ArrayXd>;

Vector array(N_Vector v) { return {NV_DATA_S(v), static_cast<Eigen::Index>(NV_LENGTH_S(v))}; }  // macros: no library call

// Element-wise ops are plain loops with an AVX2 clone (avx2_clone.hpp: the same results on any CPU): at N = 30
// CVODE calls them ~19 + 2 times a step and Eigen's two-wide SSE2 code of the portable build took ~170
// instructions a call (callgrind, docs/pbm.md). Each element gets one IEEE operation (no FMA to fuse), so
// every clone gives the same bits; only the reductions stay in Eigen, where the order of the sums matters.

double* data(N_Vector v) { return NV_DATA_S(v); }
std::ptrdiff_t length(N_Vector v) { return static_cast<std::ptrdiff_t>(NV_LENGTH_S(v)); }

// z may be x or y (CVODE calls it in place): element i reads x[i] and y[i] before it writes z[i].
MILLKIN_AVX2_CLONE void linear_sum_loop(std::ptrdiff_t n, double a, const double* x, double b, const double* y, double* z) {
  for (std::ptrdiff_t i = 0; i < n; ++i) z[i] = a * x[i] + b * y[i];
}
MILLKIN_AVX2_CLONE void scale_loop(std::ptrdiff_t n, double c, const double* x, double* z) {
  for (std::ptrdiff_t i = 0; i < n; ++i) z[i] = c * x[i];
}
MILLKIN_AVX2_CLONE void product_loop(std::ptrdiff_t n, const double* x, const double* y, double* z) {
  for (std::ptrdiff_t i = 0; i < n; ++i) z[i] = x[i] * y[i];
}
MILLKIN_AVX2_CLONE void constant_loop(std::ptrdiff_t n, double c, double* z) {
  for (std::ptrdiff_t i = 0; i < n; ++i) z[i] = c;
}
MILLKIN_AVX2_CLONE void quotient_loop(std::ptrdiff_t n, const double* x, const double* y, double* z) {
  for (std::ptrdiff_t i = 0; i < n; ++i) z[i] = x[i] / y[i];
}
MILLKIN_AVX2_CLONE void absolute_loop(std::ptrdiff_t n, const double* x, double* z) {
  for (std::ptrdiff_t i = 0; i < n; ++i) z[i] = std::fabs(x[i]);
}
MILLKIN_AVX2_CLONE void inverse_loop(std::ptrdiff_t n, const double* x, double* z) {
  for (std::ptrdiff_t i = 0; i < n; ++i) z[i] = 1.0 / x[i];
}
MILLKIN_AVX2_CLONE void add_constant_loop(std::ptrdiff_t n, const double* x, double b, double* z) {
  for (std::ptrdiff_t i = 0; i < n; ++i) z[i] = x[i] + b;
}
// z += c x, x never z (distinct vectors of a combination)
MILLKIN_AVX2_CLONE void add_scaled_loop(std::ptrdiff_t n, double c, const double* __restrict x, double* __restrict z) {
  for (std::ptrdiff_t i = 0; i < n; ++i) z[i] += c * x[i];
}

void linear_sum(sunrealtype a, N_Vector x, sunrealtype b, N_Vector y, N_Vector z) {
  linear_sum_loop(length(z), a, data(x), b, data(y), data(z));
}
void constant(sunrealtype c, N_Vector z) { constant_loop(length(z), c, data(z)); }
void product(N_Vector x, N_Vector y, N_Vector z) { product_loop(length(z), data(x), data(y), data(z)); }
void quotient(N_Vector x, N_Vector y, N_Vector z) { quotient_loop(length(z), data(x), data(y), data(z)); }
void scale(sunrealtype c, N_Vector x, N_Vector z) { scale_loop(length(z), c, data(x), data(z)); }
void absolute(N_Vector x, N_Vector z) { absolute_loop(length(z), data(x), data(z)); }
void inverse(N_Vector x, N_Vector z) { inverse_loop(length(z), data(x), data(z)); }
void add_constant(N_Vector x, sunrealtype b, N_Vector z) { add_constant_loop(length(z), data(x), b, data(z)); }
sunrealtype max_norm(N_Vector x) { return array(x).abs().maxCoeff(); }
sunrealtype weighted_square_sum(N_Vector x, N_Vector w) { return (array(x) * array(w)).square().sum(); }
sunrealtype wrms_norm(N_Vector x, N_Vector w) {
  return std::sqrt(weighted_square_sum(x, w) / static_cast<double>(NV_LENGTH_S(x)));
}

// z = sum_i c_i X_i; z may be X_0 (as in SUNDIALS' own implementation, never another X_i).
int linear_combination(int n, sunrealtype* c, N_Vector* X, N_Vector z) {
  const std::ptrdiff_t len = length(z);
  scale_loop(len, c[0], data(X[0]), data(z));
  for (int i = 1; i < n; ++i) add_scaled_loop(len, c[i], data(X[i]), data(z));
  return 0;
}

// Z_i = a_i x + Y_i; Z_i may be Y_i.
int scale_add_multi(int n, sunrealtype* a, N_Vector x, N_Vector* Y, N_Vector* Z) {
  const std::ptrdiff_t len = length(x);
  for (int i = 0; i < n; ++i) linear_sum_loop(len, a[i], data(x), 1.0, data(Y[i]), data(Z[i]));
  return 0;
}

}  // namespace

void use_vectorised_serial_ops(N_Vector v) {
  N_Vector_Ops ops = v->ops;
  ops->nvlinearsum = linear_sum;
  ops->nvconst = constant;
  ops->nvprod = product;
  ops->nvdiv = quotient;
  ops->nvscale = scale;
  ops->nvabs = absolute;
  ops->nvinv = inverse;
  ops->nvaddconst = add_constant;
  ops->nvmaxnorm = max_norm;
  ops->nvwrmsnorm = wrms_norm;
  ops->nvwsqrsumlocal = weighted_square_sum;
  ops->nvlinearcombination = linear_combination;
  ops->nvscaleaddmulti = scale_add_multi;
}

}  // namespace millkin::pbm
