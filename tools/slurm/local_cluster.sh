#!/usr/bin/env bash
# A one-node Slurm cluster on this machine, for trying `mavplan bench --slurm` and for the tests
# (docs/cluster.md). Everything lives in STATE (default /tmp/mavplan-slurm): its own munge key and
# munged socket, slurm.conf (this machine's CPUs and memory, ports of its own, localhost only),
# slurmctld and slurmd as root; nothing of a system Slurm or munge is touched.
#   tools/slurm/local_cluster.sh up [STATE]     start it; prints `export SLURM_CONF=STATE/slurm.conf`
#   tools/slurm/local_cluster.sh down [STATE]   stop it and its jobs (safe to call twice)
#   tools/slurm/local_cluster.sh status [STATE]
# Needs root (slurmd runs jobs as their user) and Debian's slurm-wlm and munge (tools/deps.sh).
set -euo pipefail
cmd=${1:-}
state=${2:-${MAVPLAN_SLURM_STATE:-/tmp/mavplan-slurm}}
conf=$state/slurm.conf
node=mavplan-local

die() { echo "local_cluster: error: $*" >&2; exit 2; }

free_port() { /usr/bin/python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])'; }

stop_pid() {  # TERM, then KILL after 5 s
  local f=$1
  [ -f "$f" ] || return 0
  local p
  p=$(cat "$f" 2>/dev/null || true)
  if [ -n "$p" ] && kill -0 "$p" 2>/dev/null; then
    kill -TERM "$p" 2>/dev/null || true
    for _ in $(seq 50); do kill -0 "$p" 2>/dev/null || break; sleep 0.1; done
    kill -KILL "$p" 2>/dev/null || true
  fi
  rm -f "$f"
}

down() {
  [ -d "$state" ] || return 0
  if [ -f "$conf" ] && [ -f "$state/slurmctld.pid" ]; then
    SLURM_CONF=$conf timeout 10 scancel --quiet --full --signal=KILL --partition=local 2>/dev/null || true
  fi
  stop_pid "$state/slurmd.pid"
  stop_pid "$state/slurmctld.pid"
  # Job steps outlive slurmd: those of this cluster carry its spool directory in their environment.
  for p in $(pgrep -f slurmstepd 2>/dev/null || true); do
    if grep -qs "$state" "/proc/$p/environ" "/proc/$p/cmdline" 2>/dev/null; then kill -KILL "$p" 2>/dev/null || true; fi
  done
  stop_pid "$state/munge/munged.pid"
  echo "local_cluster: down ($state)"
}

up() {
  [ "$(id -u)" = 0 ] || die "run as root: slurmd starts each job as its user"
  for b in slurmctld slurmd sbatch munged; do
    command -v "$b" >/dev/null || die "$b not found: install slurm-wlm and munge (tools/deps.sh)"
  done
  down >/dev/null 2>&1 || true
  rm -rf "$state"
  mkdir -p "$state/munge" "$state/ctld" "$state/spool"
  chmod 700 "$state/munge"
  # munge: a key of its own and munged on a socket of its own (Slurm's AuthInfo names it).
  dd if=/dev/urandom of="$state/munge/munge.key" bs=1024 count=1 status=none
  chmod 400 "$state/munge/munge.key"
  munged --force --key-file="$state/munge/munge.key" --socket="$state/munge/munge.socket" \
    --pid-file="$state/munge/munged.pid" --log-file="$state/munge/munged.log" \
    --seed-file="$state/munge/munged.seed" || die "munged did not start (see $state/munge/munged.log)"
  local cpus mem_mb ctld_port d_port
  cpus=$(nproc)
  mem_mb=$(awk '/MemTotal/ {print int($2 / 1024 * 0.9)}' /proc/meminfo)  # slurmd drains a node that claims more
  ctld_port=$(free_port)
  d_port=$(free_port)
  cat >"$conf" <<CONF
# Written by tools/slurm/local_cluster.sh: a one-node cluster on localhost.
ClusterName=mavplan-local
SlurmctldHost=localhost(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$d_port
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$state/munge/munge.socket
SlurmUser=root
SlurmdUser=root
StateSaveLocation=$state/ctld
SlurmdSpoolDir=$state/spool
SlurmctldPidFile=$state/slurmctld.pid
SlurmdPidFile=$state/slurmd.pid
SlurmctldLogFile=$state/slurmctld.log
SlurmdLogFile=$state/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
MpiDefault=none
ReturnToService=2
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/none
SlurmctldTimeout=30
SlurmdTimeout=30
InactiveLimit=0
MinJobAge=300
KillWait=5
Waittime=0
NodeName=$node NodeAddr=127.0.0.1 NodeHostname=$node CPUs=$cpus RealMemory=$mem_mb State=UNKNOWN
PartitionName=local Nodes=$node Default=YES MaxTime=INFINITE State=UP
CONF
  export SLURM_CONF=$conf
  slurmctld -f "$conf" || die "slurmctld did not start (see $state/slurmctld.log)"
  slurmd -f "$conf" -N "$node" || die "slurmd did not start (see $state/slurmd.log)"
  for _ in $(seq 100); do
    st=$(sinfo -h -n "$node" -o %T 2>/dev/null || true)
    case "$st" in idle*|mix*|alloc*) break ;; esac
    sleep 0.2
  done
  case "${st:-}" in idle*|mix*|alloc*) ;; *) down >/dev/null 2>&1; die "the node did not come up (state '${st:-none}'; logs in $state)" ;; esac
  echo "local_cluster: up: node $node, $cpus CPUs, $mem_mb MB, partition local, controller port $ctld_port" >&2
  echo "export SLURM_CONF=$conf"
}

case "$cmd" in
  up) up ;;
  down) down ;;
  status) SLURM_CONF=$conf sinfo ;;
  *) echo "usage: $0 up|down|status [STATE]" >&2; exit 2 ;;
esac
