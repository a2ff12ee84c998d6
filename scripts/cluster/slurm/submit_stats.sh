#!/usr/bin/env bash
# Queues `rio10 stats` on Slurm in N shards plus the merge that runs when all succeeded
# (docs/CLUSTER.md). Usage: scripts/cluster/slurm/submit_stats.sh N [sbatch options...]
#   RIO10_DATA=/shared/rio10 RIO10_GROUND_TRUTH=/shared/test_gt.txt \
#     scripts/cluster/slurm/submit_stats.sh 32 --partition=cpu
# The RIO10_* variables of stats_shards.sbatch are passed on (sbatch exports the environment).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
shards="${1:?usage: $0 N [sbatch options...]}"
shift
if ! [[ "$shards" =~ ^[1-9][0-9]*$ ]]; then
  echo "submit_stats.sh: N must be a positive whole number, not '$shards'" >&2
  exit 2
fi
export RIO10_SHARDS="$shards"
export RIO10_OUT_DIR="${RIO10_OUT_DIR:-$PWD/rio10-stats}"
array_job=$(sbatch --parsable --array="0-$((shards - 1))" "$@" "$here/stats_shards.sbatch")
array_job="${array_job%%;*}"  # --parsable prints "id" or "id;cluster"
merge_job=$(sbatch --parsable --dependency="afterok:$array_job" --kill-on-invalid-dep=yes "$@" \
  "$here/stats_merge.sbatch")
echo "rio10 stats: shards job $array_job (array 0-$((shards - 1))), merge job ${merge_job%%;*}" \
  "-> $RIO10_OUT_DIR/stats.txt"
