/*
 * test_scripts.c -- the pipelines of scripts/ at a tiny budget, and the
 * dependency step:
 *   1. scripts/run.sh ('make run') on a 240 s cycle, pop 4, 1 generation:
 *      the last lines of 'make run', the row picked is the least-fuel one
 *      of front.csv (every row is charge-sustaining at the tolerance
 *      given), and the closed loop of the picked set, simulated again,
 *      burns the fuel its front row records;
 *   2. the pick rule of the pattern pipeline (scripts/pick-fallback.sh) on
 *      its three cases, each against the row computed here from front.csv:
 *      a charge-sustaining row exists (the least f1 among them); none does
 *      (the least f2, the SoC penalty); the front is empty (the fallback
 *      file's bytes, and a failure without one);
 *   3. scripts/durability.sh: the sustaining formulation's pick is the
 *      least-fuel row, the report is where its last line says;
 *   4. scripts/patterns.sh without its cycles exits 2 with one line and
 *      writes nothing (test_patterns.c runs the whole pipeline, 'make
 *      patterns', at a tiny budget);
 *   5. scripts/install-deps.sh against stand-in dpkg-query, apt-get and id:
 *      nothing installed when nothing is missing, the missing packages
 *      installed as root, one line naming them and exit 1 when not root;
 *      and the Makefile: 'make all' calls neither apt nor dpkg, and with a
 *      goal that runs something every compile (the fuzzers' included) waits
 *      for the dependency step.
 */
#define _POSIX_C_SOURCE 200809L
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include "test_util.h"

static char g_dir[600];

/* A cycle of 'n' + 1 one-second samples, speed f(t) in m/s. */
static void write_cycle(const char *name, double (*f)(double t_s), int n)
{
    char path[800];
    snprintf(path, sizeof path, "%s/%s.csv", g_dir, name);
    FILE *fp = fopen(path, "w");
    assert_non_null(fp);
    fputs("time_s,speed_mps\n", fp);
    for (int t = 0; t <= n; ++t) {
        fprintf(fp, "%d,%.3f\n", t, f((double)t));
    }
    assert_int_equal(fclose(fp), 0);
}

static double short_trip(double t)
{
    double s = sin(3.14159265358979 * (t - 10.0) / 60.0);
    return t < 10.0 || t >= 190.0 ? 0.0 : 12.0 * s * s;
}

/* Runs "ENV sh SCRIPT ARGS" from the repository root, output captured. */
static void run_script(const char *env, const char *script_args, run_result *r)
{
    char out[800], err[800];
    snprintf(out, sizeof out, "%s/script.out", g_dir);
    snprintf(err, sizeof err, "%s/script.err", g_dir);
    r->rc = sh("PMOPT='%s' %s sh %s > '%s' 2> '%s'", pmopt(), env, script_args, out, err);
    read_into(out, r->out, sizeof r->out);
    read_into(err, r->err, sizeof r->err);
}

/* run_script that must succeed. */
static void must_run(const char *env, const char *script, run_result *r)
{
    run_script(env, script, r);
    if (r->rc != 0) {
        fail_msg("%s: exit %d: %s", script, r->rc, r->err);
    }
}

/* The row number of front.csv of 'run' whose column 'col' is least (the
 * first such row: ties go to the lower row). */
static long least_row(const char *run, const char *col)
{
    char path[800];
    snprintf(path, sizeof path, "%s/front.csv", run);
    size_t len = 0;
    char *text = read_text(path, &len);
    assert_non_null(text);
    long idx = -1, k = 0;
    char *save = NULL;
    char *line = strtok_r(text, "\n", &save);
    assert_non_null(line);
    for (char *save2 = NULL, *f = strtok_r(line, ",", &save2); f != NULL;
         f = strtok_r(NULL, ",", &save2), ++k) {
        if (strcmp(f, col) == 0) {
            idx = k;
        }
    }
    assert_true(idx >= 0);
    long best_row = -1;
    double best = INFINITY;
    while ((line = strtok_r(NULL, "\n", &save)) != NULL) {
        long row = strtol(line, NULL, 10);
        const char *p = line;
        for (long i = 0; i < idx; ++i) {
            p = strchr(p, ',') + 1;
        }
        double v = strtod(p, NULL);
        if (v < best) {
            best = v;
            best_row = row;
        }
    }
    free(text);
    return best_row;
}

static bool has_line(const char *text, const char *line)
{
    size_t n = strlen(line);
    for (const char *p = text; p != NULL && *p != '\0'; p = strchr(p, '\n'), p = p ? p + 1 : p) {
        if (strncmp(p, line, n) == 0 && (p[n] == '\n' || p[n] == '\0')) {
            return true;
        }
    }
    return false;
}

