#!/bin/sh
# scripts/install-deps.sh -- installs the Debian packages pmopt needs that
# are missing (apt-get update first), and does nothing when all are there.
# The targets of the Makefile that run something ('make test', 'make run',
# ...) call it; a plain build ('make all') never does.
#
#   scripts/install-deps.sh [GROUP...]   (default: base)
#
# Groups:
#   base      the build, the tests and the plots: SUNDIALS, inih, cmocka,
#             gnuplot, the Cortex-M toolchain and newlib, QEMU, cppcheck,
#             libzip (FMUs) and libmatio (MAT files); the FMI reference
#             simulator's build (libxml2, zlib, minizip) and xmllint, scipy
#             (the MAT test reads the files back), pkg-config (the install
#             test)
#   mpi       OpenMPI ('make mpi', pmopt-mpi)
#   fuzz      clang and its runtime, valgrind ('make fuzz', 'make memcheck')
#   valgrind  valgrind ('make valgrind')
# PMOPT_DEB_PKGS, when set, replaces the groups' lists (one list for a
# machine whose package names differ).
#
# Exit status: 0 everything is installed; 1 packages are missing and this
# is not root (one line names them and the command that installs them), or
# apt-get failed; 2 an unknown group.
set -eu

packages_of() {
    case "$1" in
    base) echo "libsundials-dev libinih-dev libcmocka-dev gnuplot-nox gcc-arm-none-eabi" \
               "libnewlib-arm-none-eabi qemu-system-arm cppcheck libzip-dev libmatio-dev" \
               "libxml2-dev zlib1g-dev libminizip-dev libxml2-utils python3-scipy pkg-config" ;;
    mpi) echo "openmpi-bin libopenmpi-dev" ;;
    fuzz) echo "clang libclang-rt-14-dev valgrind" ;;
    valgrind) echo "valgrind" ;;
    *) echo "install-deps: unknown group '$1' (expected base, mpi, fuzz or valgrind)" >&2
       exit 2 ;;
    esac
}

[ $# -gt 0 ] || set -- base
wanted=""
for group in "$@"; do
    list=$(packages_of "$group")
    wanted="$wanted $list"
done
if [ -n "${PMOPT_DEB_PKGS:-}" ]; then
    wanted=$PMOPT_DEB_PKGS
fi

missing=""
for p in $wanted; do
    if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed'; then
        missing="$missing $p"
    fi
done
[ -n "$missing" ] || exit 0

if [ "$(id -u)" -ne 0 ]; then
    echo "install-deps: missing Debian packages:$missing (not root: run 'apt-get install$missing' as root, or this again as root)" >&2
    exit 1
fi
echo "install-deps: installing$missing (apt-get, this can take a few minutes)"
apt-get update -qq
# shellcheck disable=SC2086 # the list is words
DEBIAN_FRONTEND=noninteractive apt-get install -y -qq $missing >/dev/null
