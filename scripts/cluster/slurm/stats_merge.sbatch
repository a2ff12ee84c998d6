#!/usr/bin/env bash
# Merges the shard files of stats_shards.sbatch into RIO10_OUT_DIR/stats.txt (docs/CLUSTER.md).
# submit_stats.sh queues it with --dependency=afterok on the array; after a failed task, rerun
# that task (sbatch --array=K stats_shards.sbatch with the same RIO10_SHARDS) and then this.
#SBATCH --job-name=rio10-stats-merge
#SBATCH --cpus-per-task=1
#SBATCH --mem=2G
#SBATCH --time=00:30:00
#SBATCH --output=rio10-stats-merge-%j.log
set -euo pipefail

RIO10="${RIO10:-rio10}"
RIO10_OUT_DIR="${RIO10_OUT_DIR:-$PWD/rio10-stats}"
: "${RIO10_SHARDS:?set RIO10_SHARDS to N, the number of shards}"

shopt -s nullglob
shards=("$RIO10_OUT_DIR"/stats.shard-*-of-"$RIO10_SHARDS".txt)
if (( ${#shards[@]} == 0 )); then
  echo "rio10-stats-merge: no $RIO10_OUT_DIR/stats.shard-*-of-$RIO10_SHARDS.txt" >&2
  exit 1
fi
exec "$RIO10" stats --merge "${shards[@]}" --out "$RIO10_OUT_DIR/stats.txt"
