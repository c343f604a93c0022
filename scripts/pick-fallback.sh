#!/bin/sh
# scripts/pick-fallback.sh -- the pick of a class's campaign in the
# drive-pattern pipeline (scripts/patterns.sh):
#   1. the least-fuel charge-sustaining row, as 'make run' picks;
#   2. where the run has none (a short search, or a class whose load the
#      fuel cell cannot carry), the row of least SoC penalty
#      (--by weights=0,1), the nearest to it by the paper's own measure;
#   3. where the front is empty (no set keeps the SoCs in their windows on
#      the class's joined segments), a copy of FALLBACK.ini; without
#      FALLBACK.ini that is a failure.
#
#   scripts/pick-fallback.sh RUN OUT.ini [FALLBACK.ini]
#
# Prints each step; pick's output of the step that ran is in RUN/pick.txt,
# its refusal in RUN/pick.err.  Environment: PMOPT (default build/pmopt).
# Exit status: 0 OUT.ini written (by one of the three), 1 nothing picked
# and no FALLBACK.ini, 2 bad usage.
set -eu
PMOPT=${PMOPT:-build/pmopt}
if [ $# -lt 2 ] || [ $# -gt 3 ]; then
    echo "pick-fallback: usage: scripts/pick-fallback.sh RUN OUT.ini [FALLBACK.ini]" >&2
    exit 2
fi
run=$1
out=$2
fallback=${3:-}

echo "$PMOPT pick $run --by sustaining --out $out"
if "$PMOPT" pick "$run" --by sustaining --out "$out" > "$run/pick.txt" 2> "$run/pick.err"; then
    exit 0
fi
cat "$run/pick.err"
echo "  -> $PMOPT pick $run --by weights=0,1 (least SoC penalty)"
if "$PMOPT" pick "$run" --by weights=0,1 --out "$out" > "$run/pick.txt" 2> "$run/pick.err"; then
    exit 0
fi
cat "$run/pick.err"
if [ -z "$fallback" ]; then
    echo "pick-fallback: $run: nothing to pick and no fallback set" >&2
    exit 1
fi
echo "  -> no feasible set: the class keeps $fallback"
cp "$fallback" "$out"
