#!/usr/bin/env bash
# A real one-node Slurm cluster on this machine, for checking millkin's Slurm executors (scripts/test.sh starts one).
#   bash scripts/slurm-local-cluster.sh start|stop|status
# start: installs slurm-wlm + munge from Debian if absent, writes a munge key and a slurm.conf for this
#        host (CPUs = nproc, one partition "millkin", no cgroups, no accounting) under $MILLKIN_SLURM_DIR,
#        starts munged, slurmctld and slurmd directly (no systemd needed) and waits until the node is idle.
# stop:  cancels any job left in the queue, stops the three daemons (by their pid files), waits until gone.
# Everything lives in MILLKIN_SLURM_DIR (default /var/tmp/millkin-slurm); /etc/slurm is not touched, so the
# Slurm commands need   export SLURM_CONF=$MILLKIN_SLURM_DIR/slurm.conf   (printed by start and status).
# Idempotent: start on a running cluster only checks it, stop on a stopped one does nothing. Needs root.
set -euo pipefail

dir="${MILLKIN_SLURM_DIR:-/var/tmp/millkin-slurm}"
ctld_port="${MILLKIN_SLURM_CTLD_PORT:-6817}"
slurmd_port="${MILLKIN_SLURM_SLURMD_PORT:-6818}"
node="$(hostname -s)"
cpus="${MILLKIN_SLURM_CPUS:-$(nproc)}"
export SLURM_CONF="$dir/slurm.conf"
socket="$dir/munge/munge.socket.2"

log() { echo "slurm-local-cluster: $*" >&2; }
die() { log "$*"; exit 1; }

# The pid in FILE if that process is alive.
live_pid() {
  local pid
  [[ -s "$1" ]] || return 1
  pid="$(cat "$1")"
  [[ "$pid" =~ ^[0-9]+$ ]] && kill -0 "$pid" 2>/dev/null && echo "$pid"
}

install_packages() {
  local missing=()
  for p in slurm-wlm munge; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  ((${#missing[@]} == 0)) && return 0
  log "installing ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get install -y -q --no-install-recommends "${missing[@]}" >/dev/null ||
    { apt-get update -q >/dev/null && apt-get install -y -q --no-install-recommends "${missing[@]}" >/dev/null; }
}

write_config() {
  mkdir -p "$dir"/{munge,ctld,spool,log}
  chmod 700 "$dir/munge"
  # munged insists on a key owned by its user and readable by nobody else.
  [[ -s "$dir/munge/munge.key" ]] || mungekey --create --keyfile="$dir/munge/munge.key" --force
  chmod 600 "$dir/munge/munge.key"
  cat >"$SLURM_CONF" <<EOF
# Written by scripts/slurm-local-cluster.sh: one node, no cgroups, no accounting.
ClusterName=millkin-local
SlurmctldHost=$node
SlurmUser=root
SlurmdUser=root
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
AuthType=auth/munge
AuthInfo=socket=$socket
CredType=cred/munge
StateSaveLocation=$dir/ctld
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=none
SwitchType=switch/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
# Finished jobs stay visible to scontrol for a while (the check reads their exit codes).
MinJobAge=300
# Short intervals: the check submits small arrays and wants them started at once.
SchedulerParameters=defer_batch=0
NodeName=$node CPUs=$cpus State=UNKNOWN
PartitionName=millkin Nodes=$node Default=YES MaxTime=INFINITE State=UP
EOF
}

node_state() { sinfo -h -n "$node" -o %T 2>/dev/null | head -1; }

start() {
  [[ $(id -u) -eq 0 ]] || die "needs root (daemons run as root)"
  install_packages
  write_config
  if ! live_pid "$dir/munged.pid" >/dev/null; then
    munged --key-file="$dir/munge/munge.key" --socket="$socket" --pid-file="$dir/munged.pid" \
      --log-file="$dir/log/munged.log" --seed-file="$dir/munge/munged.seed" --force
  fi
  for _ in $(seq 50); do [[ -S "$socket" ]] && break; sleep 0.1; done
  [[ -S "$socket" ]] || die "munged did not open $socket (see $dir/log/munged.log)"
  if ! live_pid "$dir/slurmctld.pid" >/dev/null; then slurmctld -f "$SLURM_CONF"; fi
  if ! live_pid "$dir/slurmd.pid" >/dev/null; then slurmd -f "$SLURM_CONF"; fi
  local state=""
  for _ in $(seq 60); do
    state="$(node_state)"
    [[ "$state" == idle* || "$state" == mixed* || "$state" == allocated* ]] && break
    # A node left down / drained by an earlier unclean stop is taken back.
    [[ "$state" == down* || "$state" == drain* ]] && scontrol update nodename="$node" state=resume 2>/dev/null || true
    sleep 0.5
  done
  [[ "$state" == idle* || "$state" == mixed* || "$state" == allocated* ]] ||
    die "node $node is '${state:-unknown}' after 30 s (see $dir/log/slurmctld.log, $dir/log/slurmd.log)"
  log "up: node $node $state, $cpus CPUs; export SLURM_CONF=$SLURM_CONF"
}

stop() {
  local pid
  # Jobs still running have slurmstepd processes of their own, which outlive slurmd: cancel them and wait
  # until the queue is empty, so that nothing of this cluster is left running.
  if live_pid "$dir/slurmctld.pid" >/dev/null && live_pid "$dir/slurmd.pid" >/dev/null; then
    scancel --partition=millkin 2>/dev/null || true
    for _ in $(seq 100); do [[ -z "$(squeue -h -o %i 2>/dev/null)" ]] && break; sleep 0.2; done
    [[ -z "$(squeue -h -o %i 2>/dev/null)" ]] || log "jobs still listed after scancel: $(squeue -h -o %i | tr '\n' ' ')"
  fi
  # slurmd first (it reports to slurmctld), munged last (both authenticate through it).
  for d in slurmd slurmctld munged; do
    if pid="$(live_pid "$dir/$d.pid")"; then
      kill -TERM "$pid"
      for _ in $(seq 100); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
      if kill -0 "$pid" 2>/dev/null; then log "$d ($pid) ignored TERM for 10 s: KILL"; kill -KILL "$pid"; fi
      log "stopped $d ($pid)"
    fi
    rm -f "$dir/$d.pid"
  done
}

status() {
  local running=0 pid
  for d in munged slurmctld slurmd; do
    if pid="$(live_pid "$dir/$d.pid")"; then echo "$d: running ($pid)"; running=$((running + 1)); else echo "$d: stopped"; fi
  done
  if ((running == 3)); then
    echo "node $node: $(node_state)"
    echo "export SLURM_CONF=$SLURM_CONF"
  fi
  ((running == 3))
}

case "${1:-}" in
  start) start ;;
  stop) stop ;;
  status) status ;;
  *) echo "usage: $0 start|stop|status" >&2; exit 2 ;;
esac
