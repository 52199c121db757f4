#!/usr/bin/env bash
# The DEM peer benchmark: millkin against LAMMPS (neighbor multi and bin) and LIGGGHTS 3.8 on one
# ball-impact scene (bench/peers/scene.py), single core, same bed, contact law, dt and steps.
#   usage: bench/peers/run.sh [REPEATS]      (default 3; not part of CI)
#   env:   OUT=bench/out/peers  MILLKIN_RUN=path/to/millkin-run (skips the build)  PEERS_ONLY=1
#          MILLKIN_RUN_ARCH=path/to/millkin-run built with -DMILLKIN_ARCH=... (adds the row "millkin-arch")
# Writes OUT/bed.txt once (regenerated deterministically when absent), OUT/contacts.md (the peers'
# contact law checked one contact at a time), OUT/runs/*, OUT/report.md. Exit 1 if the codes disagree.
set -euo pipefail
cd "$(dirname "$0")/../.."
OUT=${OUT:-bench/out/peers}
REPEATS=${1:-3}
PY=/usr/bin/python3   # Debian's python3 with numpy
command -v lmp >/dev/null && command -v liggghts >/dev/null || { echo "needs lmp and liggghts (Debian lammps, liggghts)"; exit 2; }

codes="lammps-multi lammps-bin liggghts"
if [ -z "${PEERS_ONLY:-}" ]; then
  if [ -z "${MILLKIN_RUN:-}" ]; then
    cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
    cmake --build build -j2 --target millkin-run >/dev/null
  fi
  codes="millkin millkin-events $codes"
  [ -n "${MILLKIN_RUN_ARCH:-}" ] && codes="millkin-arch $codes"
fi

[ -f "$OUT/bed.txt" ] || $PY bench/peers/prepare_bed.py "$OUT"
$PY bench/peers/check_contacts.py "$OUT" > "$OUT/contacts.md" || { cat "$OUT/contacts.md"; echo "contact-law check failed"; exit 1; }
rm -rf "$OUT/runs"
for code in $codes; do $PY bench/peers/impact.py "$OUT" "$code" 0 startup >/dev/null; done  # start-up CPU cost
for rep in $(seq 0 $((REPEATS - 1))); do   # repeats interleaved so that machine noise hits every code
  for code in $codes; do
    if ! $PY bench/peers/impact.py "$OUT" "$code" "$rep"; then
      case $code in
        millkin*) echo "WARNING: $code failed (see $OUT/runs/$code-$rep/stderr.txt); continuing without it"
                  codes=$(echo "$codes" | sed "s/\b$code\b//") ;;
        *) exit 1 ;;
      esac
    fi
  done
done
$PY bench/peers/compare.py "$OUT" && status=0 || status=$?
echo; echo "Contact-law check of the peers' inputs ($OUT/contacts.md):"; echo; cat "$OUT/contacts.md"
exit $status
