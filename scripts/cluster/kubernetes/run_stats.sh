#!/usr/bin/env bash
# Runs `rio10 stats` on Kubernetes (docs/CLUSTER.md): the Indexed Job of N shard pods, then the
# merge Job once every index succeeded; prints the merge's log. Needs kubectl with access to
# the namespace (KUBECTL="kubectl -n rio10" chooses one) and the claims the manifests name.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
read -r -a kubectl <<< "${KUBECTL:-kubectl}"
poll_s="${RIO10_POLL_S:-30}"

# Waits until job $1 is Complete (0) or Failed (1).
wait_for_job() {
  local conditions
  while true; do
    conditions=$("${kubectl[@]}" get job "$1" \
      -o jsonpath='{range .status.conditions[?(@.status=="True")]}{.type} {end}')
    case " $conditions " in
      *" Complete "*) return 0 ;;
      *" Failed "*) echo "run_stats.sh: job/$1 failed: kubectl describe job/$1" >&2; return 1 ;;
    esac
    sleep "$poll_s"
  done
}

"${kubectl[@]}" delete job rio10-stats-shards rio10-stats-merge --ignore-not-found
"${kubectl[@]}" apply -f "$here/stats-shards-job.yaml"
wait_for_job rio10-stats-shards
"${kubectl[@]}" apply -f "$here/stats-merge-job.yaml"
status=0
wait_for_job rio10-stats-merge || status=1
"${kubectl[@]}" logs job/rio10-stats-merge
exit "$status"
