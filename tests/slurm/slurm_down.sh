#!/usr/bin/env bash
# Stops what tests/slurm/slurm_up.sh DIR started: slurmd and slurmctld by their pid
# files under DIR, and munged if slurm_up started it.
# Usage: tests/slurm/slurm_down.sh DIR
set -uo pipefail
DIR=${1:?usage: slurm_down.sh DIR}
stop_pid_file() {
  local pid_file=$1
  [ -s "$pid_file" ] || return 0
  local pid
  pid=$(cat "$pid_file")
  kill -TERM "$pid" 2>/dev/null || return 0
  for _ in $(seq 50); do
    kill -0 "$pid" 2>/dev/null || return 0
    sleep 0.1
  done
  kill -KILL "$pid" 2>/dev/null || true
}
if [ -f "$DIR/slurm.conf" ]; then
  SLURM_CONF=$DIR/slurm.conf scancel --full --quiet --user="$(id -un)" 2>/dev/null || true
fi
stop_pid_file "$DIR/slurmd.pid"
stop_pid_file "$DIR/slurmctld.pid"
if [ -f "$DIR/munged.started-here" ]; then
  stop_pid_file /run/munge/munged.pid
  rm -f "$DIR/munged.started-here"
fi
exit 0
