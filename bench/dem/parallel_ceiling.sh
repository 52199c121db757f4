#!/usr/bin/env bash
# What two cores of this machine can give one dem-bench row at best, beside what two threads give it.
#   bash bench/dem/parallel_ceiling.sh [DEM_BENCH=build/bench/dem/dem-bench, built if missing] [K=4] [RUNS=7] [REPS=3]
# Each round runs, one after the other: the row on one thread alone; two one-thread copies at once (no shared
# data, no barriers: what the code cannot do better than, whatever its threading); the row on two threads.
# Ceiling = 2 x alone / (the pair's mean wall); thread speed-up = alone / two threads, both per round (the
# machine's speed drifts between rounds), then the median over the rounds; each run's time is the median of its
# repeats; and the same from the fastest run of each kind (K = 4 is 14,080 particles; see dem-bench tile).
# Before and after, core-latency (beside dem-bench) gives the round trip of a cache line between the two CPUs.
set -euo pipefail
bin=${1:-build/bench/dem/dem-bench} k=${2:-4} runs=${3:-7} reps=${4:-3}
root=$(cd "$(dirname "$0")/../.." && pwd)
if [[ $bin == build/bench/dem/dem-bench && ! -x $root/$bin ]]; then  # the repository's own build: made if missing
  cmake -S "$root" -B "$root/build" -DCMAKE_BUILD_TYPE=Release >/dev/null
  cmake --build "$root/build" -j2 --target dem-bench core-latency >/dev/null
fi
[[ $bin == build/bench/dem/dem-bench ]] && bin=$root/$bin
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
row() { OMP_NUM_THREADS=$1 "$bin" tile "$k" "$reps"; }  # lines "particles threads wall_s", one per repeat
latency=$(dirname "$bin")/core-latency  # built beside dem-bench; how far apart the two CPUs are, before and after
if [[ -x $latency ]]; then echo "before: $("$latency")"; fi
for r in $(seq "$runs"); do
  row 1 >"$out/alone.$r"
  row 1 >"$out/a.$r" &
  row 1 >"$out/b.$r" &
  wait
  row 2 >"$out/two.$r"
done
python3 - "$out" "$runs" <<'PY'
import statistics, sys
d, runs = sys.argv[1], int(sys.argv[2])
med = statistics.median
def wall(name):  # the median repeat of one run
    return med(float(l.split()[2]) for l in open(f"{d}/{name}"))
n = open(f"{d}/alone.1").readline().split()[0]
rows = [(wall(f"alone.{r}"), (wall(f"a.{r}") + wall(f"b.{r}")) / 2, wall(f"two.{r}")) for r in range(1, runs + 1)]
a, p, t = (med([r[c] for r in rows]) for c in range(3))
ceil = [2 * r[0] / r[1] for r in rows]
two = [r[0] / r[2] for r in rows]
share = [y / x for x, y in zip(ceil, two)]
print(f"{n} particles, {len(rows)} rounds, medians: one thread alone {a:.4f} s; each of two one-thread "
      f"copies at once {p:.4f} s; two threads {t:.4f} s")
print(f"per round, median [min, max]: ceiling (two independent copies) {med(ceil):.2f}x [{min(ceil):.2f}, {max(ceil):.2f}]; "
      f"two threads {med(two):.2f}x [{min(two):.2f}, {max(two):.2f}]; two threads / ceiling {med(share):.2f}")
ma, mp, mt = (min(r[c] for r in rows) for c in range(3))
print(f"fastest of each: alone {ma:.4f} s, pair {mp:.4f} s, two threads {mt:.4f} s: ceiling {2 * ma / mp:.2f}x, "
      f"two threads {ma / mt:.2f}x")
PY
if [[ -x $latency ]]; then echo "after: $("$latency")"; fi
