#include "pbm/power_avx2.hpp"

#include <cmath>

#if defined(MILLKIN_POWER_AVX2)
// This file alone is compiled with -mavx2 -mno-fma (CMakeLists.txt). It uses Eigen's Packet4d functions only:
// they exist in no other file, so no inline function compiled here for AVX2 can stand in for a baseline one.
#include <Eigen/Core>
#endif

namespace millkin::pbm {

#if defined(MILLKIN_POWER_AVX2)

bool avx2_power_available() {
  static const bool available = __builtin_cpu_supports("avx2");
  return available;
}

void power_in_place_avx2(double kappa, double* x, std::ptrdiff_t n) {
  using namespace Eigen::internal;
  const Packet4d k = pset1<Packet4d>(kappa);
  std::ptrdiff_t i = 0;
  for (; i + 4 <= n; i += 4) pstoreu(x + i, pexp(pmul(k, plog(ploadu<Packet4d>(x + i)))));
  const std::ptrdiff_t pairs_end = n - n % 2;  // Eigen's SSE2 path: packets of two, then a scalar
  if (i < pairs_end) {  // two left: one packet, its upper half padded with 1 and dropped
    alignas(32) double buffer[4] = {x[i], x[i + 1], 1.0, 1.0};
    pstore(buffer, pexp(pmul(k, plog(pload<Packet4d>(buffer)))));
    x[i] = buffer[0], x[i + 1] = buffer[1];
    i += 2;
  }
  if (i < n) x[i] = std::exp(kappa * std::log(x[i]));
}

#else

bool avx2_power_available() { return false; }
void power_in_place_avx2(double kappa, double* x, std::ptrdiff_t n) {
  for (std::ptrdiff_t i = 0; i < n; ++i) x[i] = std::exp(kappa * std::log(x[i]));
}

#endif

}  // namespace millkin::pbm
