#include "pbm/axpy.hpp"

#include "common/avx2_clone.hpp"

namespace millkin::pbm {

MILLKIN_AVX2_CLONE
void axpy(std::ptrdiff_t n, double a, const double* __restrict x, double* __restrict y) {
  for (std::ptrdiff_t i = 0; i < n; ++i) y[i] += a * x[i];
}

MILLKIN_AVX2_CLONE
void axpy4(std::ptrdiff_t n, const double a[4], const double* __restrict x0, const double* __restrict x1,
           const double* __restrict x2, const double* __restrict x3, double* __restrict y) {
  const double a0 = a[0], a1 = a[1], a2 = a[2], a3 = a[3];
  for (std::ptrdiff_t i = 0; i < n; ++i) {
    double t = y[i];
    t += a0 * x0[i];
    t += a1 * x1[i];
    t += a2 * x2[i];
    t += a3 * x3[i];
    y[i] = t;
  }
}

}  // namespace millkin::pbm
