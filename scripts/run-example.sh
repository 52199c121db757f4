#!/usr/bin/env bash
# The main job: installs the dependencies, builds (millkin-server with its web page, millkin,
# millkin-run), starts millkin-server (embedded SQLite store, in a temporary data directory) on a free
# loopback port, submits the example study through the millkin
# client, waits with a progress bar, and prints the effectiveness factors and the PSD evolution.
#   bash scripts/run-example.sh [SPEC] [PROCESS]   default: examples/study-example.json study
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh >/dev/null
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
# Also the offline runner, so that every command the README shows next works (server/demo.sh builds the
# server, its web page and the client).
cmake --build build -j"$(nproc)" --target millkin-run >/dev/null
bash server/demo.sh "$@"
