#!/usr/bin/env bash
# Service benchmark on loopback: submissions/s and status-query latency (p50/p99) under wrk, with the
# landing page (no job store access) as the HTTP-only peer measured in the same run; then 1,000
# concurrent submissions, all accounted for. Uses the real server binary over the test processes
# ("echo" jobs take microseconds, so this measures the service, not an engine). Status and landing are
# measured at 32 and at 64 connections (issue 11's goal: p99 < 10 ms for status reads at 64), at
# saturation (closed loop) and paced at ~5,500 req/s offered (paced.lua: the goal's rate, not the most
# the box can take).
#   bash bench/server/run.sh [BUILD_DIR] [SECONDS] [REPEATS]   (defaults: build 5 3; needs wrk and python3)
#   MILLKIN_BENCH_SERVER=path/to/millkin-test-server measures another build of the server (before/after).
set -euo pipefail
cd "$(dirname "$0")/../.."
build=${1:-build}
secs=${2:-5}
reps=${3:-3}
bin=${MILLKIN_BENCH_SERVER:-$build/tests/server/millkin-test-server}
[[ -x $bin ]] || cmake --build "$build" --target millkin-test-server >/dev/null
out=bench/out/server
rm -rf "$out" && mkdir -p "$out"
servers=()
trap 'for p in "${servers[@]}"; do kill "$p" 2>/dev/null; wait "$p" 2>/dev/null || true; done' EXIT
start_server() {  # data dir name; sets $port and $url
  port=$((20000 + RANDOM % 20000))
  "$bin" --port "$port" --data-dir "$out/$1" --schema-dir tests/server/schemas --workers 2 \
    --queue-limit 1000000 --http-threads 64 >"$out/$1.log" 2>&1 &
  servers+=($!)
  for _ in $(seq 100); do curl -sf "http://127.0.0.1:$port/health" >/dev/null && break; sleep 0.05; done
  url=http://127.0.0.1:$port
}
start_server load

cat bench/server/report.lua >"$out/get.lua"
cat bench/server/submit.lua bench/server/report.lua >"$out/submit.lua"
cat bench/server/paced.lua bench/server/report.lua >"$out/paced.lua"
# paced.lua's default think time, 11.6 ms on average: 64 connections then offer ~5,500 req/s, the goal's 5,000
# with margin (MILLKIN_PACED_INTERVAL_MS overrides it).
job=$(curl -sf -H 'Content-Type: application/json' -d '{"values": [1]}' "$url/processes/echo/execution" |
  python3 -c 'import json,sys; print(json.load(sys.stdin)["jobID"])')

run() {  # name, wrk args...: appends "name RESULT ..." to the results file
  local name=$1; shift
  echo "$name $(wrk "$@" | grep '^RESULT')" | tee -a "$out/wrk.txt"
}
echo "# $(date -u +%FT%TZ) $(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg), wrk -t2 -c32/-c64 -d${secs}s x $reps," \
  "server: 2 workers, 64 HTTP threads, $bin"
for _ in $(seq "$reps"); do
  run landing -t2 -c32 -d"${secs}s" -s "$out/get.lua" "$url/"
  run status -t2 -c32 -d"${secs}s" -s "$out/get.lua" "$url/jobs/$job"
  run submit -t2 -c32 -d"${secs}s" -s "$out/submit.lua" "$url/"
  run landing64 -t2 -c64 -d"${secs}s" -s "$out/get.lua" "$url/"
  run status64 -t2 -c64 -d"${secs}s" -s "$out/get.lua" "$url/jobs/$job"
  run landing64paced -t2 -c64 -d"${secs}s" -s "$out/paced.lua" "$url/"
  run status64paced -t2 -c64 -d"${secs}s" -s "$out/paced.lua" "$url/jobs/$job"
done
echo "# load after: $(cut -d' ' -f1-3 /proc/loadavg)"
python3 bench/server/summarise.py "$out/wrk.txt"
start_server burst  # a fresh store, so the count covers exactly the burst
python3 bench/server/burst.py "$port" 1000
