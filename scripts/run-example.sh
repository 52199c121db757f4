#!/usr/bin/env bash
# The main job: installs, builds, and runs the example.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh >/dev/null
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j"$(nproc)" --target millkin-run >/dev/null
./build/engine/millkin-run pbm examples/pbm-nonlinear.json
