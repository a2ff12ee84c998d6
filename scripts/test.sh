#!/usr/bin/env bash
# The README's test command: installs what is needed, builds, runs every CTest suite.
# Suites labelled `slow` run too unless RIO10_SKIP_SLOW=1.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/setup.sh"
ctest_args=(--test-dir "$RIO10_BUILD" --output-on-failure -j "$(nproc)")
[[ "${RIO10_SKIP_SLOW:-0}" == 1 ]] && ctest_args+=(-LE slow)
ctest "${ctest_args[@]}"
