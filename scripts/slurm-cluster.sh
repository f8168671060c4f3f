#!/usr/bin/env bash
# A real single-node SLURM cluster on this machine, for `facet batch`'s tests (tests/batch/)
# and for trying a plan's submit.sh by hand: munged with its own key, slurmctld and slurmd
# from Debian 12's packages (slurm-wlm 22.05), this host as both controller and node, all state,
# spool, sockets and logs under DIR. No cgroups: ProctrackType=proctrack/linuxproc,
# TaskPlugin=task/none, no accounting (so no slurmdbd); select/cons_tres with memory as a
# consumable, so --mem requests are scheduled as on a real cluster (not enforced).
#
#   scripts/slurm-cluster.sh start DIR   # installs what is missing (apt-get), starts the daemons,
#                                        # waits for the node to be idle; prints the SLURM_CONF line
#   export SLURM_CONF=DIR/slurm.conf     # then sbatch, squeue, sinfo, scontrol use this cluster
#   scripts/slurm-cluster.sh stop DIR    # stops slurmctld, slurmd and munged (by their pid files)
#   scripts/slurm-cluster.sh install     # only install what is missing (munge, slurmctld, slurmd,
#                                        # slurm-client, parallel)
#
# Ports: FACET_SLURM_PORT (default 16817) and the next one, or the next free pair after it. It
# must run as root (slurmd starts jobs as their user). A daemon that cannot start fails
# this script with its log's last lines.
set -euo pipefail

usage() { echo "usage: $0 start|stop DIR, or $0 install" >&2; exit 2; }
action=${1:-}
if [ "$action" = install ]; then [ $# -eq 1 ] || usage; else [ $# -eq 2 ] || usage; fi
dir=${2:-}

need_packages() {
  local missing=()
  command -v munged >/dev/null || missing+=(munge)
  command -v slurmctld >/dev/null || missing+=(slurmctld)
  command -v slurmd >/dev/null || missing+=(slurmd)
  command -v sbatch >/dev/null || missing+=(slurm-client)
  command -v parallel >/dev/null || missing+=(parallel)
  if [ ${#missing[@]} -gt 0 ]; then
    echo "slurm-cluster: installing ${missing[*]}" >&2
    local sudo=""
    [ "$(id -u)" -eq 0 ] || sudo=sudo
    $sudo apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >&2
  fi
}

port_free() { ! ss -Hltn "sport = :$1" 2>/dev/null | grep -q .; }

stop_pid() {  # stop_pid PIDFILE NAME: TERM, then KILL after 10 s
  local f=$1 name=$2 pid
  [ -f "$f" ] || return 0
  pid=$(cat "$f")
  if [ -n "$pid" ] && kill -0 "$pid" 2>/dev/null; then
    kill "$pid" 2>/dev/null || true
    for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.2; done
    if kill -0 "$pid" 2>/dev/null; then
      echo "slurm-cluster: $name (pid $pid) did not stop; killing it" >&2
      kill -9 "$pid" 2>/dev/null || true
    fi
  fi
  rm -f "$f"
}

fail_with_log() {  # fail_with_log WHAT LOG
  echo "slurm-cluster: $1 failed; the end of $2:" >&2
  tail -n 15 "$2" >&2 2>/dev/null || true
  exit 1
}

case "$action" in
install) need_packages ;;
start)
  [ "$(id -u)" -eq 0 ] || { echo "slurm-cluster: must run as root (slurmd runs jobs as their user)" >&2; exit 1; }
  need_packages
  mkdir -p "$dir"
  dir=$(cd "$dir" && pwd)
  if [ -f "$dir/slurmctld.pid" ] && kill -0 "$(cat "$dir/slurmctld.pid")" 2>/dev/null; then
    echo "slurm-cluster: a cluster is already running in $dir (stop it first)" >&2
    exit 1
  fi
  mkdir -p "$dir"/{munge,state,spool,log,run}
  chmod 700 "$dir/munge"
  chmod 755 "$dir/run"  # munged wants its socket's folder reachable by everyone
  if [ ! -f "$dir/munge/munge.key" ]; then
    dd if=/dev/urandom of="$dir/munge/munge.key" bs=1024 count=1 status=none
    chmod 400 "$dir/munge/munge.key"
  fi
  sock="$dir/run/munge.socket"
  munged --socket="$sock" --key-file="$dir/munge/munge.key" --log-file="$dir/log/munged.log" \
    --pid-file="$dir/run/munged.pid" --seed-file="$dir/munge/seed" 2>>"$dir/log/munged.log" ||
    fail_with_log munged "$dir/log/munged.log"
  munge -n --socket="$sock" | unmunge --socket="$sock" >/dev/null || fail_with_log "a munge credential" "$dir/log/munged.log"

  port=${FACET_SLURM_PORT:-16817}
  while ! port_free "$port" || ! port_free $((port + 1)); do port=$((port + 2)); done
  host=$(hostname -s)
  cpus=$(nproc)
  # Memory the node offers: what slurmd sees, less 10 % for the daemons and the system.
  mem=$(slurmd -C | sed -n 's/.*RealMemory=\([0-9]*\).*/\1/p')
  mem=$(( ${mem:-2048} * 9 / 10 ))
  cat >"$dir/slurm.conf" <<EOF
# A single-node test cluster written by scripts/slurm-cluster.sh (facet); everything under $dir.
ClusterName=facet
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$port
SlurmdPort=$((port + 1))
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$sock
CredType=cred/munge
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/run/slurmctld.pid
SlurmdPidFile=$dir/run/slurmd.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
SchedulerType=sched/backfill
MpiDefault=none
ReturnToService=2
MinJobAge=600
NodeName=$host NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=batch Nodes=ALL Default=YES MaxTime=INFINITE State=UP
EOF
  export SLURM_CONF="$dir/slurm.conf"
  slurmctld -i 2>>"$dir/log/slurmctld.log" || fail_with_log slurmctld "$dir/log/slurmctld.log"
  slurmd 2>>"$dir/log/slurmd.log" || fail_with_log slurmd "$dir/log/slurmd.log"
  for _ in $(seq 60); do
    state=$(sinfo -h -N -o %T 2>/dev/null | head -1 || true)
    [ "$state" = idle ] && break
    sleep 0.5
  done
  if [ "${state:-}" != idle ]; then
    echo "slurm-cluster: the node is '${state:-unknown}', not idle, after 30 s" >&2
    tail -n 10 "$dir/log/slurmctld.log" "$dir/log/slurmd.log" >&2 || true
    exit 1
  fi
  echo "export SLURM_CONF=$dir/slurm.conf"
  ;;
stop)
  [ -d "$dir" ] || exit 0
  dir=$(cd "$dir" && pwd)
  if [ -f "$dir/slurm.conf" ] && command -v scontrol >/dev/null; then
    SLURM_CONF="$dir/slurm.conf" scontrol shutdown >/dev/null 2>&1 || true
  fi
  stop_pid "$dir/run/slurmd.pid" slurmd
  stop_pid "$dir/run/slurmctld.pid" slurmctld
  stop_pid "$dir/run/munged.pid" munged
  ;;
*) usage ;;
esac
