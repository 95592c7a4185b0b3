#!/usr/bin/env bash
# mk/stage.sh NAME CMD...: run one stage of make test, then say how long it took (and add it to
# $STAGES_FILE, default build/test-stages.txt, which make test prints at its end).
set -uo pipefail
name=$1; shift
t0=$(date +%s)
"$@"
rc=$?
line=$(printf 'stage %-28s %5d s%s' "$name:" $(( $(date +%s) - t0 )) "$([ $rc -eq 0 ] || echo "  FAILED (exit $rc)")")
echo "$line"
out=${STAGES_FILE:-build/test-stages.txt}
mkdir -p "$(dirname "$out")" && echo "$line" >> "$out"
exit $rc
