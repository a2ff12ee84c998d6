#!/usr/bin/env bash
# `rio10 stats` as a Slurm job array: array task K computes shard K/N of the frames
# (docs/CLUSTER.md). submit_stats.sh queues it with the merge job that waits for it; by hand:
#   sbatch --array=0-15 --export=ALL,RIO10_DATA=/shared/rio10 stats_shards.sbatch
# Edit the #SBATCH lines for your cluster (partition, account, time, memory) and the defaults
# below, or set them in the environment (sbatch exports it).
#SBATCH --job-name=rio10-stats
#SBATCH --array=0-7
#SBATCH --cpus-per-task=2
#SBATCH --mem=8G
#SBATCH --time=08:00:00
#SBATCH --output=rio10-stats-%A_%a.log
set -euo pipefail

RIO10="${RIO10:-rio10}"                            # the rio10 executable
RIO10_DATA="${RIO10_DATA:-/shared/rio10}"          # dataset ROOT, readable on every node
RIO10_SPLIT="${RIO10_SPLIT:-val test}"             # what --split takes: splits, sequence ids
RIO10_GROUND_TRUTH="${RIO10_GROUND_TRUTH:-}"       # hidden test poses (pose file), if any
RIO10_OUT_DIR="${RIO10_OUT_DIR:-$PWD/rio10-stats}" # shard files and stats.txt, on a shared disk

# Shard K of N: K = the array task id (minus RIO10_FIRST_TASK for arrays such as --array=1-N),
# N = RIO10_SHARDS, else the array's size. Set RIO10_SHARDS when rerunning some tasks
# (sbatch --array=5,9): the rerun array is smaller than N.
: "${SLURM_ARRAY_TASK_ID:?run as a job array task: sbatch --array=0-N-1 $0}"
shard_index=$(( SLURM_ARRAY_TASK_ID - ${RIO10_FIRST_TASK:-0} ))
shard_count="${RIO10_SHARDS:-${SLURM_ARRAY_TASK_COUNT:?SLURM_ARRAY_TASK_COUNT is not set}}"

mkdir -p "$RIO10_OUT_DIR"
read -r -a split <<< "$RIO10_SPLIT"
args=(stats --data "$RIO10_DATA" --split "${split[@]}" --out "$RIO10_OUT_DIR/stats.txt"
      --shard "$shard_index/$shard_count" --jobs "${SLURM_CPUS_PER_TASK:-0}")
[[ -n "$RIO10_GROUND_TRUTH" ]] && args+=(--ground-truth "$RIO10_GROUND_TRUTH")
echo "rio10-stats: array task ${SLURM_ARRAY_TASK_ID} -> shard $shard_index/$shard_count" >&2
exec "$RIO10" "${args[@]}"
