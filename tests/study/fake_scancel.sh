#!/bin/bash
# Stand-in for `scancel` in the tests: `fake_scancel.sh MARK ID` writes the executor's words (the job id)
# to MARK.
set -euo pipefail
mark="$1"
shift
echo "$*" > "$mark"