/* ---- 1, 2: make run's script and the pick rule ---- */

static void run_script_picks_and_reports(void **state)
{
    (void)state;
    static run_result r;
    char env[2400], run[800], line[1200];
    snprintf(run, sizeof run, "%s/run", g_dir);
    snprintf(env, sizeof env,
             "RUN_DIR='%s' RUN_OPTS='--cycle %s/short.csv --set objective.sustain_tol_kJ=1e6' "
             "RUN_BUDGET='--pop 4 --generations 1 --threads 2 --quiet'",
             run, g_dir);
    must_run(env, "scripts/run.sh", &r);
    static const char *const tails[] = {"front (CSV):          %s/front.csv",
                                        "report:               %s/report.md",
                                        "generated C header:   %s/pm_params_picked.h",
                                        "picked closed loop:   %s/picked_closed_loop.txt"};
    assert_true(has_line(r.out, "== make run: done"));
    for (size_t i = 0; i < sizeof tails / sizeof tails[0]; ++i) {
        snprintf(line, sizeof line, tails[i], run);
        if (!has_line(r.out, line)) {
            fail_msg("run.sh: no line '%s' in\n%s", line, r.out);
        }
    }
    assert_non_null(strstr(r.out, "\nnonopt_f1_sustain = "));
    assert_non_null(strstr(r.out, "\nbench_dp_fast_f1 = "));
    /* every row sustains at 1e6 kJ: the pick is the least f1 */
    assert_int_equal((long)value_of(r.out, "row"), least_row(run, "f1_fuel_kJ"));
    /* the front's fuel of that row, and the picked set's closed loop again */
    static char sim[TEST_OUT_CAP];
    snprintf(line, sizeof line, "%s/picked_closed_loop.txt", run);
    read_into(line, sim, sizeof sim);
    double front_fuel = value_of(r.out, "fuel_kJ");
    double sim_fuel = value_of(sim, "fuel_kJ");
    assert_true(isfinite(front_fuel) && front_fuel > 0.0);
    if (!(fabs(sim_fuel - front_fuel) <= 1e-6 * front_fuel)) {
        fail_msg("picked closed loop %.9g kJ, its front row %.9g kJ", sim_fuel, front_fuel);
    }
    snprintf(line, sizeof line, "%s/pm_params_picked.h", run);
    assert_true(exists(line));
}

/* 'run' copied to DIR/NAME, with 'sed' applied to its FILE when not NULL. */
static void variant(const char *name, const char *file, const char *sed, char *out, size_t cap)
{
    snprintf(out, cap, "%s/%s", g_dir, name);
    assert_int_equal(sh("rm -rf '%s' && cp -r '%s/run' '%s'", out, g_dir, out), 0);
    if (file != NULL) {
        assert_int_equal(sh("sed -i '%s' '%s/%s'", sed, out, file), 0);
    }
}

static void pick_rule_three_cases(void **state)
{
    (void)state;
    static run_result r;
    char run[800], args[3200], out[900], fallback[900];
    /* 1. a charge-sustaining row: the least f1 among them (all of them here) */
    variant("pick_sustain", NULL, NULL, run, sizeof run);
    snprintf(out, sizeof out, "%s/o.ini", run);
    snprintf(args, sizeof args, "scripts/pick-fallback.sh '%s' '%s'", run, out);
    run_script("", args, &r);
    assert_int_equal(r.rc, 0);
    assert_null(strstr(r.out, "->"));
    static char pick[TEST_OUT_CAP];
    snprintf(args, sizeof args, "%s/pick.txt", run);
    read_into(args, pick, sizeof pick);
    assert_int_equal((long)value_of(pick, "row"), least_row(run, "f1_fuel_kJ"));
    assert_non_null(strstr(pick, "by=sustaining"));
    /* 2. none: the least SoC penalty */
    variant("pick_penalty", "manifest.ini", "s/^sustain_tol_kJ = .*/sustain_tol_kJ = 1e-9/", run,
            sizeof run);
    snprintf(out, sizeof out, "%s/o.ini", run);
    snprintf(args, sizeof args, "scripts/pick-fallback.sh '%s' '%s'", run, out);
    run_script("", args, &r);
    assert_int_equal(r.rc, 0);
    assert_non_null(strstr(r.out, "--by weights=0,1 (least SoC penalty)"));
    snprintf(args, sizeof args, "%s/pick.txt", run);
    read_into(args, pick, sizeof pick);
    assert_int_equal((long)value_of(pick, "row"), least_row(run, "f2_penalty"));
    assert_true(exists(out));
    /* 3. an empty front: the fallback's bytes; without one, a failure */
    variant("pick_empty", "front.csv", "2,$d", run, sizeof run);
    snprintf(out, sizeof out, "%s/o.ini", run);
    snprintf(fallback, sizeof fallback, "%s/pick_sustain/o.ini", g_dir);
    snprintf(args, sizeof args, "scripts/pick-fallback.sh '%s' '%s' '%s'", run, out, fallback);
    run_script("", args, &r);
    assert_int_equal(r.rc, 0);
    assert_non_null(strstr(r.out, "no feasible set: the class keeps"));
    assert_true(same_file(out, fallback));
    remove(out);
    snprintf(args, sizeof args, "scripts/pick-fallback.sh '%s' '%s'", run, out);
    run_script("", args, &r);
    assert_int_equal(r.rc, 1);
    assert_false(exists(out));
    assert_int_equal(count_lines(r.err), 1);
}

