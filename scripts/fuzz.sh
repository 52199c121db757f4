#!/usr/bin/env bash
# Builds the libFuzzer targets of tests/fuzz with clang (ASan + UBSan) in build-fuzz/ and runs each.
#   scripts/fuzz.sh [-r RUNS | -t SECONDS] [TARGET...]
# Default: 60 s per target, all of pbm_spec dem_impact_spec study_spec http_request. Each target grows its
# own corpus in build-fuzz/corpus/TARGET (kept between runs, never committed) from the committed seeds
# in tests/fuzz/corpus/TARGET; a crash is written to build-fuzz/crashes/TARGET/ and fails the script.
# To keep a crash as a regression input (replayed by ctest): copy it to tests/fuzz/regressions/TARGET/.
set -euo pipefail
cd "$(dirname "$0")/.."
limit=(-max_total_time=60)
while getopts "r:t:" opt; do
  case $opt in
    r) limit=(-runs="$OPTARG") ;;
    t) limit=(-max_total_time="$OPTARG") ;;
    *) echo "usage: $0 [-r RUNS | -t SECONDS] [TARGET...]" >&2; exit 2 ;;
  esac
done
shift $((OPTIND - 1))
targets=("$@")
((${#targets[@]})) || targets=(pbm_spec dem_impact_spec study_spec http_request)

if command -v ccache >/dev/null 2>&1; then
  export CMAKE_CXX_COMPILER_LAUNCHER=ccache CMAKE_C_COMPILER_LAUNCHER=ccache
fi
cmake -S . -B build-fuzz -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_C_COMPILER=clang \
  -DMILLKIN_FUZZ=ON -DMILLKIN_BUILD_BENCH=OFF >/dev/null
cmake --build build-fuzz -j"$(nproc)" --target "${targets[@]/#/fuzz_}"

status=0
summary=build-fuzz/fuzz-summary.txt
: >"$summary"
for t in "${targets[@]}"; do
  mkdir -p "build-fuzz/corpus/$t" "build-fuzz/crashes/$t"
  dict=tests/fuzz/spec.dict
  [[ $t == http_request ]] && dict=tests/fuzz/http.dict
  log="build-fuzz/fuzz-$t.log"
  echo "fuzz: $t (${limit[*]}), log in $log"
  # detect_leaks=0: the fixtures are built once per process on purpose; leaks per input would still show
  # as growing RSS, which -rss_limit_mb bounds.
  if ! ASAN_OPTIONS=detect_leaks=0 UBSAN_OPTIONS=print_stacktrace=1 \
    "build-fuzz/tests/fuzz/fuzz_$t" "${limit[@]}" -dict="$dict" -max_len=16384 -timeout=20 -rss_limit_mb=4096 \
      -print_final_stats=1 -artifact_prefix="build-fuzz/crashes/$t/" \
      "build-fuzz/corpus/$t" "tests/fuzz/corpus/$t" >"$log" 2>&1; then
    echo "fuzz: $t FAILED, see $log and build-fuzz/crashes/$t/"
    status=1
  fi
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log")
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log")
  cov=$(grep -o 'cov: [0-9]* ft: [0-9]*' "$log" | tail -1)
  echo "$t: ${execs:-?} execs, ${rate:-?} exec/s, ${cov:-cov ?}, corpus $(ls "build-fuzz/corpus/$t" | wc -l) files, crashes $(ls "build-fuzz/crashes/$t" | wc -l)" | tee -a "$summary"
done
exit $status
