#!/usr/bin/env bash
# A one-node Slurm cluster on this machine, for trying the job arrays of tools/slurm/ without a
# real cluster, and for the test suite (tests/tools/test_slurm.sh). Everything lives in DIR:
# the configuration (slurm.conf), munge's key and socket, the daemons' state, logs and pid
# files; nothing in /etc is changed and the daemons are this script's, not systemd's.
#
#   tools/slurm/cluster.sh start DIR     # munged, slurmctld, slurmd; waits until the node is idle
#   export SLURM_CONF=DIR/slurm.conf     # then sbatch, squeue, sinfo use it
#   tools/slurm/cluster.sh stop DIR
#
# Needs Debian's slurm-wlm and munge (tools/setup.sh installs them) and root (slurmd starts
# jobs as their user). Ports: SLURM_CLUSTER_PORT (default 16817) and the next one.
set -euo pipefail
cmd=${1:-}
dir=${2:-}
if [ -z "$cmd" ] || [ -z "$dir" ]; then
  echo "usage: $0 start|stop DIR" >&2
  exit 2
fi
mkdir -p "$dir"
dir=$(cd "$dir" && pwd)
port=${SLURM_CLUSTER_PORT:-16817}

stop() {
  for d in slurmd slurmctld munged; do
    local pidfile=$dir/run/$d.pid
    [ -f "$pidfile" ] || continue
    local pid
    pid=$(cat "$pidfile")
    if kill "$pid" 2>/dev/null; then
      # bounded wait for the daemon to exit (kill -0 fails once it is gone)
      for _ in $(seq 1 100); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
      kill -9 "$pid" 2>/dev/null || true
    fi
    rm -f "$pidfile"
  done
}

case "$cmd" in
  stop)
    stop
    exit 0
    ;;
  start) ;;
  *)
    echo "$0: unknown command '$cmd' (start or stop)" >&2
    exit 2
    ;;
esac

for prog in munged slurmctld slurmd sinfo; do
  if ! command -v "$prog" >/dev/null; then
    echo "$0: $prog not found: install Debian's slurm-wlm and munge (tools/setup.sh does)" >&2
    exit 1
  fi
done
host=$(hostname -s)
cpus=$(nproc)
mem=$(awk '/MemTotal/ {print int($2 / 1024 * 0.8)}' /proc/meminfo)
mkdir -p "$dir/run" "$dir/log" "$dir/state" "$dir/spool" "$dir/munge"
chmod 711 "$dir/munge"  # munged: the socket's directory must be searchable by all
if [ ! -f "$dir/munge/munge.key" ]; then
  dd if=/dev/urandom of="$dir/munge/munge.key" bs=1024 count=1 status=none
  chmod 400 "$dir/munge/munge.key"
fi
cat >"$dir/slurm.conf" <<CONF
# One-node cluster written by tools/slurm/cluster.sh
ClusterName=skinaid
SlurmctldHost=$host
SlurmctldPort=$port
SlurmdPort=$((port + 1))
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$dir/munge/munge.socket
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
JobCompType=jobcomp/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/backfill
ReturnToService=2
MpiDefault=none
SwitchType=switch/none
NodeName=$host CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=debug Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
cat >"$dir/cgroup.conf" <<CONF
CgroupPlugin=autodetect
IgnoreSystemd=yes
CONF

stop  # a previous run's daemons, if any
munged --force --socket="$dir/munge/munge.socket" --key-file="$dir/munge/munge.key" \
  --pid-file="$dir/run/munged.pid" --log-file="$dir/log/munged.log" \
  --seed-file="$dir/munge/munge.seed"
export SLURM_CONF=$dir/slurm.conf
slurmctld -f "$dir/slurm.conf"
slurmd -f "$dir/slurm.conf"
# The node is usable once slurmctld lists it idle (bounded: 60 s).
for _ in $(seq 1 600); do
  state=$(sinfo -h -n "$host" -o %t 2>/dev/null || true)
  if [ "$state" = idle ]; then
    echo "slurm: one-node cluster up (node $host, $cpus CPUs); export SLURM_CONF=$dir/slurm.conf"
    exit 0
  fi
  sleep 0.1
done
echo "$0: the node did not become idle within 60 s (state '${state:-none}'); logs in $dir/log" >&2
tail -n 20 "$dir/log/slurmctld.log" "$dir/log/slurmd.log" >&2 || true
stop
exit 1
