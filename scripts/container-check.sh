#!/usr/bin/env bash
# Builds the millkin image with Debian's podman (no Docker Hub: the debian:12 base is made here by
# debootstrap, once, and cached), runs it, checks /health, runs a pbm job through the millkin client
# against the container, restarts it on the same volume and finds the job again, then stops and cleans up.
#   bash scripts/container-check.sh          # as root; installs podman, runc, debootstrap when missing
#   bash scripts/container-check.sh compose  # the same checks through podman-compose and docker/compose.yaml
# Cold build about 15 min on 2 busy cores, not in CI (docs/server.md "Container"). Timings go to stderr.
#   MILLKIN_CONTAINER_WORK (default ~/.cache/millkin-container): containers.conf and the base's rootfs
#   MILLKIN_CONTAINER_PORT (default 18080): the loopback port the container is published on
set -euo pipefail
cd "$(dirname "$0")/.."
work=${MILLKIN_CONTAINER_WORK:-$HOME/.cache/millkin-container}
port=${MILLKIN_CONTAINER_PORT:-18080}
image=localhost/millkin:check
name=millkin-check
volume=millkin-check-data
mkdir -p "$work"
say() { echo "container-check: $*" >&2; }
elapsed() { echo $(( $(date +%s) - $1 )); }

for tool in podman runc debootstrap; do
  command -v "$tool" >/dev/null || { say "installing podman runc debootstrap";
    DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends podman runc debootstrap >/dev/null; break; }
done

# crun refuses this VM's hybrid cgroups, hence runc and cgroupfs; default ulimits above the host's hard
# limits make the runtime's setrlimit fail, hence nofile at the host's hard limit.
nofile=$(ulimit -Hn)
[[ $nofile == unlimited ]] && nofile=1048576
cat >"$work/containers.conf" <<CONF
[containers]
default_ulimits = ["nofile=${nofile}:${nofile}", "nproc=32768:32768"]
[engine]
runtime = "runc"
cgroup_manager = "cgroupfs"
events_logger = "file"
CONF
export CONTAINERS_CONF=$work/containers.conf

# The base image, made once: a minimal Debian 12 with the usual apt sources, under the name the Dockerfile uses.
if ! podman image exists docker.io/library/debian:12; then
  t0=$(date +%s)
  say "making the debian:12 base with debootstrap (once)"
  rootfs=$work/rootfs
  rm -rf "$rootfs"
  debootstrap --variant=minbase bookworm "$rootfs" http://deb.debian.org/debian >"$work/debootstrap.log"
  cat >"$rootfs/etc/apt/sources.list" <<SRC
deb http://deb.debian.org/debian bookworm main
deb http://deb.debian.org/debian bookworm-updates main
deb http://deb.debian.org/debian-security bookworm-security main
SRC
  chroot "$rootfs" apt-get clean
  tar -C "$rootfs" -c . | podman import --change 'CMD ["bash"]' - docker.io/library/debian:12 >/dev/null
  rm -rf "$rootfs"
  say "base made in $(elapsed "$t0") s"
fi
[[ ${1:-} == base ]] && exit 0

[[ ${1:-} == compose ]] && exec bash scripts/compose-check.sh "$work"

# Build: the layers are cached, so a second run without changes only checks them.
# The host's CA bundle (it may hold a TLS proxy's CA) reaches npm in the build as a secret, not a layer.
ca=${MILLKIN_CA_BUNDLE:-/etc/ssl/certs/ca-certificates.crt}
secret=(); [[ -f $ca ]] && secret=(--secret "id=ca_bundle,src=$ca")
t0=$(date +%s)
nice -n 19 podman build --pull=never --network=host "${secret[@]}" -f docker/Dockerfile -t "$image" . >"$work/build.log" 2>&1 \
  || { tail -40 "$work/build.log" >&2; say "build failed (whole log: $work/build.log)"; exit 1; }
build_s=$(elapsed "$t0")
size=$(podman image inspect --format '{{.Size}}' "$image")
say "built $image in $build_s s, $((size / 1000000)) MB"
[[ ${1:-} == build ]] && exit 0

token=container-check-$RANDOM$RANDOM
url=http://127.0.0.1:$port
cleanup() { podman rm -f "$name" >/dev/null 2>&1 || true; podman volume rm -f "$volume" >/dev/null 2>&1 || true; }
trap cleanup EXIT
cleanup
start() {
  podman run -d --name "$name" -p "127.0.0.1:$port:8080" -e MILLKIN_TOKEN="$token" -v "$volume:/data" "$image" >/dev/null
  for _ in $(seq 1 100); do
    curl -sf "$url/health" >/dev/null && return 0
    sleep 0.2
  done
  podman logs "$name" >&2; say "no /health answer from the container"; exit 1
}
# The client from the build tree if there is one, else the image's own on the host's network.
if [[ -x build/client/millkin ]]; then client=(build/client/millkin); else client=(podman run -i --rm --network=host "$image" millkin); fi
client+=(--server "$url" --token "$token")
fail() { say "FAILED: $*"; exit 1; }

t0=$(date +%s)
start
curl -sf "$url/health" | grep -q '"status"' || fail "/health"
[[ $(podman exec "$name" id -u) != 0 ]] || fail "the server runs as root"
curl -sf "$url/ui/" | grep -qi '<html' || fail "the web page is not served at /ui/"
curl -sf -o /dev/null "$url/ui/vendor/uPlot.esm.js" || fail "the web page's uPlot is not served"
code=$(curl -s -o /dev/null -w '%{http_code}' -X POST -H 'Content-Type: application/json' \
       --data-binary @examples/pbm-nonlinear.json "$url/processes/pbm/execution")
[[ $code == 401 ]] || fail "a POST without the token got $code, not 401"
job=$("${client[@]}" submit pbm - <examples/pbm-nonlinear.json 2>/dev/null | grep -o '[0-9a-f]\{32\}' | head -1) \
  || fail "submit"
"${client[@]}" wait "$job" --timeout 300 >/dev/null || fail "pbm job $job did not succeed"
"${client[@]}" download "$job" -o "/tmp/$name-$job.h5" >/dev/null || fail "download of $job (checksum)"
say "pbm job $job successful, its results.h5 downloaded with the checksum verified"
rm -f "/tmp/$name-$job.h5"

# A new container on the same volume finds the job and its result again.
podman stop -t 10 "$name" >/dev/null && podman rm "$name" >/dev/null
start
"${client[@]}" status "$job" | grep -q successful || fail "job $job not found successful after the restart"
"${client[@]}" list --all | grep -q "$job" || fail "job $job missing from the list after the restart"
"${client[@]}" results "$job" >/dev/null || fail "results of $job after the restart"
say "after a restart on the same volume: job $job still successful with its results"
say "run checks took $(elapsed "$t0") s; all passed (build $build_s s, image $((size / 1000000)) MB)"
