#!/usr/bin/env bash
# Instruction count (callgrind, deterministic, unlike timings on a shared machine) of the peers' impact
# scene cut to STEPS steps, one thread. The scene comes from a peers run (bench/peers/run.sh writes it).
#   usage: bench/dem/instructions.sh [MILLKIN_RUN] [STEPS]   (defaults build/engine/millkin-run, 2000)
set -euo pipefail
cd "$(dirname "$0")/../.."
run=${1:-build/engine/millkin-run}
steps=${2:-2000}
scene=${OUT:-bench/out/peers}/runs/millkin-0/scene.json
[ -f "$scene" ] || { echo "no $scene: run bench/peers/run.sh first"; exit 2; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
python3 - "$scene" "$steps" "$tmp/scene.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
s["end"]["max_steps"] = int(sys.argv[2])
json.dump(s, open(sys.argv[3], "w"))
PY
OMP_NUM_THREADS=1 valgrind --tool=callgrind --callgrind-out-file="$tmp/cg.out" "$run" dem-impact "$tmp/scene.json" \
  --json "$tmp/out.json" --quiet 2>&1 | grep "refs"
callgrind_annotate "$tmp/cg.out" 2>/dev/null | grep -E "^ *[0-9,]+ \(" | head -6 | cut -c1-140
