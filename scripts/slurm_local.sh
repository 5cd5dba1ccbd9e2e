#!/usr/bin/env bash
# A one-node Slurm cluster on this machine, for tests (Debian's slurm-wlm and munge):
#   scripts/slurm_local.sh start   # munged, slurmctld, slurmd; prints `export SLURM_CONF=...`
#   scripts/slurm_local.sh stop
# slurm.conf names this host as its only node (all its CPUs, SlurmUser root); the munge key,
# state, spool and logs live in $ORPOSE_SLURM_DIR (default /tmp/orpose-slurm). Needs root.
set -euo pipefail

DIR="${ORPOSE_SLURM_DIR:-/tmp/orpose-slurm}"
CONF="$DIR/slurm.conf"

fail() { echo "slurm_local.sh: $*" >&2; exit 2; }

start() {
  [ "$(id -u)" -eq 0 ] || fail "needs root (munged, slurmctld and slurmd run as root here)"
  for program in munged slurmctld slurmd sinfo; do
    command -v "$program" >/dev/null || fail "$program not found; apt-get install slurm-wlm munge"
  done
  stop >/dev/null 2>&1 || true
  mkdir -p "$DIR"/{munge,state,spool,log}
  chmod 700 "$DIR/munge"
  if [ ! -f "$DIR/munge/munge.key" ]; then
    head -c 1024 /dev/urandom >"$DIR/munge/munge.key"
  fi
  chmod 400 "$DIR/munge/munge.key"
  munged --force --key-file="$DIR/munge/munge.key" --socket="$DIR/munge/munge.socket" \
    --pid-file="$DIR/munge/munged.pid" --log-file="$DIR/munge/munged.log" \
    --seed-file="$DIR/munge/munged.seed"
  local host memory
  host="$(hostname)"
  memory=$(( $(awk '/MemTotal/ {print $2}' /proc/meminfo) / 1024 - 512 ))
  cat >"$CONF" <<CONF
ClusterName=orpose-local
SlurmctldHost=$host
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$DIR/munge/munge.socket
CredType=cred/munge
StateSaveLocation=$DIR/state
SlurmdSpoolDir=$DIR/spool
SlurmctldPidFile=$DIR/slurmctld.pid
SlurmdPidFile=$DIR/slurmd.pid
SlurmctldLogFile=$DIR/log/slurmctld.log
SlurmdLogFile=$DIR/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/backfill
ReturnToService=2
MpiDefault=none
NodeName=$host CPUs=$(nproc) RealMemory=$memory State=UNKNOWN
PartitionName=local Nodes=ALL Default=YES MaxTime=INFINITE State=UP
CONF
  export SLURM_CONF="$CONF"
  slurmctld -c -f "$CONF"
  slurmd -f "$CONF"
  for _ in $(seq 60); do
    if sinfo -h -o %T 2>/dev/null | grep -qE '^(idle|mixed|allocated)'; then
      echo "export SLURM_CONF=$CONF"
      return 0
    fi
    sleep 0.5
  done
  tail -5 "$DIR/log/slurmctld.log" "$DIR/log/slurmd.log" >&2 || true
  fail "the node did not come up within 30 s (logs above, in $DIR/log)"
}

stop() {
  for pid_file in "$DIR/slurmd.pid" "$DIR/slurmctld.pid" "$DIR/munge/munged.pid"; do
    if [ -f "$pid_file" ]; then
      local pid
      pid=$(cat "$pid_file")
      kill "$pid" 2>/dev/null || true
      # Wait (up to 10 s) for the daemon to exit, so that its state files are written.
      for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.2; done
      rm -f "$pid_file"
    fi
  done
}

case "${1:-}" in
  start) start ;;
  stop) stop ;;
  *) fail "usage: scripts/slurm_local.sh start|stop" ;;
esac
