#!/bin/bash
# Stand-in for `sbatch SCRIPT` in the tests: runs every array task of SCRIPT in turn, with the environment
# Slurm would give it, and fails if any task fails. Not Slurm: it checks our script and files.
#   fake_sbatch.sh [--wait] [--parsable] [--no-run] [--print-id=N] SCRIPT
# --no-run: leave the tasks alone (a job that "stays queued"); --print-id=N: then say "Submitted batch job N".
set -euo pipefail
script="${@: -1}"
run=1 id=
for arg in "${@:1:$#-1}"; do
  case "$arg" in
    --no-run) run=0 ;;
    --print-id=*) id="${arg#--print-id=}" ;;
    --wait | --parsable) ;;
    *) echo "fake_sbatch.sh: unexpected argument '$arg'" >&2; exit 2 ;;
  esac
done
if ((run)); then
  # --array=A-B or a list A,B-C,D (a %limit after it ignored); a --dependency is met by running in order
  spec=$(sed -n 's/^#SBATCH --array=\([0-9,-]*\).*/\1/p' "$script")
  IFS=, read -ra parts <<<"$spec"
  for part in "${parts[@]}"; do
    first=${part%-*}
    last=${part#*-}
    for ((k = first; k <= last; k++)); do
      SLURM_ARRAY_TASK_ID=$k SLURM_CPUS_PER_TASK=1 bash "$script"
    done
  done
fi
[[ -z "$id" ]] || echo "Submitted batch job $id"
