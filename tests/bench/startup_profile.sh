#!/bin/sh
# Where the start-up of one command goes: the dynamic loader's own statistics (LD_DEBUG, in
# TSC cycles), the shared objects it loaded (dlopen included), and with perf a flat profile by
# shared object (loader, kernel, the libraries' static initialisers, rio10 itself).
#   tests/bench/startup_profile.sh build/rio10 version
# Figures go to docs/PERFORMANCE.md ("Start-up").
set -eu
[ $# -ge 1 ] || { echo "usage: $0 COMMAND [ARGS...]" >&2; exit 2; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

echo "== loader statistics"
LD_DEBUG=statistics LD_DEBUG_OUTPUT="$work/stats" "$@" > /dev/null
grep -h -E 'total startup time|time needed for relocation|number of relocations:|relative relocations|time needed to load' \
  "$work"/stats.* | sed 's/^ *[0-9]*:[[:space:]]*/  /'

echo "== shared objects loaded"
LD_DEBUG=files LD_DEBUG_OUTPUT="$work/files" "$@" > /dev/null
grep -h -E 'file=.*(needed by|dynamically loaded by)' "$work"/files.* | sed 's/.*file=\([^ ]*\).*/\1/' | xargs -n1 basename \
  | sort -u > "$work/objects"
echo "  $(wc -l < "$work/objects") objects"

if command -v perf > /dev/null 2>&1; then
  echo "== perf, share of samples by shared object (top 12)"
  if perf record -q -o "$work/perf.data" -F 20000 "$@" > /dev/null 2> "$work/perf.err"; then
    perf report -i "$work/perf.data" --no-children --sort dso -g none 2> /dev/null \
      | grep -E '^ +[0-9]' | head -12
  else
    echo "  perf record failed: $(head -1 "$work/perf.err")"
  fi
fi
