#!/usr/bin/env bash
# A Slurm job array of shearflow workers: each array task is one worker pulling jobs
# from the server (idle ones poll; scancel them when the sweep is done). Slurm sends SIGUSR1 two minutes before the
# time limit (--signal); the worker then checkpoints, releases its lease and exits, and
# another task resumes the job from that checkpoint.
#   sbatch --array=1-200 scripts/slurm-workers.sbatch http://server:8080
#SBATCH --job-name=shearflow-worker
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=1
#SBATCH --time=24:00:00
#SBATCH --signal=B:USR1@120
set -euo pipefail
SERVER=${1:?usage: sbatch --array=1-N slurm-workers.sbatch SERVER_URL}
: "${SHEARFLOW_WORKER_TOKEN:?export SHEARFLOW_WORKER_TOKEN before sbatch}"
SPOOL=${SHEARFLOW_SPOOL:-$HOME/.shearflow-spool}/task-${SLURM_ARRAY_TASK_ID:-0}
exec "${SHEARFLOW_BIN:-build/bin}/shearflow-worker" --server "$SERVER" --spool "$SPOOL" --name "slurm-${SLURM_JOB_ID:-0}-${SLURM_ARRAY_TASK_ID:-0}"
