#!/usr/bin/env bash
# The server's jobs on a real one-node Slurm (--executor slurm), in one command (root; also run by scripts/test.sh, hence CI):
#   bash scripts/slurm-service-check.sh        MILLKIN_SLURM_JOBS=N (default 8), BUILD_DIR (default build)
# 1. starts the local cluster (scripts/slurm-local-cluster.sh), 2. builds millkin-server and millkin-run,
# 3. starts millkin-server --executor slurm and submits N jobs (half pbm, half dem-impact, each spec a
# little different so none reuses another's result) and one study (examples/study-slurm-tiny.json, whose
# impacts go out as the study's own Slurm array from inside its Slurm job; MILLKIN_SLURM_STUDY=0 leaves it
# out), 4. SIGKILLs the server while Slurm runs them, waits,
# starts it again on the same data directory, 5. waits until every job has finished and requires: all N
# successful, each submitted to Slurm exactly once and started once (attempts 1), each result file matching
# its checksum, and each summary equal to `millkin-run --json` of the same spec run here (its own bed cache;
# timings and the bed's "source" aside). Prints the timings.
# 6. stops the cluster (also on failure; MILLKIN_SLURM_KEEP=1 leaves it up). Exits non-zero on any failure.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${BUILD_DIR:-$root/build}"
cluster="$root/scripts/slurm-local-cluster.sh"
n="${MILLKIN_SLURM_JOBS:-8}"
with_study="${MILLKIN_SLURM_STUDY:-1}"
work="$(mktemp -d /var/tmp/millkin-slurm-service.XXXXXX)"
server_pid=""

finish() {
  local rc=$?
  [[ -n "$server_pid" ]] && kill -TERM "$server_pid" 2>/dev/null && wait "$server_pid" 2>/dev/null
  [[ "${MILLKIN_SLURM_KEEP:-0}" == 1 ]] || bash "$cluster" stop || rc=1
  ((rc == 0)) || { echo "--- server log"; tail -n 30 "$work/server.log" 2>/dev/null; }
  rm -rf "$work"
  if ((rc == 0)); then echo "slurm-service-check: PASS"; else echo "slurm-service-check: FAIL ($rc)"; fi
  exit "$rc"
}
trap finish EXIT

bash "$cluster" start
export SLURM_CONF="${MILLKIN_SLURM_DIR:-/var/tmp/millkin-slurm}/slurm.conf"
[[ -f "$build/CMakeCache.txt" ]] || cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$build" -j2 --target millkin-server millkin-run >/dev/null

port="$(python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')"
base="http://127.0.0.1:$port"
start_server() {
  "$build/server/millkin-server" --executor slurm --slurm-millkin-run "$build/engine/millkin-run" \
    --slurm-poll-seconds 0.5 --data-dir "$work/data" --port "$port" >>"$work/server.log" 2>&1 &
  server_pid=$!
  for _ in $(seq 100); do curl -fs "$base/health" >/dev/null && return 0; sleep 0.1; done
  echo "millkin-server did not answer on $base"; return 1
}

# N specs: pbm with breakage rate A = 0.8 + 0.01 k, dem-impact with ball speed 2 + 0.1 k (one bed, settled once).
mkdir -p "$work/specs"
python3 - "$root/examples" "$work/specs" "$n" <<'PY'
import json, sys
examples, out, n = sys.argv[1], sys.argv[2], int(sys.argv[3])
pbm, dem = json.load(open(f"{examples}/pbm-nonlinear.json")), json.load(open(f"{examples}/dem-impact-small.json"))
for k in range(n):
    if k % 2 == 0:
        spec = json.loads(json.dumps(pbm)); spec["breakage_rate"]["A"] = 0.8 + 0.01 * k; process = "pbm"
    else:
        spec = json.loads(json.dumps(dem)); spec["ball"]["speed"] = 2.0 + 0.1 * k; process = "dem-impact"
    json.dump(spec, open(f"{out}/{k:02d}.{process}.json", "w"))
PY
if [[ "$with_study" == 1 ]]; then cp "$root/examples/study-slurm-tiny.json" "$work/specs/99.study.json"; n=$((n + 1)); fi

