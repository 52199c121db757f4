#!/usr/bin/env bash
# The service end to end: starts millkin-server on a free loopback port with its embedded SQLite store in
# a temporary data directory, submits a spec through the millkin client, waits with a progress bar and
# prints the process's report (for the study: the effectiveness factors and the PSD evolution summary).
#   bash server/demo.sh [SPEC] [PROCESS]     default: examples/study-example.json study
set -euo pipefail
cd "$(dirname "$0")/.."
spec=${1:-examples/study-example.json}
process=${2:-study}
build=${BUILD_DIR:-build}
[[ -f $build/CMakeCache.txt ]] || cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$build" -j"$(nproc)" --target millkin-server millkin >/dev/null
data=$(mktemp -d)
"$build/server/millkin-server" --port 0 --data-dir "$data" >"$data/server.log" 2>&1 &
server=$!
trap 'kill "$server" 2>/dev/null; wait "$server" 2>/dev/null || true; rm -rf "$data"' EXIT
until grep -q listening "$data/server.log"; do
  kill -0 "$server" 2>/dev/null || { cat "$data/server.log" >&2; exit 1; }
  sleep 0.1
done
url=$(grep -o 'http://127\.0\.0\.1:[0-9]*' "$data/server.log" | head -1)
echo "millkin-server at $url, data in $data" >&2
"$build/client/millkin" --server "$url" submit "$process" "$spec" --wait --format text
