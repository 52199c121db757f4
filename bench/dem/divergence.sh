#!/usr/bin/env bash
# Where two builds' trajectories part: both millkin-run builds on one dem-impact scene (its bed cached in a
# shared data directory, so both start from the same packing), the bed's kinetic energy and the ball's
# vertical speed compared record by record. Round-off differences in a granular impact grow like chaos; this
# prints how fast (relative difference against simulated time).
#   bash bench/dem/divergence.sh OLD_MILLKIN_RUN NEW_MILLKIN_RUN [SCENE.json] [MAX_TIME_S] [SKIN]
# SKIN (optional): neighbor.skin of the scene, e.g. 0.25 as a study's scenes carry (study/dem_scene.hpp).
set -euo pipefail
old=$1 new=$2 scene=${3:-bench/study/paper-mixture-50-impact.json} max_time=${4:-0.003} skin=${5:-}
out=$(mktemp -d)
python3 - "$scene" "$out/scene.json" "$max_time" "$skin" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
s.setdefault("end", {})["max_time"] = float(sys.argv[3])
s.setdefault("record", {}).update({"event_table": False, "history_every": 100})
if sys.argv[4]:
    s["neighbor"] = {"skin": float(sys.argv[4])}
json.dump(s, open(sys.argv[2], "w"))
PY
export OMP_NUM_THREADS=1 MILLKIN_DATA_DIR=${MILLKIN_DATA_DIR:-$out/data}
# The bed first (settled once, by the old build, then read from the cache by the new one), then the impacts.
"$old" dem-impact "$out/scene.json" --json "$out/old.json" --quiet >/dev/null
"$new" dem-impact "$out/scene.json" --json "$out/new.json" --quiet >/dev/null
python3 - "$out" <<'PY'
import json, sys
a = json.load(open(f"{sys.argv[1]}/old.json"))["history"]
b = json.load(open(f"{sys.argv[1]}/new.json"))["history"]
rel = lambda u, v: abs(u - v) / max(abs(u), 1e-300)
print("| t (ms) | bed KE, relative difference | ball vz, relative difference |")
print("|---:|---:|---:|")
for q in range(0, min(len(a["t"]), len(b["t"])), 5):
    print(f"| {1e3 * a['t'][q]:.3f} | {rel(a['ke'][q], b['ke'][q]):.2e} | {rel(a['ball_vz'][q], b['ball_vz'][q]):.2e} |")
PY
rm -rf "$out"
