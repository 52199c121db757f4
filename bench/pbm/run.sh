#!/usr/bin/env bash
# Runs every PBM benchmark and prints markdown tables:
#   bench/pbm/run.sh [BUILD_DIR]        (default build; configures it if missing)
# Needs /usr/bin/python3 with scipy (Debian python3-scipy). Not part of CI.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
build="${1:-$root/build}"
[ -f "$build/CMakeCache.txt" ] || cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$build" -j2 --target pbm-bench pbm-fit-bench >/dev/null
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
sizes="${PBM_BENCH_SIZES:-30,60,120,240,480}"
echo "## millkin vs scipy solve_ivp(BDF), non-linear PBM (kappa 1, omega 1), rtol 1e-6, atol 1e-10"
echo
"$build/bench/pbm/pbm-bench" scaling "$out" "$sizes"
OPENBLAS_NUM_THREADS=1 /usr/bin/python3 "$here/scipy_peer.py" "$out" "$sizes"
echo
echo "## Issue 12's case: rtol 1e-8, atol 1e-12, 61 outputs (t = 0..60), general b and O(N) geometric b"
echo "(CPU-time medians, one thread each side; max |Δm| over every output against millkin at rtol 1e-12)"
echo
"$build/bench/pbm/pbm-bench" tight "$out" "$sizes"
OPENBLAS_NUM_THREADS=1 /usr/bin/python3 "$here/scipy_peer.py" tight "$out" "$sizes"
echo
echo "## Accuracy versus cost (millkin CVODE, analytic Jacobian, default linear solver)"
echo
"$build/bench/pbm/pbm-bench" accuracy
echo
echo "## Work against error over rtol (issue 12's case, 61 outputs, atol = 1e-6 rtol)"
echo
"$build/bench/pbm/pbm-bench" precision
echo
echo "## The batch-milling fit: CVODES forward sensitivities vs central differences (issue 12 §1)"
echo
"$build/bench/pbm/pbm-fit-bench" fit "$root/examples/pbm-fit.json" "${PBM_FIT_REPEATS:-5}"
"$build/bench/pbm/pbm-fit-bench" sensitivities "$root/examples/pbm-fit.json" "${PBM_FIT_REPEATS:-5}"
