#!/usr/bin/env bash
# What two cores of this machine can give one dem-bench row at best, beside what two threads give it.
#   bash bench/dem/parallel_ceiling.sh DEM_BENCH [K=4] [RUNS=7] [REPS=3]
# Each round runs, one after the other: the row on one thread alone; two one-thread copies at once (no shared
# data, no barriers: what the code cannot do better than, whatever its threading); the row on two threads.
# Ceiling = 2 x alone / (the pair's mean wall); thread speed-up = alone / two threads, both per round (the
# machine's speed drifts between rounds), then the median over the rounds; each run's time is the median of its
# repeats; and the same from the fastest run of each kind (K = 4 is 14,080 particles; see dem-bench tile).
set -euo pipefail
bin=$1 k=${2:-4} runs=${3:-7} reps=${4:-3}
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
med() { sort -g | awk '{a[NR]=$1} END {print (NR % 2) ? a[(NR+1)/2] : (a[NR/2] + a[NR/2+1]) / 2}'; }
for r in $(seq "$runs"); do
  OMP_NUM_THREADS=1 "$bin" tile "$k" "$reps" | awk '{print $3}' | med >>"$out/alone"
  OMP_NUM_THREADS=1 "$bin" tile "$k" "$reps" | awk '{print $3}' | med >"$out/a.$r" &
  OMP_NUM_THREADS=1 "$bin" tile "$k" "$reps" | awk '{print $3}' | med >"$out/b.$r" &
  wait
  awk '{s += $1} END {print s / NR}' "$out/a.$r" "$out/b.$r" >>"$out/pair"
  OMP_NUM_THREADS=2 "$bin" tile "$k" "$reps" | awk '{print $3}' | med >>"$out/two"
done
n=$(OMP_NUM_THREADS=1 "$bin" tile "$k" 1 | awk '{print $1}')
paste "$out/alone" "$out/pair" "$out/two" >"$out/rounds"
python3 - "$out/rounds" "$n" <<'PY'
import statistics, sys
rows = [[float(v) for v in l.split()] for l in open(sys.argv[1])]
med = lambda xs: statistics.median(xs)
a, p, t = (med([r[c] for r in rows]) for c in range(3))
ceil = [2 * r[0] / r[1] for r in rows]
two = [r[0] / r[2] for r in rows]
share = [y / x for x, y in zip(ceil, two)]
print(f"{sys.argv[2]} particles, {len(rows)} rounds, medians: one thread alone {a:.4f} s; each of two one-thread "
      f"copies at once {p:.4f} s; two threads {t:.4f} s")
print(f"per round, median [min, max]: ceiling (two independent copies) {med(ceil):.2f}x [{min(ceil):.2f}, {max(ceil):.2f}]; "
      f"two threads {med(two):.2f}x [{min(two):.2f}, {max(two):.2f}]; two threads / ceiling {med(share):.2f}")
ma, mp, mt = (min(r[c] for r in rows) for c in range(3))
print(f"fastest of each: alone {ma:.4f} s, pair {mp:.4f} s, two threads {mt:.4f} s: ceiling {2 * ma / mp:.2f}x, "
      f"two threads {ma / mt:.2f}x")
PY
