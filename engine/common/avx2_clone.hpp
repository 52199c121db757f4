#pragma once
// MILLKIN_AVX2_CLONE: compile a plain loop twice, for the portable baseline and for AVX2 without FMA, the CPU
// picking one when the program loads (GCC function multi-versioning). Without FMA each element gets the same
// multiplies and adds in the same order in both versions, so the results do not depend on the CPU. Off outside
// GCC on x86-64 and under AddressSanitizer (the ifunc resolver runs before its runtime is up; dem/hot_loop.hpp).
#if defined(__GNUC__) && defined(__x86_64__) && !defined(__clang__) && !defined(__SANITIZE_ADDRESS__)
#define MILLKIN_AVX2_CLONE __attribute__((target_clones("avx2", "default")))
#else
#define MILLKIN_AVX2_CLONE
#endif
