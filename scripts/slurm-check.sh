#!/usr/bin/env bash
# The Slurm executor against a real one-node Slurm on this machine, in one command (also run by scripts/test.sh, hence CI):
#   bash scripts/slurm-check.sh            (root; BUILD_DIR=build by default)
# 1. starts the local cluster (scripts/slurm-local-cluster.sh), 2. builds millkin-run and
# test_study_real_slurm, 3. runs tests/study/real_slurm_test.cpp (records bit for bit, failures, %a logs,
# throttle, sbatch --wait status, rejection, scancel), 4. runs examples/study-slurm-tiny.json through
# `millkin-run study` with the Slurm executor and with the local one and requires identical F tables,
# 5. stops the cluster (also on failure). Exits non-zero on any failure.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${BUILD_DIR:-$root/build}"
cluster="$root/scripts/slurm-local-cluster.sh"
work="$(mktemp -d /var/tmp/millkin-slurm-check.XXXXXX)"

finish() {
  local rc=$?
  bash "$cluster" stop || rc=1
  rm -rf "$work"
  if ((rc == 0)); then echo "slurm-check: PASS"; else echo "slurm-check: FAIL ($rc)"; fi
  exit "$rc"
}
trap finish EXIT

bash "$cluster" start
export SLURM_CONF="${MILLKIN_SLURM_DIR:-/var/tmp/millkin-slurm}/slurm.conf"

[[ -f "$build/CMakeCache.txt" ]] || cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$build" -j2 --target millkin-run test_study_real_slurm

echo "== real-Slurm executor tests"
TMPDIR="$work" "$build/tests/study/test_study_real_slurm"

echo "== tiny study: Slurm executor vs local executor"
export OMP_NUM_THREADS=1  # the array tasks run with 1 thread (cpus_per_task 1): the local run must match
export PATH="$build/engine:$PATH"  # millkin-run hands its own path to the array tasks (--slurm-millkin-run)
cd "$work"
python3 - "$root/examples/study-slurm-tiny.json" <<'EOF'
import json, sys
spec = json.load(open(sys.argv[1]))
json.dump(spec, open("slurm.json", "w"), indent=1)
spec["executor"] = {"kind": "local", "workers": 1}
json.dump(spec, open("local.json", "w"), indent=1)
EOF
# Separate bed caches: the Slurm run must settle its own packings, not read the local run's.
t0=$(date +%s.%N)
# The host's Slurm, given as millkin-run's flags (a spec names no program or directory).
MILLKIN_DATA_DIR="$work/data-slurm" millkin-run study slurm.json --json slurm-out.json --quiet \
  --slurm-sbatch sbatch --slurm-work-root "$work/slurm" >slurm-table.txt
t1=$(date +%s.%N)
MILLKIN_DATA_DIR="$work/data-local" millkin-run study local.json --json local-out.json --quiet >local-table.txt
t2=$(date +%s.%N)
cat slurm-table.txt
python3 - "$t0" "$t1" "$t2" <<'EOF'
import json, sys
t0, t1, t2 = map(float, sys.argv[1:])
slurm, local = json.load(open("slurm-out.json")), json.load(open("local-out.json"))
impacts = slurm["performance"]["impacts"]
print(f"[timing] tiny study, {impacts} impacts: Slurm executor {t1 - t0:.1f} s, local executor (1 worker) {t2 - t1:.1f} s, "
      f"difference per impact {(t1 - t0 - (t2 - t1)) / impacts:.2f} s")
# Everything but the timings must be identical: same seeds, same scenes, same single-threaded DEM.
for s in (slurm, local):
    s.pop("performance", None)
if slurm != local:
    for key in slurm:
        if slurm.get(key) != local.get(key):
            print(f"slurm-check: the Slurm and local studies differ in '{key}'")
    sys.exit(1)
beds = {b["name"]: b["F"] for b in slurm["beds"]}
print("slurm-check: Slurm and local study summaries identical (F of every bed, fit, prediction); F:", json.dumps(beds))
EOF
