#!/bin/sh
# scripts/durability.sh -- 'make durability': the sustaining formulation on
# the reference vehicle and NEDC (configs/durability.ini: fuel against the
# fuel cell's degradation, charge sustenance a constraint) with the DP and
# ECMS benchmarks, and its least-fuel row picked; DURABILITY_DIR is started
# afresh.
#
# Environment (the Makefile passes its variables of the same names):
#   PMOPT              the program (default build/pmopt)
#   DURABILITY_DIR     the run directory (default build/durability)
#   DURABILITY_CONFIG  the configuration (default configs/durability.ini)
#   DURABILITY_OPTS    more options of the campaign (a budget, --cycle, --set)
# Exit status: that of the first step that failed (0 when all ran).
set -eu
PMOPT=${PMOPT:-build/pmopt}
DURABILITY_DIR=${DURABILITY_DIR:-build/durability}
DURABILITY_CONFIG=${DURABILITY_CONFIG:-configs/durability.ini}
DURABILITY_OPTS=${DURABILITY_OPTS:-}

step() {
    echo "$*"
    "$@"
}

rm -rf "$DURABILITY_DIR"
# shellcheck disable=SC2086 # the option string is words
step "$PMOPT" optimize "$DURABILITY_CONFIG" --out "$DURABILITY_DIR" --benchmarks $DURABILITY_OPTS
step "$PMOPT" pick "$DURABILITY_DIR" --by sustaining --out "$DURABILITY_DIR/picked.ini"
echo "report:               $DURABILITY_DIR/report.md"
