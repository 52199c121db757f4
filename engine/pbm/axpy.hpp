#pragma once
// y[i] += a x[i], i < n: the inner loop of the general-b product and forward substitution (O(N^2) per
// right-hand side and per Newton solve). Compiled twice, for the portable baseline and for AVX2, and picked
// at run time (GCC target_clones), so the portable build still uses the wider vectors where the CPU has them.
// Element-wise mul and add only (no FMA contraction, no reordering), so both versions give identical results.
#include <cstddef>

namespace millkin::pbm {

void axpy(std::ptrdiff_t n, double a, const double* x, double* y);

// y[i] += a[0] x0[i], then += a[1] x1[i], += a[2] x2[i], += a[3] x3[i]: four axpys in one pass over y, each
// element's adds in the same order as four calls of axpy (so the same bits), y loaded and stored once instead of
// four times.
void axpy4(std::ptrdiff_t n, const double a[4], const double* x0, const double* x1, const double* x2, const double* x3,
           double* y);

}  // namespace millkin::pbm
