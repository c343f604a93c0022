#!/bin/sh
# tests/fuzz/run.sh NAME SECONDS FUZZ_DIR [LIBFUZZER OPTIONS...]
# Runs $FUZZ_DIR/fuzz_NAME for SECONDS on the working corpus
# $FUZZ_DIR/corpus-NAME (first refreshed from tests/fuzz/corpus/NAME; the
# repository is only read).  Prints one line with the executions, or the
# crash report and exit status 1.  tests/fuzz/NAME.dict, when present, is
# passed as the libFuzzer dictionary.  Called by tests/fuzz/fuzz.mk.
set -u
name=$1
secs=$2
dir=$3
shift 3
corpus=$dir/corpus-$name
log=$dir/fuzz_$name.log
mkdir -p "$corpus"
for f in tests/fuzz/corpus/"$name"/*; do
    [ -f "$f" ] || continue
    b=$(basename "$f")
    [ -e "$corpus/$b" ] || cp "$f" "$corpus/$b"
done
dict=
[ -f tests/fuzz/"$name".dict ] && dict=-dict=tests/fuzz/"$name".dict
if "$dir/fuzz_$name" "$@" $dict -max_total_time="$secs" -artifact_prefix="$dir/crash-$name-" \
       "$corpus" >"$log" 2>&1; then
    execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -n 1)
    cov=$(grep -E '^#[0-9]+' "$log" | tail -n 1 | sed -n 's/.*cov: \([0-9]*\).*/\1/p')
    n_corpus=$(ls "$corpus" | wc -l)
    echo "fuzz $name: ok, $secs s, ${execs:-?} executions, cov ${cov:-?}, corpus $n_corpus files"
else
    echo "fuzz $name: FAILED (log $log)"
    grep -E -A40 'ERROR:|fuzz property failed|runtime error|SUMMARY' "$log" | head -n 80
    ls "$dir"/crash-"$name"-* 2>/dev/null
    exit 1
fi
