#!/usr/bin/env bash
# Two millkin-run builds side by side on one dem-impact scene: are the trajectories bit-identical
# (dt, steps, history, ball, aggregates), and the impact phase's wall time, median of N runs each, alternating.
#   bash bench/dem/compare_builds.sh OLD_MILLKIN_RUN NEW_MILLKIN_RUN [SCENE.json] [N]
# Build the old one from a worktree, e.g. git worktree add /tmp/old REV && cmake -S /tmp/old -B /tmp/old/build
# -DMILLKIN_BUILD_TESTS=OFF -DMILLKIN_BUILD_BENCH=OFF && make -C /tmp/old/build millkin-run.
set -euo pipefail
old=$1 new=$2 scene=${3:-examples/dem-impact-small.json} n=${4:-5}
out=$(mktemp -d)
for i in $(seq "$n"); do
  for v in old new; do
    bin=$old; [[ $v == new ]] && bin=$new
    MILLKIN_DATA_DIR="$out/data-$v" OMP_NUM_THREADS=1 "$bin" dem-impact "$scene" --json "$out/$v-$i.json" --quiet >/dev/null
  done
done
python3 - "$out" "$n" <<'PY'
import json, statistics, sys
out, n = sys.argv[1], int(sys.argv[2])
load = lambda v, i: json.load(open(f"{out}/{v}-{i}.json"))
a, b = load("old", 1), load("new", 1)
same = all(a.get(k) == b.get(k) for k in ["dt", "steps", "history", "ball", "aggregates", "events", "max_particle_ke"])
print("trajectories bit-identical:", same)
med = {v: statistics.median(load(v, i)["performance"]["wall_s"] for i in range(1, n + 1)) for v in ["old", "new"]}
print(f"impact wall, median of {n}: old {med['old']:.4f} s, new {med['new']:.4f} s, new/old {med['new'] / med['old']:.3f}")
PY
rm -rf "$out"
