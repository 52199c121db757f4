#pragma once
// y[i] += a x[i], i < n: the inner loop of the general-b product and forward substitution (O(N^2) per
// right-hand side and per Newton solve). Compiled twice, for the portable baseline and for AVX2, and picked
// at run time (GCC target_clones), so the portable build still uses the wider vectors where the CPU has them.
// Element-wise mul and add only (no FMA contraction, no reordering), so both versions give identical results.
#include <cstddef>

namespace millkin::pbm {

void axpy(std::ptrdiff_t n, double a, const double* x, double* y);

}  // namespace millkin::pbm
