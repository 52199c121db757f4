#!/bin/bash
# Stand-in for `millkin-run dem-impact TASK.json --json OUT.json --quiet` in the tests: the "scene" of
# each test task carries the record it should produce, which is echoed as a dem-impact summary.
set -euo pipefail
[[ "$1" == dem-impact && "$3" == --json && "$5" == --quiet ]] || { echo "bad arguments: $*" >&2; exit 2; }
cp "$2" "$4"
