#!/usr/bin/env bash
# Two pbm-bench builds on issue 12's tight case (rtol 1e-8, 61 outputs), alternated run by run so that machine
# noise hits both alike; prints each build's minimum and median CPU time per N and path, and new/old.
#   bash bench/pbm/ab.sh OLD_PBM_BENCH NEW_PBM_BENCH [RUNS=5] [SIZES=30,240]
# Build the old one from a worktree: git worktree add /tmp/old REV && cmake -S /tmp/old -B /tmp/old/build
# -DCMAKE_BUILD_TYPE=Release && make -C /tmp/old/build pbm-bench.
set -euo pipefail
old=$1 new=$2 runs=${3:-5} sizes=${4:-30,240}
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
for r in $(seq "$runs"); do
  for v in old new; do
    bin=$old; [[ $v == new ]] && bin=$new
    mkdir -p "$out/$v-$r"
    "$bin" tight "$out/$v-$r" "$sizes" >/dev/null 2>&1
  done
done
python3 - "$out" "$runs" "$sizes" <<'PY'
import json, statistics, sys
out, runs, sizes = sys.argv[1], int(sys.argv[2]), [int(n) for n in sys.argv[3].split(",")]
for n in sizes:
    for path in ("general", "geometric"):
        runs_of = lambda v: [json.load(open(f"{out}/{v}-{r}/tight_millkin_{n}.json"))[path] for r in range(1, runs + 1)]
        o, w = runs_of("old"), runs_of("new")
        co, cn = [x["cpu_s"] * 1e3 for x in o], [x["cpu_s"] * 1e3 for x in w]
        steps = {x["steps"] for x in o} | {x["steps"] for x in w}
        print(f"N = {n} {path}: {runs} alternated runs each, CPU ms min old {min(co):.3f} new {min(cn):.3f} (new/old "
              f"{min(cn) / min(co):.3f}); median old {statistics.median(co):.3f} new {statistics.median(cn):.3f} "
              f"(new/old {statistics.median(cn) / statistics.median(co):.3f}); steps {sorted(steps)}")
PY