start_server
t0=$(date +%s.%N)
: >"$work/jobs.txt"
for spec in "$work"/specs/*.json; do
  process="$(basename "$spec" .json)"; process="${process#*.}"
  id="$(curl -fs -X POST -H 'Content-Type: application/json' --data-binary @"$spec" "$base/processes/$process/execution" | jq -r .jobID)"
  echo "$id $process $spec" >>"$work/jobs.txt"
done
echo "== submitted $n jobs"

# SIGKILL once Slurm runs at least one of them and some are still unfinished.
for _ in $(seq 600); do
  running="$(squeue -h -t RUNNING -o %j | grep -c '^millkin-' || true)"
  ((running > 0)) && break
  sleep 0.1
done
((running > 0)) || { echo "no job started running in Slurm within 60 s"; exit 1; }
kill -KILL "$server_pid"; wait "$server_pid" 2>/dev/null || true; server_pid=""
t_kill=$(date +%s.%N)
in_slurm="$(squeue -h -o %j | grep -c '^millkin-' || true)"
echo "== server SIGKILLed with $in_slurm of its jobs in Slurm ($running running)"
sleep 5  # Slurm goes on without the server
left="$(squeue -h -o %j | grep -c '^millkin-' || true)"
start_server
t_restart=$(date +%s.%N)
grep "recovery:" "$work/server.log" | tail -1

for _ in $(seq 1800); do
  unfinished=0
  while read -r id _ _; do
    s="$(curl -fs "$base/jobs/$id" | jq -r .status)"
    [[ "$s" == successful || "$s" == failed || "$s" == dismissed ]] || unfinished=$((unfinished + 1))
  done <"$work/jobs.txt"
  ((unfinished == 0)) && break
  sleep 0.2
done
t_done=$(date +%s.%N)
((unfinished == 0)) || { echo "$unfinished jobs unfinished after 6 min"; exit 1; }

echo "== checking every job"
export OMP_NUM_THREADS=1  # as the Slurm jobs ran (--slurm-cpus-per-job 1)
fails=0
while read -r id process spec; do
  curl -fs "$base/jobs/$id/results" >"$work/$id.results.json"
  curl -fs "$base/jobs/$id/results.h5" -o "$work/$id.h5"
  # Its own bed cache: the bed is settled here again, not read from the one the Slurm jobs settled.
  # (a study here sends its impacts to the same cluster, from a work root of its own)
  MILLKIN_DATA_DIR="$work/local-data" "$build/engine/millkin-run" "$process" "$spec" --json "$work/$id.local.json" --quiet \
    --slurm-work-root "$work/local-study-slurm" >/dev/null
  python3 - "$work/$id.results.json" "$work/$id.h5" "$work/$id.local.json" "$(curl -fs "$base/jobs/$id" | jq -r .status)" <<'PY' || fails=$((fails + 1))
import json, sys
results, h5, local, status = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4]
if status != "successful":
    sys.exit(f"job is {status}")
doc = json.load(open(results))
h = 0xcbf29ce484222325
for b in open(h5, "rb").read():
    h = ((h ^ b) * 0x100000001b3) & 0xFFFFFFFFFFFFFFFF
if doc["resultChecksum"] != f"fnv1a64:{h:016x}":
    sys.exit(f"checksum {doc['resultChecksum']} but the file hashes to fnv1a64:{h:016x}")
def strip(s):  # wall and CPU times differ from run to run, and whether a bed was settled or read from the cache
    if isinstance(s, dict):
        return {k: strip(v) for k, v in s.items() if k not in ("performance", "wall_seconds", "source")}
    return [strip(v) for v in s] if isinstance(s, list) else s
def differences(a, b, at=""):
    if isinstance(a, dict) and isinstance(b, dict):
        return [d for k in sorted(set(a) | set(b)) for d in differences(a.get(k), b.get(k), f"{at}/{k}")]
    if isinstance(a, list) and isinstance(b, list) and len(a) == len(b):
        return [d for i, (u, v) in enumerate(zip(a, b)) for d in differences(u, v, f"{at}/{i}")]
    return [] if a == b else [f"{at}: {json.dumps(a)[:60]} vs {json.dumps(b)[:60]}"]
found = differences(strip(doc["summary"]), strip(json.load(open(local))))
if found:
    sys.exit("summary differs from millkin-run's of the same spec (Slurm vs here): " + "; ".join(found[:5]))
PY
done <"$work/jobs.txt"
sqlite3 "$work/data/jobs.sqlite" "SELECT status, attempts, COUNT(*), COUNT(DISTINCT slurm_job_id) FROM jobs GROUP BY status, attempts" | tee "$work/db.txt"
[[ "$(cat "$work/db.txt")" == "successful|1|$n|$n" ]] || { echo "expected every job successful, started once, one Slurm job each"; fails=$((fails + 1)); }
((fails == 0)) || { echo "$fails check(s) failed"; exit 1; }
python3 - "$t0" "$t_kill" "$t_restart" "$t_done" "$n" "$in_slurm" "$left" <<'PY'
import sys
t0, tk, tr, td = map(float, sys.argv[1:5]); n, at_kill, left = sys.argv[5:]
print(f"[timing] {n} jobs through the service on Slurm: submit to all finished {td - t0:.1f} s; "
      f"SIGKILL at {tk - t0:.1f} s with {at_kill} jobs in Slurm, {left} still there at the restart "
      f"({tr - tk:.1f} s later); the rest collected {td - tr:.1f} s after the restart")
print(f"slurm-service-check: all {n} jobs successful, each submitted once and started once, checksums and "
      f"summaries (vs millkin-run here) match")
PY
