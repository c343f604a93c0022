/*
 * test_install.c -- 'make install' into a temporary DESTDIR (PREFIX
 * /opt/pmopt): the program runs from there, every command has its man page
 * (roff that man renders), the configurations and the controller's
 * firmware sources and headers are there, and a program outside the tree
 * (tests/install_consumer_main.c) builds against the installed controller
 * with nothing but pkg-config's flags and a header the installed pmopt
 * generated from the installed non-optimal set.  At standstill its
 * fuel-cell request ramps by Ratelimit_FC * Ts per sample from 0 A in mode
 * stand_normal (pm_core.h's rate limiter, closed form).
 */
#define _POSIX_C_SOURCE 200809L
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "test_util.h"

#define PREFIX "/opt/pmopt"

static char g_dir[512];

static int setup(void **state)
{
    (void)state;
    char rel[400], cwd[4096];
    if (scratch_dir_create(rel, sizeof rel, "test_install") != 0 || getcwd(cwd, sizeof cwd) == NULL) {
        return -1;
    }
    /* absolute: the consumer is built in its own directory */
    int w = rel[0] == '/' ? snprintf(g_dir, sizeof g_dir, "%s", rel)
                          : snprintf(g_dir, sizeof g_dir, "%.100s/%.400s", cwd, rel);
    return w > 0 && (size_t)w < sizeof g_dir ? 0 : -1;
}

static int teardown(void **state)
{
    (void)state;
    return scratch_dir_remove(g_dir);
}

static void installs_and_a_program_builds_against_it(void **state)
{
    (void)state;
    if (!have_tool("pkg-config")) {
        fail_msg("pkg-config is not installed (expected the Debian package from 'make deps')");
    }
    char dest[1024], root[1200], log[1200];
    snprintf(dest, sizeof dest, "%s/dest", g_dir);
    snprintf(root, sizeof root, "%s" PREFIX, dest);
    snprintf(log, sizeof log, "%s/install.log", g_dir);
    if (sh("make --no-print-directory install BUILD='%s' DESTDIR='%s' PREFIX=" PREFIX
           " > '%s' 2>&1",
           build_dir(), dest, log) != 0) {
        char text[8192];
        read_into(log, text, sizeof text);
        fail_msg("make install: %s", text);
    }
    /* the program, the data, the pages */
    assert_int_equal(sh("'%s/bin/pmopt' --version | grep -q '^pmopt '", root), 0);
    static const char *const files[] = {
        "share/pmopt/configs/reference.ini", "share/pmopt/configs/nonoptimal.ini",
        "share/pmopt/controller/pm_ctrl.c",  "share/pmopt/controller/pm_modes.c",
        "share/pmopt/controller/pm_valid.c", "share/pmopt/controller/pm_core.h",
        "share/pmopt/controller/example/pm_example.c", "include/pmopt/pm.h",
        "include/pmopt/pm_core.h",          "include/pmopt/pm_multi.h",
        "lib/libpmopt-controller.a",        "lib/pkgconfig/pmopt-controller.pc",
        "share/man/man1/pmopt.1",           "share/man/man1/pmopt-fmu.1",
        "share/man/man1/pmopt-simulate.1",  "share/man/man1/pmopt-codegen.1"};
    for (size_t k = 0; k < sizeof files / sizeof files[0]; ++k) {
        char p[1400];
        snprintf(p, sizeof p, "%s/%s", root, files[k]);
        if (!exists(p)) {
            fail_msg("not installed: %s", p);
        }
    }
    /* one page per command, each rendered with its synopsis */
    assert_int_equal(sh("'%s/bin/pmopt' --help | sed -n '/^Commands:/,/^$/p' | "
                        "awk '/^  [a-z]/ { print $1 }' | while read -r c; do "
                        "[ -f '%s/share/man/man1/pmopt-'$c.1 ] || exit 1; done",
                        root, root),
                     0);
    if (have_tool("man")) {
        assert_int_equal(sh("MANWIDTH=100 man -l '%s/share/man/man1/pmopt-fmu.1' 2> /dev/null | "
                            "grep -q 'co-simulation FMU (FMI 2.0 / 3.0)'",
                            root),
                         0);
    }
    /* the firmware sources build alone (the embedded build's flags) */
    assert_int_equal(sh("cd '%s/share/pmopt/controller' && cc " STRICT_FLAGS
                        " -DPM_FIRMWARE_ONLY -fsyntax-only pm_ctrl.c pm_modes.c pm_valid.c",
                        root),
                     0);
    /* a program outside the tree, through pkg-config */
    char hdr[1200], exe[1200], out[1200];
    snprintf(hdr, sizeof hdr, "%s/cons.h", g_dir);
    snprintf(exe, sizeof exe, "%s/consumer", g_dir);
    snprintf(out, sizeof out, "%s/consumer.txt", g_dir);
    assert_int_equal(sh("'%s/bin/pmopt' codegen '%s/share/pmopt/configs/nonoptimal.ini' --out '%s' "
                        "--symbol cons > /dev/null",
                        root, root, hdr),
                     0);
    assert_int_equal(sh("PKG_CONFIG_PATH='%s/lib/pkgconfig' PKG_CONFIG_SYSROOT_DIR='%s' "
                        "pkg-config --validate pmopt-controller",
                        root, dest),
                     0);
    /* built in its own directory, from a copy: nothing of the tree on its paths
     * ($PMOPT_CFLAGS: the build's own, e.g. the sanitizers the library has) */
    const char *cflags = getenv("PMOPT_CFLAGS");
    int rc = sh("cp tests/install_consumer_main.c '%s/consumer.c' && cd '%s' && cc " STRICT_FLAGS
                " %s '-DCONSUMER_HEADER=\"cons.h\"' consumer.c "
                "$(PKG_CONFIG_PATH='%s/lib/pkgconfig' PKG_CONFIG_SYSROOT_DIR='%s' pkg-config "
                "--cflags --libs pmopt-controller) -o '%s'",
                g_dir, g_dir, cflags != NULL ? cflags : "", root, dest, exe);
    assert_int_equal(rc, 0);
    assert_int_equal(sh("'%s' 3 0.6 0.65 > '%s'", exe, out), 0);
    /* the closed form: stand_normal's Ratelimit_FC 0.5 A/s, Ts 0.01 s */
    const double step_A = 0.5 * 0.01;
    double want = 0.0;
    char expected[512] = "", line[128];
    for (int k = 0; k < 3; ++k) {
        want += step_A;
        snprintf(line, sizeof line, "%a stand_normal\n", want);
        strncat(expected, line, sizeof expected - strlen(expected) - 1);
    }
    char got[512];
    read_into(out, got, sizeof got);
    assert_string_equal(got, expected);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(installs_and_a_program_builds_against_it),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
