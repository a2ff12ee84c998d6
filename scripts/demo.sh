#!/usr/bin/env bash
# The README's main command: installs what is needed, builds, then runs `rio10 demo`
# (synthetic RIO10 world, baselines, stats, reports, local leaderboard). Extra arguments go to
# `rio10 demo` (see `build/rio10 demo --help`), e.g. `--db postgresql://USER@HOST/DB` for a
# PostgreSQL leaderboard instead of DIR/leaderboard.sqlite.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/setup.sh"
exec "$RIO10_BUILD/rio10" demo "$@"
