#!/usr/bin/env bash
# The main job: installs the dependencies, builds, starts millkin-server (embedded SQLite store, in a
# temporary data directory) on a free loopback port, submits the example study through the millkin
# client, waits with a progress bar, and prints the effectiveness factors and the PSD evolution.
#   bash scripts/run-example.sh [SPEC] [PROCESS]   default: examples/study-example.json study
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh >/dev/null
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
bash server/demo.sh "$@"
