#pragma once
// The DEM's hot loops are compiled twice, for the portable x86-64 baseline and for x86-64-v3 (AVX2 + FMA),
// and the CPU picks one when the program loads (GCC function multi-versioning, an ifunc). One binary then
// runs everywhere and still uses FMA and three-operand instructions where the CPU has them: the peers'
// impact scene runs on 21% fewer instructions (bench/dem/instructions.sh, docs/dem.md). Off when the whole build targets a CPU (MILLKIN_ARCH),
// under the sanitizers (an ifunc resolver runs before their runtime is up), and outside GCC on x86-64.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && !defined(MILLKIN_ARCH_SET) && \
    !defined(__SANITIZE_ADDRESS__)
#define MILLKIN_HOT_LOOP __attribute__((target_clones("arch=x86-64-v3", "default")))
#else
#define MILLKIN_HOT_LOOP
#endif
