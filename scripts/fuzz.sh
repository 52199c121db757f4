#!/usr/bin/env bash
# Builds the libFuzzer targets of tests/fuzz with clang (ASan + UBSan) in build-fuzz/ and runs each.
#   scripts/fuzz.sh [-r RUNS | -t SECONDS] [-p] [TARGET...]
# Default: 60 s per target, one after the other (-p: all at once), all of pbm_spec dem_impact_spec
# study_spec http_request. A summary line per target (executions, exec/s, coverage, crashes) is appended
# to build-fuzz/fuzz-summary.txt. Each target grows its
# own corpus in build-fuzz/corpus/TARGET (kept between runs, never committed) from the committed seeds
# in tests/fuzz/corpus/TARGET; a crash is written to build-fuzz/crashes/TARGET/ and fails the script.
# To keep a crash as a regression input (replayed by ctest): copy it to tests/fuzz/regressions/TARGET/.
set -euo pipefail
cd "$(dirname "$0")/.."
limit=(-max_total_time=60)
parallel=0
while getopts "r:t:p" opt; do
  case $opt in
    r) limit=(-runs="$OPTARG") ;;
    t) limit=(-max_total_time="$OPTARG") ;;
    p) parallel=1 ;;
    *) echo "usage: $0 [-r RUNS | -t SECONDS] [-p] [TARGET...]" >&2; exit 2 ;;
  esac
done
shift $((OPTIND - 1))
targets=("$@")
((${#targets[@]})) || targets=(pbm_spec dem_impact_spec study_spec http_request)

MILLKIN_FUZZ_DEPS=1 bash scripts/install-deps.sh
if command -v ccache >/dev/null 2>&1; then
  export CMAKE_CXX_COMPILER_LAUNCHER=ccache CMAKE_C_COMPILER_LAUNCHER=ccache
fi
cmake -S . -B build-fuzz -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_C_COMPILER=clang \
  -DMILLKIN_FUZZ=ON -DMILLKIN_BUILD_BENCH=OFF >/dev/null
cmake --build build-fuzz -j"$(nproc)" --target "${targets[@]/#/fuzz_}"

summary=build-fuzz/fuzz-summary.txt
fuzz_one() {
  local t=$1 dict=tests/fuzz/spec.dict log="build-fuzz/fuzz-$1.log" failed=""
  [[ $t == http_request ]] && dict=tests/fuzz/http.dict
  mkdir -p "build-fuzz/corpus/$t" "build-fuzz/crashes/$t"
  echo "fuzz: $t (${limit[*]}), log in $log"
  # detect_leaks=0: the fixtures are built once per process on purpose; leaks per input would still show
  # as growing RSS, which -rss_limit_mb bounds.
  ASAN_OPTIONS=detect_leaks=0 UBSAN_OPTIONS=print_stacktrace=1 \
    "build-fuzz/tests/fuzz/fuzz_$t" "${limit[@]}" -dict="$dict" -max_len=16384 -timeout=20 -rss_limit_mb=4096 \
      -print_final_stats=1 -artifact_prefix="build-fuzz/crashes/$t/" \
      "build-fuzz/corpus/$t" "tests/fuzz/corpus/$t" >"$log" 2>&1 || failed=" FAILED (see $log)"
  local execs rate cov
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log")
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log")
  cov=$(grep -o 'cov: [0-9]* ft: [0-9]*' "$log" | tail -1)
  echo "$(date -u +%FT%TZ) $t: ${execs:-?} execs, ${rate:-?} exec/s, ${cov:-cov ?}, corpus $(ls "build-fuzz/corpus/$t" | wc -l) files, crashes $(ls "build-fuzz/crashes/$t" | wc -l)$failed" | tee -a "$summary"
  [[ -z $failed ]]
}

status=0
if ((parallel)); then
  pids=()
  for t in "${targets[@]}"; do fuzz_one "$t" & pids+=($!); done
  for p in "${pids[@]}"; do wait "$p" || status=1; done
else
  for t in "${targets[@]}"; do fuzz_one "$t" || status=1; done
fi
exit $status
