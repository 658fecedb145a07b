#!/bin/bash
# One shard of a rerl sweep, as a Slurm array task. Submit it with scripts/slurm/submit (which
# builds xtask, passes the settings below and queues the figure after the array), or by hand:
#
#   RERL_ROOT=$PWD RERL_SPEC=experiments/fig2/paper.toml RERL_SHARDS=16 RERL_OUT=$PWD/runs \
#     sbatch --array=0-15 --export=ALL scripts/slurm/sweep.sbatch
#
# The shard count is a property of the sweep, fixed here through RERL_SHARDS, never read from
# the submission: `sbatch --array=7` (a resume of one killed shard) runs shard 7 of 16, and the
# records folder remembers 16 and refuses any other count.
#SBATCH --job-name=rerl-sweep
#SBATCH --cpus-per-task=2
#SBATCH --time=02:00:00
#SBATCH --output=slurm-%x-%A_%a.out
set -euo pipefail

: "${RERL_ROOT:?set RERL_ROOT to the rerl checkout (scripts/slurm/submit does)}"
: "${RERL_SPEC:?set RERL_SPEC to the spec file, e.g. experiments/fig2/paper.toml}"
: "${RERL_SHARDS:?set RERL_SHARDS to the shard count of the sweep}"
: "${RERL_OUT:?set RERL_OUT to the records root (shared by every node)}"
: "${SLURM_ARRAY_TASK_ID:?submit as an array job (sbatch --array=...)}"
RERL_XTASK="${RERL_XTASK:-$RERL_ROOT/target/release/xtask}"
RERL_JOBS="${RERL_JOBS:-${SLURM_CPUS_PER_TASK:-1}}"

cd "$RERL_ROOT"
# Cells run on the job's own threads; candle's pool would only compete with them.
export RAYON_NUM_THREADS=1
exec "$RERL_XTASK" reproduce --spec "$RERL_SPEC" \
  --shards "$RERL_SHARDS" --shard-index "$SLURM_ARRAY_TASK_ID" \
  --jobs "$RERL_JOBS" --quiet --out "$RERL_OUT"
