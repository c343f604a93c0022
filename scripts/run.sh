#!/bin/sh
# scripts/run.sh -- the main job ('make run'): a campaign on the paper's
# reference set-up with the DP and ECMS benchmarks, its least-fuel
# charge-sustaining row picked and generated as a C header, the picked
# set's closed loop simulated for the plots; RUN_DIR is started afresh.
# Ends with where everything is, the picked set's fuel and stored-energy
# change, and the non-optimal set's charge-corrected fuel.
#
# Environment (the Makefile passes its variables of the same names):
#   PMOPT       the program (default build/pmopt)
#   RUN_DIR     the run directory (default build/run)
#   RUN_CONFIG  the configuration (default configs/reference.ini)
#   RUN_OPTS    options of both the campaign and the closed loop, e.g.
#               '--cycle short.csv --set objective.sustain_tol_kJ=50'
#   RUN_BUDGET  options of the campaign only, e.g. '--pop 8 --generations 2'
# Exit status: that of the first step that failed (0 when all ran).
set -eu
PMOPT=${PMOPT:-build/pmopt}
RUN_DIR=${RUN_DIR:-build/run}
RUN_CONFIG=${RUN_CONFIG:-configs/reference.ini}
RUN_OPTS=${RUN_OPTS:-}
RUN_BUDGET=${RUN_BUDGET:-}

# Prints a step, then runs it.
step() {
    echo "$*"
    "$@"
}

rm -rf "$RUN_DIR"
# shellcheck disable=SC2086 # the option strings are words
step "$PMOPT" optimize "$RUN_CONFIG" --out "$RUN_DIR" --benchmarks $RUN_OPTS $RUN_BUDGET
step "$PMOPT" pick "$RUN_DIR" --by sustaining --out "$RUN_DIR/picked.ini"
step "$PMOPT" codegen "$RUN_DIR/picked.ini" --out "$RUN_DIR/pm_params_picked.h" --symbol pm_picked
echo "$PMOPT simulate $RUN_CONFIG --params $RUN_DIR/picked.ini --out $RUN_DIR/picked_closed_loop${RUN_OPTS:+ $RUN_OPTS} > $RUN_DIR/picked_closed_loop.txt"
# shellcheck disable=SC2086
"$PMOPT" simulate "$RUN_CONFIG" --params "$RUN_DIR/picked.ini" \
    --out "$RUN_DIR/picked_closed_loop" $RUN_OPTS > "$RUN_DIR/picked_closed_loop.txt"
echo
echo "== make run: done"
echo "front (CSV):          $RUN_DIR/front.csv"
echo "plots:                $RUN_DIR/front.png $RUN_DIR/convergence.png $RUN_DIR/picked_closed_loop/closed_loop.png"
echo "report:               $RUN_DIR/report.md"
echo "picked parameters:    $RUN_DIR/picked.ini (the least-fuel charge-sustaining row)"
echo "generated C header:   $RUN_DIR/pm_params_picked.h"
echo "picked closed loop:   $RUN_DIR/picked_closed_loop.txt"
grep -E '^(fuel_kJ|de_store_kJ|fuel_sustain_kJ|fuel_sustain_each_kJ|unmet_kJ)=' "$RUN_DIR/picked_closed_loop.txt"
grep -E '^(nonopt_f1_sustain(_each)?|bench_dp_fast_f1|bench_ecms_f1) = ' "$RUN_DIR/manifest.ini"
