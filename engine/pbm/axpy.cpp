#include "pbm/axpy.hpp"

namespace millkin::pbm {

#if defined(__GNUC__) && defined(__x86_64__) && !defined(__clang__)
__attribute__((target_clones("avx2", "default")))
#endif
void axpy(std::ptrdiff_t n, double a, const double* __restrict x, double* __restrict y) {
  for (std::ptrdiff_t i = 0; i < n; ++i) y[i] += a * x[i];
}

}  // namespace millkin::pbm
