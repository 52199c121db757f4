#!/usr/bin/env bash
# Two millkin-run builds side by side on one dem-impact scene: are the trajectories bit-identical (dt,
# steps, history, ball), are the records (aggregates, the event table), and if not by how much each event
# column moves; and the impact phase's wall time, median of N runs each, alternating.
#   bash bench/dem/compare_builds.sh OLD_MILLKIN_RUN NEW_MILLKIN_RUN [SCENE.json] [N]
# Build the old one from a worktree, e.g. git worktree add /tmp/old REV && cmake -S /tmp/old -B /tmp/old/build
# -DMILLKIN_BUILD_TESTS=OFF -DMILLKIN_BUILD_BENCH=OFF && make -C /tmp/old/build millkin-run.
set -euo pipefail
old=$1 new=$2 scene=${3:-examples/dem-impact-small.json} n=${4:-5}
out=$(mktemp -d)
for i in $(seq "$n"); do
  for v in old new; do
    bin=$old; [[ $v == new ]] && bin=$new
    result=(); [[ $i == 1 ]] && result=(--result "$out/$v-result.json")
    MILLKIN_DATA_DIR="$out/data-$v" OMP_NUM_THREADS=1 "$bin" dem-impact "$scene" --json "$out/$v-$i.json" "${result[@]}" --quiet >/dev/null
  done
done
python3 - "$out" "$n" "$PWD" <<'PY'
import json, statistics, sys
out, n = sys.argv[1], int(sys.argv[2])
load = lambda v, i: json.load(open(f"{out}/{v}-{i}.json"))
a, b = load("old", 1), load("new", 1)
same = all(a.get(k) == b.get(k) for k in ["dt", "steps", "history", "ball", "max_particle_ke"])
print("trajectories bit-identical:", same)
table = lambda v: next(x for x in json.load(open(f"{out}/{v}-result.json"))["arrays"] if x["name"] == "dem/events")
ta, tb = table("old"), table("new")
records = a.get("aggregates") == b.get("aggregates") and ta["values"] == tb["values"]
print("records bit-identical (aggregates, event table):", records)
if not records and len(ta["values"]) == len(tb["values"]):
    columns = ta["description"].split("columns ")[1].split(";")[0].split(",")
    k = len(columns)  # values are row-major, shape [events, k]
    pa, pb = ta["values"], tb["values"]
    worst = [max((abs(pb[r + c] - pa[r + c]) / abs(pa[r + c]) if pa[r + c] else abs(pb[r + c])) for r in range(0, len(pa), k))
             for c in range(k)]
    print("event table, max relative difference by column:", ", ".join(f"{n} {w:.2g}" for n, w in zip(columns, worst)))
if a.get("aggregates") != b.get("aggregates"):
    import subprocess
    print("aggregates:", subprocess.run([sys.executable, __import__("os").path.join(sys.argv[3], "bench/compare_json.py"),
                                         f"{out}/old-1.json", f"{out}/new-1.json", "--key", "aggregates", "--top", "3"],
                                        capture_output=True, text=True, check=True).stdout.strip())
med = {v: statistics.median(load(v, i)["performance"]["wall_s"] for i in range(1, n + 1)) for v in ["old", "new"]}
print(f"impact wall, median of {n}: old {med['old']:.4f} s, new {med['new']:.4f} s, new/old {med['new'] / med['old']:.3f}")
PY
rm -rf "$out"
