#!/usr/bin/env bash
# The DEM engine's benchmarks: scaling (1k -> 200k particles, 1 and 2 threads) and speed vs accuracy
# (E softening x time-step fraction). Results to bench/out/dem/*.md. Not part of CI.
#   bash bench/dem/run.sh [scaling|accuracy|all]
set -euo pipefail
cd "$(dirname "$0")/../.."
what=${1:-all}
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j2 --target dem-bench >/dev/null
mkdir -p bench/out/dem
if [[ $what == all || $what == scaling ]]; then
  ./build/bench/dem/dem-bench scaling | tee bench/out/dem/scaling.md
fi
if [[ $what == all || $what == accuracy ]]; then
  ./build/bench/dem/dem-bench accuracy | tee bench/out/dem/accuracy.md
fi
