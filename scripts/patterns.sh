#!/bin/sh
# scripts/patterns.sh -- 'make patterns', the drive-pattern pipeline (README
# "Drive patterns"): classes from the training cycles ('pmopt patterns'),
# one campaign per class on its training segments (seeded with the set
# tuned on the NEDC alone, which gets the same budget), each class's pick
# (scripts/pick-fallback.sh), the multi-set header, and the evaluation of
# both controllers and the DP per cycle, held-out cycles included.
# PATTERNS_DIR is started afresh.
#
# Environment (the Makefile passes its variables of the same names):
#   PMOPT                the program (default build/pmopt)
#   PATTERNS_DIR         the output directory (default build/patterns)
#   PATTERNS_CONFIG      the configuration (default configs/reference.ini)
#   PATTERNS_CYCLES_DIR  where the cycles are, NAME.csv (default ../shared/cycles)
#   PATTERNS_TRAIN       the training cycles' names (default the seven below)
#   PATTERNS_HELDOUT     the held-out cycles' names (default the ten below)
#   PATTERNS_BUDGET      every campaign's budget (default --pop 24 --generations 12)
#   PATTERNS_OPTS        more options of 'pmopt patterns' (e.g. --k 3)
#   PATTERNS_DP          the DP grid of the evaluation (default 81 x 97)
# Exit status: 2 when the cycles are not there, else that of the first
# step that failed (0 when all ran).
set -eu
PMOPT=${PMOPT:-build/pmopt}
PATTERNS_DIR=${PATTERNS_DIR:-build/patterns}
PATTERNS_CONFIG=${PATTERNS_CONFIG:-configs/reference.ini}
PATTERNS_CYCLES_DIR=${PATTERNS_CYCLES_DIR:-../shared/cycles}
PATTERNS_TRAIN=${PATTERNS_TRAIN:-nedc_r83 udds hwfet us06 sc03 nycc japan_10_15}
PATTERNS_HELDOUT=${PATTERNS_HELDOUT:-artemis_urban artemis_rural artemis_motorway130 \
artemis_motorway150 la92 wltc_class3b wltc_class3_low wltc_class3b_medium wltc_class3b_high \
wltc_class3_extrahigh}
PATTERNS_BUDGET=${PATTERNS_BUDGET:---pop 24 --generations 12}
PATTERNS_OPTS=${PATTERNS_OPTS:-}
PATTERNS_DP=${PATTERNS_DP:---dp-grid-bat 81 --dp-grid-sc 97}
PICK="$(dirname "$0")/pick-fallback.sh"
export PMOPT

if [ ! -d "$PATTERNS_CYCLES_DIR" ]; then
    echo "make patterns: no $PATTERNS_CYCLES_DIR (expected the shared cycles; PATTERNS_CYCLES_DIR=DIR names another place)" >&2
    exit 2
fi

# The CSV paths of the cycles named in $1.
csv_of() {
    for c in $1; do
        printf '%s ' "$PATTERNS_CYCLES_DIR/$c.csv"
    done
}

step() {
    echo "$*"
    "$@"
}

dir=$PATTERNS_DIR
rm -rf "$dir"
train=$(csv_of "$PATTERNS_TRAIN")
all=$(csv_of "$PATTERNS_TRAIN $PATTERNS_HELDOUT")
echo "$PMOPT patterns $train--out $dir${PATTERNS_OPTS:+ $PATTERNS_OPTS} > $dir.txt"
# shellcheck disable=SC2086 # the lists and option strings are words
"$PMOPT" patterns $train --out "$dir" $PATTERNS_OPTS > "$dir.txt"
mv "$dir.txt" "$dir/patterns.txt"
cat "$dir/patterns.txt"

echo "$PMOPT optimize $PATTERNS_CONFIG --out $dir/nedc $PATTERNS_BUDGET --quiet > $dir/nedc.txt"
# shellcheck disable=SC2086
"$PMOPT" optimize "$PATTERNS_CONFIG" --out "$dir/nedc" $PATTERNS_BUDGET --quiet > "$dir/nedc.txt"
sh "$PICK" "$dir/nedc" "$dir/nedc_only.ini"

k=$(sed -n 's/^k=//p' "$dir/patterns.txt")
c=1
while [ "$c" -le "$k" ]; do
    run=$dir/class_$c
    echo "$PMOPT optimize $PATTERNS_CONFIG --cycle $dir/class_$c.csv --out $run --seed-params $dir/nedc_only.ini $PATTERNS_BUDGET --quiet"
    # shellcheck disable=SC2086
    "$PMOPT" optimize "$PATTERNS_CONFIG" --cycle "$dir/class_$c.csv" --out "$run" \
        --seed-params "$dir/nedc_only.ini" $PATTERNS_BUDGET --quiet > "$run.txt"
    mv "$run.txt" "$run/optimize.txt"
    sh "$PICK" "$run" "$run/picked.ini" "$dir/nedc_only.ini"
    c=$((c + 1))
done

step "$PMOPT" codegen "$dir/multiset.ini" --out "$dir/pm_multi_patterns.h" --symbol pm_patterns
echo "$PMOPT evaluate $PATTERNS_CONFIG --params $dir/nedc_only.ini --params $dir/multiset.ini --cycles $all$PATTERNS_DP --out $dir/evaluate > $dir/evaluate.txt"
# shellcheck disable=SC2086
"$PMOPT" evaluate "$PATTERNS_CONFIG" --params "$dir/nedc_only.ini" --params "$dir/multiset.ini" \
    --cycles $all $PATTERNS_DP --out "$dir/evaluate" > "$dir/evaluate.txt"
echo
echo "== make patterns: done"
echo "classes:        $dir/centroids.csv, windows.csv, features.png"
echo "multi-set:      $dir/multiset.ini -> $dir/pm_multi_patterns.h"
echo "evaluation:     $dir/evaluate/summary.md, evaluate.csv, gap.png"
grep -E '^(train|heldout)_' "$dir/evaluate.txt"
