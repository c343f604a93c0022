#!/bin/sh
# manpages.sh PMOPT OUTDIR -- writes OUTDIR/pmopt.1 and OUTDIR/pmopt-COMMAND.1
# for every command 'PMOPT --help' lists, from the program's own help text:
# the usage lines become SYNOPSIS, the rest DESCRIPTION (as printed).  The
# same program gives the same pages (no dates).  Each page is written to a
# temporary name and renamed.
set -eu
pmopt=$1
out=$2
mkdir -p "$out"
version=$("$pmopt" --version | sed 's/^pmopt //')

# roff-safe text: backslashes doubled, a leading '.' or "'" protected
roff() {
  sed -e 's/\\/\\e/g' -e "s/^\\([.']\\)/\\\\\\&\\1/"
}

page() { # NAME TITLE HELP-FILE
  name=$1 title=$2 help=$3
  tmp="$out/$name.1.tmp"
  {
    printf '.TH %s 1 "" "pmopt %s" "pmopt manual"\n' "$(echo "$name" | tr a-z A-Z)" "$version"
    printf '.SH NAME\n%s \\- %s\n' "$name" "$title"
    printf '.SH SYNOPSIS\n.nf\n'
    sed -n '/^usage:/,/^$/p' "$help" | sed -e 's/^usage: //' -e 's/^ *//' -e '/^$/d' | roff
    printf '.fi\n.SH DESCRIPTION\n.nf\n'
    sed '1,/^$/d' "$help" | roff
    printf '.fi\n.SH SEE ALSO\n'
    if [ "$name" = pmopt ]; then
      printf 'pmopt-COMMAND(1) for each command; README.md of the pmopt sources\n'
    else
      printf 'pmopt(1)\n'
    fi
  } > "$tmp"
  mv "$tmp" "$out/$name.1"
}

help="$out/.help.txt"
"$pmopt" --help > "$help"
page pmopt "power management design for a fuel-cell, battery and supercapacitor vehicle" "$help"
sed -n '/^commands:/,/^$/p' "$help" | sed '1d;/^$/d' | while read -r cmd summary; do
  "$pmopt" "$cmd" --help > "$help.$cmd"
  page "pmopt-$cmd" "$summary" "$help.$cmd"
  rm -f "$help.$cmd"
done
rm -f "$help"
