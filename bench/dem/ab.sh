#!/usr/bin/env bash
# Two dem-bench builds on one scaling row, alternated run by run so that machine noise hits both alike;
# prints each build's minimum and median wall time and the ratio new/old of each.
#   bash bench/dem/ab.sh OLD_DEM_BENCH NEW_DEM_BENCH [K=8] [RUNS=7] [events-off]
#   threads: OMP_NUM_THREADS (default 1). K = 1, 2, 4, 8, 12, 15 gives 880 ... 198,000 particles.
set -euo pipefail
old=$1 new=$2 k=${3:-8} runs=${4:-7} ev=${5:-}
export OMP_NUM_THREADS=${OMP_NUM_THREADS:-1}
out=$(mktemp)
for _ in $(seq "$runs"); do
  "$old" tile "$k" 1 $ev | sed 's/^/old /' >>"$out"
  "$new" tile "$k" 1 $ev | sed 's/^/new /' >>"$out"
done
python3 - "$out" <<'PY'
import statistics, sys
rows = [l.split() for l in open(sys.argv[1])]
w = {v: sorted(float(r[3]) for r in rows if r[0] == v) for v in ("old", "new")}
n, t = rows[0][1], rows[0][2]
mo, mn = min(w["old"]), min(w["new"])
do, dn = statistics.median(w["old"]), statistics.median(w["new"])
print(f"{n} particles, {t} thread(s), {len(w['old'])} alternated runs each: "
      f"min old {mo:.4f} s new {mn:.4f} s (new/old {mn / mo:.3f}); median old {do:.4f} new {dn:.4f} (new/old {dn / do:.3f})")
PY
rm -f "$out"
