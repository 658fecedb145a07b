#!/bin/bash
# Draws a sweep's figure once its array has ended (scripts/slurm/submit queues it with
# --dependency=afterany on the array). It refuses, with a non-zero exit that names the missing
# cells, when a shard failed or was cancelled: resume that shard, and this job is queued again.
#SBATCH --job-name=rerl-plot
#SBATCH --cpus-per-task=1
#SBATCH --time=00:30:00
#SBATCH --output=slurm-%x-%j.out
set -euo pipefail

: "${RERL_ROOT:?}" "${RERL_SPEC:?}" "${RERL_OUT:?}"
RERL_XTASK="${RERL_XTASK:-$RERL_ROOT/target/release/xtask}"
cd "$RERL_ROOT"
exec "$RERL_XTASK" plot --spec "$RERL_SPEC" --out "$RERL_OUT"