/* ---- 3. make durability's script ---- */

static void durability_script_picks_the_least_fuel(void **state)
{
    (void)state;
    static run_result r;
    char env[2400], run[800], line[1000];
    snprintf(run, sizeof run, "%s/durability", g_dir);
    snprintf(env, sizeof env,
             "DURABILITY_DIR='%s' DURABILITY_OPTS='--cycle %s/short.csv --set "
             "objective.sustain_tol_kJ=1e6 --pop 4 --generations 1 --threads 2 --quiet'",
             run, g_dir);
    must_run(env, "scripts/durability.sh", &r);
    snprintf(line, sizeof line, "report:               %s/report.md\n", run);
    size_t n = strlen(r.out), m = strlen(line);
    assert_true(n >= m && strcmp(r.out + n - m, line) == 0);
    snprintf(line, sizeof line, "%s/report.md", run);
    assert_true(exists(line));
    assert_int_equal((long)value_of(r.out, "row"), least_row(run, "f1_fuel_kJ"));
}

/* ---- 4. make patterns' script ---- */

static void patterns_script_needs_its_cycles(void **state)
{
    (void)state;
    static run_result r;
    char env[2000];
    snprintf(env, sizeof env, "PATTERNS_DIR='%s/p2' PATTERNS_CYCLES_DIR='%s/none'", g_dir, g_dir);
    run_script(env, "scripts/patterns.sh", &r);
    assert_int_equal(r.rc, 2);
    assert_int_equal(count_lines(r.err), 1);
    assert_non_null(strstr(r.err, "/none (expected the shared cycles"));
    char path[900];
    snprintf(path, sizeof path, "%s/p2", g_dir);
    assert_false(exists(path));
}

/* ---- 5. the dependency step ---- */

/* Stand-ins for dpkg-query (installed: the packages of $FAKE_INSTALLED),
 * apt-get (records its arguments) and id (-u prints $FAKE_UID) in
 * DIR/bin. */
static void write_stand_ins(void)
{
    char path[800];
    static const struct {
        const char *name, *text;
    } tools[] = {
        {"dpkg-query", "#!/bin/sh\nfor p in $FAKE_INSTALLED; do [ \"$p\" = \"$3\" ] && "
                       "{ printf 'install ok installed'; exit 0; }; done\nexit 1\n"},
        {"apt-get", "#!/bin/sh\necho \"$*\" >> \"$FAKE_LOG\"\n"},
        {"id", "#!/bin/sh\necho \"$FAKE_UID\"\n"},
    };
    for (size_t i = 0; i < sizeof tools / sizeof tools[0]; ++i) {
        snprintf(path, sizeof path, "%s/bin/%s", g_dir, tools[i].name);
        assert_int_equal(sh("mkdir -p '%s/bin'", g_dir), 0);
        write_text(path, tools[i].text);
        assert_int_equal(sh("chmod +x '%s'", path), 0);
    }
}

