#!/bin/sh
# golden.sh PMOPT OUT -- every product pipeline of pmopt at a small budget,
# its outputs written under OUT (created afresh) with the provenance masked,
# for tests/system/test_golden.c to compare byte for byte with
# tests/golden/expected/.
#
# Regenerating the goldens (only for an intentional change of an output; the
# commit says which output changed and why), from the repository root:
#     make golden            (= sh tests/golden/golden.sh build/pmopt tests/golden/expected)
#
# What runs (seed 1, 2 threads; results do not depend on the thread count):
#   reference/  'make run': optimize configs/reference.ini --benchmarks on its
#               NEDC, pick --by sustaining (which a 24-evaluation front cannot
#               satisfy: its one-line refusal and exit 2 are outputs too) and
#               --by sustaining=1000, codegen, simulate --out; codegen --a2l
#               against a Cortex-M4 image built with the header
#   paper/      the same on configs/paper.ini (pick --by knee, fig 24 Case 1),
#               with --seed-params, and 'study priority' on its run
#   durability/ 'make durability': optimize configs/durability.ini
#               --benchmarks, pick --by sustaining
#   sweep/      sweep --sc-parallel 1,2 --benchmarks --pick knee with a --set
#   dp/, ecms/  the baselines on a small grid
#   patterns/, evaluate/  patterns on two cycles, the multi-set header, and
#               evaluate of a single and a multi-set controller on two cycles
#               with a small DP grid
#   simulate --charge-balance, verify --out, demand
# The campaigns other than reference/ run on one ECE-15 (195 s, --cycle) so
# that the DP of --benchmarks stays cheap; every command's stdout, stderr and
# exit status are kept as NAME.txt, NAME.err, NAME.rc.
#
# Masked (the only differences between two runs of the same code):
#   - the value of every 'KEY=VALUE' / 'KEY = VALUE' line whose KEY ends in
#     wall_s or wall_ms, or is evals_per_s (elapsed time);
#   - in CSV files, the values of the columns whose name ends in wall_s;
#   - in report.md, the time after "N threads, " and after "total wall time",
#     and the cells of a table column headed "wall [s]" (elapsed time);
#   - "pmopt VERSION" and "pmopt codegen VERSION" and the value of
#     pmopt_version (the program's version; a hash over a file that holds it,
#     such as a generated header's "file hash" of multiset.ini, still changes
#     with it);
#   - the absolute directory of the cycle files (manifests record a --cycle as
#     an absolute path) is written as CYCLES/.
# Every other path is relative (the commands run inside OUT, beside symbolic
# links to configs/ and the cycles, which are removed afterwards).  Not kept:
# the plots gnuplot draws (*.png, *.svg) and its messages (*.log): they are
# gnuplot's bytes, and the *.gp scripts and data files that make them are
# compared.
set -eu
[ $# -eq 2 ] || { echo "usage: golden.sh PMOPT OUT" >&2; exit 2; }
root=$(cd "$(dirname "$0")/../.." && pwd)
pmopt=$(cd "$(dirname "$1")" && pwd)/$(basename "$1")
cycles_dir=$(cd "$root/../shared/cycles" && pwd -P)
out=$2
rm -rf "$out"
mkdir -p "$out"
cd "$out"
ln -s "$root/configs" configs
ln -s "$cycles_dir" cycles

# q NAME ARGS...: pmopt ARGS with stdout, stderr and exit status kept
q() {
    name=$1
    shift
    rc=0
    "$pmopt" "$@" > "$name.txt" 2> "$name.err" || rc=$?
    echo "$rc" > "$name.rc"
}
ece=cycles/ece15.csv

mkdir -p reference
q reference/optimize optimize configs/reference.ini --out reference/run --pop 8 --generations 2 \
  --seed 1 --threads 2 --benchmarks --quiet
q reference/pick_default pick reference/run --by sustaining --out reference/picked_default.ini
q reference/pick pick reference/run --by sustaining=1000 --out reference/picked.ini
q reference/codegen codegen reference/picked.ini --out reference/pm_params_picked.h --symbol pm_picked
q reference/simulate simulate configs/reference.ini --params reference/picked.ini \
  --out reference/picked_closed_loop
# the firmware image that holds the generated set, for the A2L's address
cat > reference/use.c <<'EOF'
#include "pm.h"
#include "pm_params_picked.h"
int pil_main(void);
int pil_main(void)
{
    pm_state st;
    size_t bad = 0;
    pm_inputs in = {1, 0.5, 0.5};
    pm_outputs out;
    if (pm_init(&st, &pm_picked_params, &bad) != PM_OK) {
        return 1;
    }
    return (int)pm_step(&st, &pm_picked_params, &in, &out);
}
EOF
arm-none-eabi-gcc -mcpu=cortex-m4 -mthumb -mfloat-abi=hard -mfpu=fpv4-sp-d16 -std=c99 -O2 \
  -I"$root/controller" -Ireference -I"$root/tests/pil" --specs=nano.specs -nostartfiles \
  -T "$root/tests/pil/pil_link.ld" "$root/tests/pil/pil_startup.c" "$root/tests/pil/pil_semihost.c" \
  reference/use.c "$root/controller/pm_ctrl.c" "$root/controller/pm_modes.c" \
  "$root/controller/pm_valid.c" -o reference/fw.elf
q reference/a2l codegen reference/picked.ini --a2l reference/pm_picked.a2l --elf reference/fw.elf \
  --symbol pm_picked
rm -f reference/use.c reference/fw.elf

mkdir -p paper
q paper/optimize optimize configs/paper.ini --cycle "$ece" --out paper/run --pop 8 --generations 2 \
  --seed 1 --threads 2 --seed-params configs/nonoptimal.ini --benchmarks --quiet
q paper/pick pick paper/run --by knee --out paper/picked.ini
q paper/codegen codegen paper/picked.ini --out paper/pm_params_picked.h --symbol pm_picked \
  --real float
q paper/simulate simulate configs/paper.ini --cycle "$ece" --params paper/picked.ini \
  --out paper/picked_closed_loop
q paper/study study priority paper/run --out paper/study

mkdir -p durability
q durability/optimize optimize configs/durability.ini --cycle "$ece" --out durability/run --pop 8 \
  --generations 2 --seed 1 --threads 2 --benchmarks --quiet
q durability/pick pick durability/run --by sustaining --out durability/picked.ini

q sweep sweep configs/reference.ini --cycle "$ece" --sc-parallel 1,2 --out sweep --pick knee \
  --pop 4 --generations 1 --seed 1 --threads 2 --set battery.r_s_Ohm=0.16 --benchmarks --quiet

q dp dp configs/reference.ini --cycle "$ece" --out dp --grid-bat 21 --grid-sc 25 --threads 2
q ecms ecms configs/reference.ini --cycle "$ece" --out ecms

q patterns patterns cycles/nedc_r83.csv cycles/udds.csv --out patterns --k 2
for k in 1 2; do
    mkdir -p "patterns/class_$k"
    cp reference/picked.ini "patterns/class_$k/picked.ini"
done
q patterns_codegen codegen patterns/multiset.ini --out patterns/pm_multi_patterns.h \
  --symbol pm_patterns
q evaluate evaluate configs/reference.ini --params reference/picked.ini \
  --params patterns/multiset.ini --cycles cycles/nedc_r83.csv cycles/udds.csv --out evaluate \
  --dp-grid-bat 21 --dp-grid-sc 25 --threads 2

q charge_balance simulate configs/reference.ini --charge-balance
q verify verify --out verify
q demand demand configs/reference.ini

rm -f configs cycles
find . \( -name '*.png' -o -name '*.svg' -o -name '*.log' \) -exec rm -f {} +

# the masks (see the header)
find . -type f | LC_ALL=C sort | while read -r f; do
    grep -Iq . "$f" 2>/dev/null || continue
    awk -v cyc="$cycles_dir/" -v csv="$(case $f in *.csv) echo 1;; *) echo 0;; esac)" '
    function mask_kv(line,   k) {
        if (match(line, /^[A-Za-z0-9_.]+ ?= ?/)) {
            k = substr(line, 1, RLENGTH)
            sub(/ ?= ?$/, "", k)
            if (k ~ /(wall_s|wall_ms)$/ || k == "evals_per_s" || k == "pmopt_version") {
                return substr(line, 1, RLENGTH) "(masked)"
            }
        }
        return line
    }
    {
        line = $0
        while ((i = index(line, cyc)) > 0) {
            line = substr(line, 1, i - 1) "CYCLES/" substr(line, i + length(cyc))
        }
        if (csv == 1) {
            n = split(line, f, ",")
            if (FNR == 1) {
                nw = 0
                for (j = 1; j <= n; ++j) { if (f[j] ~ /wall_s$/) { w[++nw] = j } }
            } else if (nw > 0) {
                for (j = 1; j <= nw; ++j) { if (w[j] <= n) { f[w[j]] = "(masked)" } }
                line = f[1]
                for (j = 2; j <= n; ++j) { line = line "," f[j] }
            }
            print line
            next
        }
        line = mask_kv(line)
        gsub(/pmopt [0-9]+\.[0-9]+\.[0-9]+/, "pmopt (version)", line)
        gsub(/pmopt codegen [0-9]+\.[0-9]+\.[0-9]+/, "pmopt codegen (version)", line)
        if (line ~ /^- [0-9]+ evaluations, .* threads, [0-9.]+ s$/) {
            sub(/, [0-9.]+ s$/, ", (masked) s", line)
        }
        sub(/total wall time [0-9.]+ s/, "total wall time (masked) s", line)
        if (line ~ /^\|/) {
            n = split(line, c, "|")
            if (n > 2 && line ~ /\| wall \[s\] \|/) {
                tw = 0
                for (j = 1; j <= n; ++j) { if (c[j] == " wall [s] ") { tw = j } }
            } else if (tw > 0 && tw <= n && c[tw] !~ /^ ?-+ ?$/) {
                c[tw] = " (masked) "
                line = c[1]
                for (j = 2; j <= n; ++j) { line = line "|" c[j] }
            }
        } else {
            tw = 0
        }
        print line
    }' "$f" > "$f.masked"
    mv "$f.masked" "$f"
done
