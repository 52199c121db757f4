#!/bin/bash
# Stand-in for `sbatch --wait SCRIPT` in the tests: runs every array task of SCRIPT in turn, with the
# environment Slurm would give it, and fails if any task fails. Not Slurm: it checks our script and files.
set -euo pipefail
script="${@: -1}"
range=$(sed -n 's/^#SBATCH --array=\([0-9]*-[0-9]*\).*/\1/p' "$script")
first=${range%-*}
last=${range#*-}
for ((k = first; k <= last; k++)); do
  SLURM_ARRAY_TASK_ID=$k SLURM_CPUS_PER_TASK=1 bash "$script"
done
