#pragma once
// x[i] = exp(kappa ln x[i]) four at a time with AVX2 (Eigen's own packet exp and log), for the power-law F
// of every right-hand side: at N = 240 on the O(N) geometric-b path F's exp and log were 41 % of a step's
// instructions in the portable build, which has only Eigen's two-wide SSE2 packets (docs/pbm.md).
// Only in builds for the portable baseline on x86-64 GCC; the caller asks avx2_power_available() first.
#include <cstddef>

namespace millkin::pbm {

// True when this build has the AVX2 version and the CPU runs it.
bool avx2_power_available();

// Same per-element operations as Eigen's SSE2 packets (no FMA), so the same results bit for bit; an odd last
// element goes through std::log and std::exp as Eigen's scalar tail does.
void power_in_place_avx2(double kappa, double* x, std::ptrdiff_t n);

}  // namespace millkin::pbm
