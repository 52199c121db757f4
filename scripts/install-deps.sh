#!/usr/bin/env bash
# Installs every build, test and benchmark dependency of millkin from Debian 12 packages.
# Idempotent: packages already present are skipped by apt. Runs as root (or with sudo).
set -euo pipefail

# What building the programs (server, its web page, client, millkin-run) needs.
packages=(
  build-essential cmake pkg-config git
  libeigen3-dev                 # dense linear algebra (PBM, fits)
  libsundials-dev               # CVODE (PBM)
  libceres-dev                  # least-squares fits
  nlohmann-json3-dev            # JSON
  libcpp-httplib-dev            # HTTP server and client
  libsqlite3-dev                # job store
  libhdf5-dev hdf5-tools        # result arrays
  libvalijson-dev               # JSON Schema validation
  libcli11-dev                  # command-line client
  libomp-dev                    # OpenMP runtime headers (g++ uses libgomp)
  curl
  ccache                        # compiler cache: rebuilds in a fresh clone reuse earlier compiles
)
# What the tests need besides; MILLKIN_DEPS_BUILD_ONLY=1 leaves them out (the container's build stage).
test_packages=(
  libgtest-dev libgmock-dev     # unit tests
  libbenchmark-dev              # micro benchmarks
  python3 python3-numpy python3-scipy   # PBM peer (scipy BDF)
  python3-h5py                  # tests/hdf5: the result files opened as users open them
  chromium                      # the web page's browser test (tests/web, driven by playwright-core from npm)
)
# Peers for the benchmarks only; not needed for the tests.
bench_packages=(lammps liggghts wrk hyperfine)
# The libFuzzer build (scripts/fuzz.sh) only: clang and its runtime libraries (libclang_rt.fuzzer).
fuzz_packages=(clang libclang-rt-14-dev)

want=("${packages[@]}")
[[ "${MILLKIN_DEPS_BUILD_ONLY:-0}" == 1 ]] || want+=("${test_packages[@]}")
# Node.js (contract tests with ajv): the machine may ship its own; take Debian's only when none is there.
command -v node >/dev/null 2>&1 || want+=(nodejs npm)
if [[ "${MILLKIN_BENCH_DEPS:-0}" == 1 ]]; then want+=("${bench_packages[@]}"); fi
if [[ "${MILLKIN_FUZZ_DEPS:-0}" == 1 ]]; then want+=("${fuzz_packages[@]}"); fi

missing=()
for p in "${want[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]} == 0)); then
  echo "install-deps: all ${#want[@]} packages present"
  exit 0
fi
SUDO=""
[[ $(id -u) -ne 0 ]] && SUDO=sudo
echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -q
$SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
