#!/bin/sh
# manpages.sh PMOPT OUTDIR -- writes OUTDIR/pmopt.1 and OUTDIR/pmopt-COMMAND.1
# for every command 'PMOPT --help' lists, each rendered by the program from
# its option table ('pmopt help --man [COMMAND]'): the same program gives
# the same pages.  Each page is written to a temporary name and renamed.
set -eu
pmopt=$1
out=$2
mkdir -p "$out"
"$pmopt" help --man > "$out/pmopt.1.tmp"
mv "$out/pmopt.1.tmp" "$out/pmopt.1"
"$pmopt" --help | sed -n '/^Commands:/,/^$/p' | awk '/^  [a-z]/ { print $1 }' |
  while read -r cmd; do
    "$pmopt" help --man "$cmd" > "$out/pmopt-$cmd.1.tmp"
    mv "$out/pmopt-$cmd.1.tmp" "$out/pmopt-$cmd.1"
  done
