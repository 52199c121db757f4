#!/usr/bin/env bash
# The test command: installs the dependencies, builds, runs every test with ctest,
# checks the Slurm executors on a real one-node Slurm, then rebuilds under AddressSanitizer + UBSan and runs
# the unit tests and the server's integration tests again.
#   MILLKIN_SKIP_SANITIZE=1  skip the sanitizer pass (quick local runs)
#   MILLKIN_SKIP_SLURM=1     skip the real-Slurm checks (they need root)
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
jobs=$(nproc)
# ccache (installed by install-deps.sh) keyed on paths relative to this checkout, so that another clone on
# the same machine (CI's) reuses what an earlier build compiled.
if command -v ccache >/dev/null 2>&1; then
  export CMAKE_CXX_COMPILER_LAUNCHER=ccache CMAKE_C_COMPILER_LAUNCHER=ccache CCACHE_BASEDIR="$PWD" CCACHE_NOHASHDIR=1
fi

cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j"$jobs"
ctest --test-dir build --output-on-failure -j"$jobs" --timeout 900

# The Slurm executors against a real one-node Slurm started on this machine (root; slurm-wlm and munge from
# Debian, installed when absent; ~4 min): the study's impact arrays, then the server's jobs through Slurm with
# a SIGKILL of the server while they run. Each script stops its cluster, also on failure.
if [[ "${MILLKIN_SKIP_SLURM:-0}" != 1 ]]; then
  BUILD_DIR="$PWD/build" bash scripts/slurm-check.sh
  BUILD_DIR="$PWD/build" MILLKIN_SLURM_JOBS=4 bash scripts/slurm-service-check.sh
fi

if [[ "${MILLKIN_SKIP_SANITIZE:-0}" != 1 ]]; then
  cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DMILLKIN_SANITIZE=ON -DMILLKIN_BUILD_BENCH=OFF \
    -DMILLKIN_WEB=OFF -DMILLKIN_WEB_TEST=OFF >/dev/null  # only unit tests run there: no page, no browser
  cmake --build build-asan -j"$jobs"
  ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 \
    ctest --test-dir build-asan -L unit --output-on-failure -j"$jobs" --timeout 900
  # The server's integration tests too (real HTTP, real engine; ~2 min): every request path under the
  # sanitizers. Not the one-second cancel timing, which measures the engine's speed, not its memory use.
  ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 \
    ctest --test-dir build-asan --output-on-failure -j"$jobs" --timeout 900 \
    -R '^(Api|CrashRecovery|Client|EngineJobs|HostileRequests|SpecSecurity|Protocol|ResultStorage|SlowClients)\.' \
    -E 'CancelDuringSettling'
fi
