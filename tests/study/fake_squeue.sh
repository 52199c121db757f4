#!/bin/bash
# Stand-in for `squeue` in the tests:
#   fake_squeue.sh LOG N LINE SCRIPT|-  -h -j ID -o FORMAT
# The first five words are the test's, the rest the executor's. Each call appends the executor's words to
# LOG as one line; the first N calls print LINE (the job still listed), later ones print nothing (the job
# has left the queue), after running SCRIPT's tasks under fake_sbatch.sh once when SCRIPT is not "-".
set -euo pipefail
log="$1" listed="$2" line="$3" script="$4"
shift 4
echo "$*" >> "$log"
calls=$(wc -l < "$log")
if ((calls <= listed)); then
  echo "$line"
elif [[ "$script" != - && ! -e "$log.ran" ]]; then
  touch "$log.ran"
  "$(dirname "$0")/fake_sbatch.sh" "$script" > /dev/null
fi