static void install_deps_script(void **state)
{
    (void)state;
    write_stand_ins();
    static run_result r;
    char env[2400], log[800];
    static char got[4096];
    snprintf(log, sizeof log, "%s/apt.log", g_dir);
    /* nothing missing: nothing said, apt-get not called */
    snprintf(env, sizeof env,
             "PATH='%s/bin':\"$PATH\" FAKE_LOG='%s' FAKE_UID=0 FAKE_INSTALLED='pa pb' "
             "PMOPT_DEB_PKGS='pa pb'",
             g_dir, log);
    run_script(env, "scripts/install-deps.sh", &r);
    assert_int_equal(r.rc, 0);
    assert_string_equal(r.out, "");
    assert_false(exists(log));
    /* missing, root: updated, then exactly the missing ones installed */
    snprintf(env, sizeof env,
             "PATH='%s/bin':\"$PATH\" FAKE_LOG='%s' FAKE_UID=0 FAKE_INSTALLED='pb' "
             "PMOPT_DEB_PKGS='pa pb pc'",
             g_dir, log);
    run_script(env, "scripts/install-deps.sh", &r);
    assert_int_equal(r.rc, 0);
    read_into(log, got, sizeof got);
    assert_string_equal(got, "update -qq\ninstall -y -qq pa pc\n");
    assert_string_equal(r.out, "install-deps: installing pa pc (apt-get, this can take a few "
                               "minutes)\n");
    remove(log);
    /* missing, not root: one line naming them, exit 1, apt-get not called */
    snprintf(env, sizeof env,
             "PATH='%s/bin':\"$PATH\" FAKE_LOG='%s' FAKE_UID=1000 FAKE_INSTALLED='' "
             "PMOPT_DEB_PKGS='pa pc'",
             g_dir, log);
    run_script(env, "scripts/install-deps.sh", &r);
    assert_int_equal(r.rc, 1);
    assert_int_equal(count_lines(r.err), 1);
    assert_non_null(strstr(r.err, "missing Debian packages: pa pc (not root: run 'apt-get "
                                  "install pa pc' as root"));
    assert_false(exists(log));
    /* the group names */
    run_script("", "scripts/install-deps.sh nonsense", &r);
    assert_int_equal(r.rc, 2);
    assert_int_equal(count_lines(r.err), 1);
}

/* The line number (1-based) of the first line of 'text' that starts with
 * 'prefix', 0 when none. */
static size_t first_line(const char *text, const char *prefix)
{
    size_t n = 1, pl = strlen(prefix);
    for (const char *p = text; p != NULL && *p != '\0'; ++n) {
        if (strncmp(p, prefix, pl) == 0) {
            return n;
        }
        p = strchr(p, '\n');
        p = p != NULL ? p + 1 : NULL;
    }
    return 0;
}

static void makefile_installs_before_compiling(void **state)
{
    (void)state;
    static char text[1 << 20];
    char path[800];
    snprintf(path, sizeof path, "%s/make.txt", g_dir);
    /* a fresh build directory and no stamp: what 'make all' and 'make test' would run */
    assert_int_equal(sh("make -n all BUILD='%s/fresh' DEPS_STAMP='%s/fresh/.deps-ok' > '%s' "
                        "2>&1",
                        g_dir, g_dir, path),
                     0);
    read_into(path, text, sizeof text);
    assert_true(first_line(text, "cc ") > 0);
    assert_null(strstr(text, "install-deps"));
    assert_null(strstr(text, "apt-get"));
    assert_null(strstr(text, "dpkg"));
    /* an object named before 'deps' on the command line still waits for the
     * dependency step (make takes the goals in order, so without the
     * order-only prerequisite it would compile first): the library's and a
     * fuzzer's */
    static const char *const objects[] = {"fresh/obj/common/cfg.o",
                                          "fresh/fuzz/obj/common/cfg.o"};
    static const char *const compilers[] = {"cc ", "clang "};
    for (size_t i = 0; i < 2; ++i) {
        assert_int_equal(sh("make -n '%s/%s' deps BUILD='%s/fresh' DEPS_STAMP='%s/fresh/.deps-ok' "
                            "FUZZ_DIR='%s/fresh/fuzz' FUZZ_STAMP='%s/fresh/.fuzz-ok' > '%s' 2>&1",
                            g_dir, objects[i], g_dir, g_dir, g_dir, g_dir, path),
                         0);
        read_into(path, text, sizeof text);
        size_t deps = first_line(text, "sh scripts/install-deps.sh base");
        size_t cc = first_line(text, compilers[i]);
        if (!(deps > 0 && cc > deps)) {
            fail_msg("make -n %s deps: the compile at line %zu, the install at %zu:\n%.2000s",
                     objects[i], cc, deps, text);
        }
    }
}

static int setup(void **state)
{
    (void)state;
    if (scratch_dir_create(g_dir, sizeof g_dir, "test_scripts") != 0) {
        return -1;
    }
    write_cycle("short", short_trip, 240);
    return 0;
}

static int teardown(void **state)
{
    (void)state;
    return scratch_dir_remove(g_dir);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(run_script_picks_and_reports),
        cmocka_unit_test(pick_rule_three_cases),
        cmocka_unit_test(durability_script_picks_the_least_fuel),
        cmocka_unit_test(patterns_script_needs_its_cycles),
        cmocka_unit_test(install_deps_script),
        cmocka_unit_test(makefile_installs_before_compiling),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
