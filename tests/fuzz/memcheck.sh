#!/bin/sh
# tests/fuzz/memcheck.sh PMOPT DIR -- a short campaign and the commands
# that follow it, plus a few bad inputs, each under valgrind memcheck
# (--leak-check=full; definite, indirect and possible leaks count as
# errors; libgomp's still-reachable thread pool does not).  Every command
# must end with its expected status (0, or 2 for bad input) and valgrind
# must report nothing (it would exit 99).  Uses tests/data/cfg_small.ini
# (a 130 s cycle at 50 ms) so that it ends in about half a minute.
# Called by 'make memcheck' (tests/fuzz/fuzz.mk).
set -u
pmopt=$1
dir=$2
rm -rf "$dir"
mkdir -p "$dir"
vg="valgrind -q --leak-check=full --show-leak-kinds=definite,indirect,possible \
    --errors-for-leak-kinds=definite,indirect,possible --error-exitcode=99"
fails=0
n=0
check() { # WANT ARGS...: runs "pmopt ARGS" under valgrind
    want=$1
    shift
    n=$((n + 1))
    $vg "$pmopt" "$@" > "$dir/out.$n" 2> "$dir/err.$n"
    rc=$?
    if [ "$rc" -ne "$want" ]; then
        echo "memcheck: pmopt $* -> status $rc (want $want; 99 = valgrind error)"
        grep '==[0-9]*==' "$dir/err.$n" | head -n 30
        fails=$((fails + 1))
    fi
}
start=$(date +%s)
check 0 optimize tests/data/cfg_small.ini --out "$dir/run" --pop 8 --generations 2 \
    --threads 1 --quiet
check 0 pick "$dir/run" --by knee --out "$dir/picked.ini"
check 0 pick "$dir/run" --by weights=1,0 --out "$dir/fuel.ini"
check 0 codegen "$dir/picked.ini" --out "$dir/picked.h"
check 0 simulate tests/data/cfg_small.ini --params "$dir/picked.ini" --fidelity dynamic \
    --out "$dir/sim"
check 0 simulate tests/data/cfg_small.ini --params "$dir/fuel.ini"
check 0 demand configs/reference.ini
check 2 demand tests/data/bad_cfg_lut_order.ini
check 2 simulate tests/data/cfg_small.ini --params tests/data/bad_params_order.ini
check 2 pick tests/data/bad_run_short_row --by knee --out "$dir/bad.ini"
check 2 optimize tests/data/bad_cfg_bounds_inverted.ini --out "$dir/badrun" --pop 4 \
    --generations 1 --threads 1 --quiet
check 2 codegen tests/data/bad_params_dup_mode.ini --out "$dir/bad.h"
end=$(date +%s)
echo "memcheck: $n commands under valgrind, $fails failed, $((end - start)) s"
[ "$fails" -eq 0 ]
