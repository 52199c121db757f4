#!/usr/bin/env bash
# docker/compose.yaml run by podman-compose as a user would: `up --build -d` with a token, the healthcheck's
# own command inside the container, a pbm job through the millkin client (results downloaded, checksum
# verified), `down` and `up` again on the same named volume (the job is still there), then `down -v`.
#   bash scripts/container-check.sh compose   # writes containers.conf and the debian:12 base first
# The compose file publishes 127.0.0.1:8080, so nothing else may listen there. Timings go to stderr.
set -euo pipefail
cd "$(dirname "$0")/.."
work=$1
export CONTAINERS_CONF=$work/containers.conf
command -v podman-compose >/dev/null || DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends podman-compose >/dev/null
say() { echo "compose-check: $*" >&2; }
fail() { say "FAILED: $*"; exit 1; }
project=millkin-compose-check
url=http://127.0.0.1:8080
ca=${MILLKIN_CA_BUNDLE:-/etc/ssl/certs/ca-certificates.crt}
build_args=--network=host; [[ -f $ca ]] && build_args+=" --secret id=ca_bundle,src=$ca"
export MILLKIN_TOKEN=compose-check-$RANDOM$RANDOM
compose() { nice -n 19 podman-compose -p "$project" --podman-build-args="$build_args" -f docker/compose.yaml "$@"; }
! curl -s -o /dev/null "$url/health" || fail "something already answers on $url"
trap 'compose down -v >"$work/compose-down.log" 2>&1 || true' EXIT
healthy() {
  for _ in $(seq 1 150); do
    curl -sf "$url/health" >/dev/null && return 0
    sleep 0.2
  done
  podman logs "${project}_millkin_1" >&2 || true; fail "no /health answer from the compose service"
}
t0=$(date +%s)
compose up --build -d >"$work/compose-up.log" 2>&1 || { tail -40 "$work/compose-up.log" >&2; fail "podman-compose up --build"; }
say "up --build in $(( $(date +%s) - t0 )) s (log: $work/compose-up.log)"
healthy
container=$(podman ps --filter "label=io.podman.compose.project=$project" --format '{{.Names}}' | head -1)
[[ -n $container ]] || fail "no running container labelled with project $project"
podman exec "$container" millkin --server http://127.0.0.1:8080 health >/dev/null || fail "the compose healthcheck's command"
[[ $(podman exec "$container" id -u) != 0 ]] || fail "the server runs as root"
code=$(curl -s -o /dev/null -w '%{http_code}' -X POST -H 'Content-Type: application/json' \
       --data-binary @examples/pbm-nonlinear.json "$url/processes/pbm/execution")
[[ $code == 401 ]] || fail "a POST without the token got $code, not 401"
if [[ -x build/client/millkin ]]; then client=(build/client/millkin); else client=(podman exec -i "$container" millkin); fi
client+=(--server "$url" --token "$MILLKIN_TOKEN")
job=$("${client[@]}" submit pbm - <examples/pbm-nonlinear.json 2>/dev/null | grep -o '[0-9a-f]\{32\}' | head -1) || fail "submit"
"${client[@]}" wait "$job" --timeout 300 >/dev/null || fail "pbm job $job did not succeed"
"${client[@]}" download "$job" -o "/tmp/$project-$job.h5" >/dev/null || fail "download of $job (checksum)"
rm -f "/tmp/$project-$job.h5"
say "pbm job $job successful through the compose service, results.h5 checksum verified"
compose down >"$work/compose-down.log" 2>&1 || fail "podman-compose down"
compose up -d >>"$work/compose-up.log" 2>&1 || fail "podman-compose up (second)"
healthy
"${client[@]}" status "$job" | grep -q successful || fail "job $job not found successful after down/up"
"${client[@]}" results "$job" >/dev/null || fail "results of $job after down/up"
say "after down and up on the compose volume: job $job still successful with its results"
say "all compose checks passed in $(( $(date +%s) - t0 )) s"
