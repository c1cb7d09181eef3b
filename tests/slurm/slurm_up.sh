#!/usr/bin/env bash
# Brings up a single-node Slurm cluster on this machine, as root, without systemd:
# munged (with a key made here if /etc/munge/munge.key is missing), then slurmctld and
# slurmd from a slurm.conf written under DIR for this host (its short name and CPU
# count), and waits until sinfo shows the node idle. Everything Slurm writes (state,
# spool, logs, pid files) stays under DIR; tests/slurm/slurm_down.sh DIR stops it.
# Usage: tests/slurm/slurm_up.sh DIR   then   export SLURM_CONF=DIR/slurm.conf
# Ports: SLURM_UP_CTLD_PORT (default 16817) and SLURM_UP_SLURMD_PORT (default 16818),
# away from a system Slurm's 6817/6818.
set -euo pipefail
DIR=${1:?usage: slurm_up.sh DIR}
[ "$(id -u)" -eq 0 ] || { echo "slurm_up: must run as root" >&2; exit 2; }
for tool in munged slurmctld slurmd sinfo; do
  command -v "$tool" >/dev/null || {
    echo "slurm_up: $tool not found (apt-get install slurm-wlm munge)" >&2
    exit 2
  }
done
mkdir -p "$DIR"
DIR=$(cd "$DIR" && pwd)
HOST=$(hostname -s)
CPUS=$(nproc)
CTLD_PORT=${SLURM_UP_CTLD_PORT:-16817}
SLURMD_PORT=${SLURM_UP_SLURMD_PORT:-16818}

# munge: the key (owned by munge, 0400) and the daemon, unless one already answers.
if [ ! -s /etc/munge/munge.key ]; then
  mkdir -p /etc/munge
  dd if=/dev/urandom of=/etc/munge/munge.key bs=1024 count=1 status=none
  chown munge:munge /etc/munge/munge.key
  chmod 0400 /etc/munge/munge.key
fi
if ! munge -n 2>/dev/null | unmunge >/dev/null 2>&1; then
  mkdir -p /run/munge /var/lib/munge /var/log/munge
  chown munge:munge /run/munge /var/lib/munge /var/log/munge /etc/munge
  chmod 0755 /run/munge
  runuser -u munge -- munged
  touch "$DIR/munged.started-here"
  for _ in $(seq 50); do
    munge -n 2>/dev/null | unmunge >/dev/null 2>&1 && break
    sleep 0.1
  done
  munge -n | unmunge >/dev/null || { echo "slurm_up: munged does not answer" >&2; exit 1; }
fi

mkdir -p "$DIR/state" "$DIR/spool" "$DIR/log"
cat >"$DIR/slurm.conf" <<EOF
# Written by tests/slurm/slurm_up.sh: one node, this host.
ClusterName=shearflow-test
SlurmctldHost=$HOST
SlurmctldPort=$CTLD_PORT
SlurmdPort=$SLURMD_PORT
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
# A requeued task may start again this many seconds after its requeue (default 120).
AuthInfo=cred_expire=10
StateSaveLocation=$DIR/state
SlurmdSpoolDir=$DIR/spool/slurmd-%n
SlurmctldPidFile=$DIR/slurmctld.pid
SlurmdPidFile=$DIR/slurmd.pid
SlurmctldLogFile=$DIR/log/slurmctld.log
SlurmdLogFile=$DIR/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/backfill
MpiDefault=none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
ReturnToService=2
JobRequeue=1
# Seconds between the SIGTERM of a time limit (or scancel) and the SIGKILL.
KillWait=10
MinJobAge=60
InactiveLimit=0
SlurmctldTimeout=30
SlurmdTimeout=30
NodeName=$HOST NodeAddr=127.0.0.1 CPUs=$CPUS State=UNKNOWN
PartitionName=test Nodes=$HOST Default=YES MaxTime=INFINITE State=UP
EOF
export SLURM_CONF=$DIR/slurm.conf

# -c: a clean start, no jobs left from an earlier run in this DIR.
slurmctld -c -f "$SLURM_CONF"
slurmd -f "$SLURM_CONF"
for _ in $(seq 120); do
  state=$(sinfo -h -n "$HOST" -o %T 2>/dev/null || true)
  if [ "$state" = idle ]; then
    echo "slurm_up: node $HOST idle ($CPUS CPUs); export SLURM_CONF=$SLURM_CONF"
    exit 0
  fi
  sleep 0.5
done
echo "slurm_up: node $HOST did not become idle (sinfo: '${state:-no answer}')" >&2
tail -n 20 "$DIR/log/slurmctld.log" "$DIR/log/slurmd.log" >&2 || true
exit 1
