#!/usr/bin/env bash
# A Slurm job array of shearflow workers: each array task is one worker pulling jobs
# from the server, and it leaves by itself once the server has had no job for it for
# SHEARFLOW_EXIT_WHEN_IDLE seconds (default 300), so the array is gone from squeue
# soon after the sweep is done.
#   sbatch --array=1-200 scripts/slurm-workers.sbatch http://server:8080
# (`shearflow slurm --server URL` prints this line sized to the queue, --submit runs it.)
#
# Signals:
# - SIGUSR1, sent by Slurm --signal seconds before the time limit (B: to this batch
#   shell, which passes it on): the worker checkpoints, releases its lease and exits;
#   this task then requeues itself (scontrol requeue of this one array task, never the
#   whole array), and the requeued task, with the same task id and spool, leases the
#   job again and resumes it from that checkpoint. Jobs never wait for a task that
#   has already left.
# - SIGTERM at the time limit (or scancel): the worker checkpoints and releases if it
#   can before SIGKILL follows KillWait seconds later; either way every sample the server
#   acknowledged is kept, and the job is resumed by the next task that leases it (a
#   lease cut by SIGKILL expires first). Such a task does not requeue itself.
#
# Environment: SHEARFLOW_WORKER_TOKEN (required), SHEARFLOW_BIN (where shearflow-worker
# is, default build/bin), SHEARFLOW_SPOOL (spool root, default ~/.shearflow-spool; one
# directory a task id, so a requeued task delivers what its predecessor left),
# SHEARFLOW_EXIT_WHEN_IDLE (seconds), SHEARFLOW_CHECKPOINT_INTERVAL (seconds, default 60),
# SHEARFLOW_CA_CERT (a PEM CA file the worker trusts for an https:// server; default: the
# system's trust store).
#SBATCH --job-name=shearflow-worker
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=1
#SBATCH --time=24:00:00
#SBATCH --signal=B:USR1@120
#SBATCH --requeue
set -euo pipefail
SERVER=${1:?usage: sbatch --array=1-N slurm-workers.sbatch SERVER_URL}
: "${SHEARFLOW_WORKER_TOKEN:?export SHEARFLOW_WORKER_TOKEN before sbatch}"
TASK=${SLURM_ARRAY_TASK_ID:-0}
SPOOL=${SHEARFLOW_SPOOL:-$HOME/.shearflow-spool}/task-$TASK
NAME=slurm-${SLURM_ARRAY_JOB_ID:-${SLURM_JOB_ID:-0}}-$TASK-r${SLURM_RESTART_COUNT:-0}

"${SHEARFLOW_BIN:-build/bin}/shearflow-worker" --server "$SERVER" --spool "$SPOOL" \
  --name "$NAME" --exit-when-idle "${SHEARFLOW_EXIT_WHEN_IDLE:-300}" \
  --checkpoint-interval "${SHEARFLOW_CHECKPOINT_INTERVAL:-60}" \
  ${SHEARFLOW_CA_CERT:+--ca-cert "$SHEARFLOW_CA_CERT"} &
WORKER=$!
SIGNAL=""
forward() {
  SIGNAL=$1
  kill -s "$1" "$WORKER" 2>/dev/null || true
}
trap 'forward USR1' USR1
trap 'forward TERM' TERM
trap 'forward INT' INT
# wait returns early when a trapped signal arrives; wait again until the worker is gone.
status=0
while true; do
  wait "$WORKER" && status=0 || status=$?
  kill -0 "$WORKER" 2>/dev/null || break
done
echo "shearflow-worker $NAME exited with status $status${SIGNAL:+ after SIG$SIGNAL}"
if [ "$SIGNAL" = USR1 ] && [ -n "${SLURM_JOB_ID:-}" ]; then
  SELF=${SLURM_ARRAY_JOB_ID:+${SLURM_ARRAY_JOB_ID}_${TASK}}
  echo "requeueing ${SELF:-$SLURM_JOB_ID}"
  exec scontrol requeue "${SELF:-$SLURM_JOB_ID}"
fi
exit "$status"
