/*
 * test_mpi.c -- pmopt-mpi (make mpi) on loopback, against the plain build:
 *   - 'optimize' with mpirun -np 1, 2 and 3 (one thread per rank, and two
 *     ranks of two threads) gives front.csv, convergence.csv, checkpoint
 *     and seeds.csv byte-identical to 'pmopt optimize --threads 1';
 *   - a worker killed (SIGKILL) during generation 3 stops the run with one
 *     line on rank 0's stderr and a non-zero status, the run directory
 *     holding generation 2 and no front; '--resume' with another rank and
 *     thread count completes it to the same bytes as the plain run;
 *   - 'sweep' (all ranks on one size's campaign at a time) gives every
 *     size's files, its picked set, the picked and non-optimal traces and
 *     the non-optimal account and charge balance byte-identical to the
 *     plain sweep, and sweep.csv the same but for its wall_s column;
 *   - a worker killed during a sweep's first size: one line (the sweep
 *     is run again, it has no --resume), a non-zero status, no sweep.csv;
 *   - bad input: one line 'FILE:LINE: ...' or '--option: ...', exit 2,
 *     nothing written, with workers waiting.
 * Skipped when pmopt-mpi ($PMOPT_MPI, else $BUILD/pmopt-mpi) or mpirun is
 * missing.  mpirun runs with -q (no banners of its own), --oversubscribe
 * (three ranks on two cores) and, as root, --allow-run-as-root.  Nothing
 * here is timed: the lost rank is PMOPT_MPI_TEST_DIE, a worker that kills
 * itself when it gets work of a given generation.  Under make asan,
 * OpenMPI's own leaks at exit are suppressed (tests/data/lsan_openmpi.supp).
 */
#define _POSIX_C_SOURCE 200809L
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>
#include <stdio.h>
#include <unistd.h>

#include "pmo_util.h"
#include "test_util.h"

#define CFG "tests/data/cfg_small.ini"
#define BUDGET "--pop 12 --generations 5 --seed 3 --quiet"

static char pmopt_mpi_path[1024];

static const char *pmopt_mpi(void)
{
    const char *p = getenv("PMOPT_MPI");
    if (p != NULL && p[0] != '\0') {
        return p;
    }
    snprintf(pmopt_mpi_path, sizeof pmopt_mpi_path, "%s/pmopt-mpi", build_dir());
    return pmopt_mpi_path;
}

static const char *mpirun_flags(void)
{
    return geteuid() == 0 ? "-q --oversubscribe --allow-run-as-root"
                          : "-q --oversubscribe";
}

static void skip_without_mpi(void)
{
    if (!exists(pmopt_mpi()) || !have_tool("mpirun")) {
        fprintf(stderr, "test_mpi: no %s or no mpirun (make mpi): skipped\n", pmopt_mpi());
        skip();
    }
}

/* Under the sanitizers (make asan): LeakSanitizer with full stacks and
 * OpenMPI's own allocations suppressed, its components kept loaded so that
 * their frames have names. */
static bool sanitized(void)
{
    const char *cf = getenv("PMOPT_CFLAGS");
    return cf != NULL && strstr(cf, "-fsanitize") != NULL;
}

/* "mpirun -np NP pmopt-mpi ARGS" with stdout and stderr in DIR/mpi.out
 * and DIR/mpi.err, and PMOPT_MPI_TEST_DIE=DIE when 'die' is not NULL;
 * mpirun's status. */
static int mpi_run(const char *dir, int np, const char *die, const char *args)
{
    char env[512] = "", pass[256] = "";
    size_t ne = 0, np_ = 0;
    if (die != NULL) {
        pmo_appendf(env, sizeof env, &ne, "PMOPT_MPI_TEST_DIE=%s ", die);
        pmo_appendf(pass, sizeof pass, &np_, "-x PMOPT_MPI_TEST_DIE ");
    }
    if (sanitized()) {
        pmo_appendf(env, sizeof env, &ne,
                    "ASAN_OPTIONS=fast_unwind_on_malloc=0 "
                    "LSAN_OPTIONS=suppressions=tests/data/lsan_openmpi.supp:print_suppressions=0 "
                    "OMPI_MCA_mca_base_component_disable_dlclose=1 ");
        pmo_appendf(pass, sizeof pass, &np_,
                    "-x ASAN_OPTIONS -x LSAN_OPTIONS "
                    "-x OMPI_MCA_mca_base_component_disable_dlclose ");
    }
    return sh("%smpirun %s -np %d %s'%s' %s >'%s/mpi.out' 2>'%s/mpi.err'", env, mpirun_flags(),
              np, pass, pmopt_mpi(), args, dir, dir);
}

static void assert_same_run_files(const char *a, const char *b)
{
    static const char *const files[] = {"front.csv", "convergence.csv", "checkpoint",
                                        "seeds.csv"};
    for (size_t k = 0; k < sizeof files / sizeof files[0]; ++k) {
        char pa[1400], pb[1400];
        snprintf(pa, sizeof pa, "%s/%s", a, files[k]);
        snprintf(pb, sizeof pb, "%s/%s", b, files[k]);
        if (!same_file(pa, pb)) {
            fail_msg("%s and %s differ", pa, pb);
        }
    }
}

/* The plain build's run into DIR/plain. */
static void plain_run(const char *dir)
{
    assert_int_equal(sh("'%s' optimize " CFG " --out '%s/plain' --threads 1 " BUDGET
                        " >/dev/null 2>&1",
                        pmopt(), dir),
                     0);
}

/* DIR/mpi.err is one line starting with 'prefix' and holding 'remedy'. */
static void assert_lost_rank_line(const char *dir, const char *prefix, const char *remedy)
{
    char err_path[1200];
    snprintf(err_path, sizeof err_path, "%s/mpi.err", dir);
    char *err = read_text(err_path, NULL);
    assert_non_null(err);
    if (!one_line_shape(err, prefix)) {
        fail_msg("expected one line on stderr, got '%s'", err);
    }
    if (strstr(err, remedy) == NULL) {
        fail_msg("expected '%s' in '%s'", remedy, err);
    }
    free(err);
}

/* RUN/checkpoint holds 'counters' (its generation and evaluations). */
static void assert_checkpoint_counters(const char *run, const char *counters)
{
    char path[1400];
    snprintf(path, sizeof path, "%s/checkpoint", run);
    char *ck = read_text(path, NULL);
    assert_non_null(ck);
    if (strstr(ck, counters) == NULL) {
        fail_msg("%s: expected '%s'", path, counters);
    }
    free(ck);
}

static void same_bytes_any_rank_count(void **state)
{
    (void)state;
    skip_without_mpi();
    char dir[1024];
    assert_int_equal(scratch_dir_create(dir, sizeof dir, "test_mpi_ranks"), 0);
    plain_run(dir);
    static const struct {
        int np;
        int threads;
    } cases[] = {{1, 1}, {2, 1}, {3, 1}, {2, 2}};
    for (size_t k = 0; k < sizeof cases / sizeof cases[0]; ++k) {
        char args[2048], out[1200], plain[1200];
        snprintf(out, sizeof out, "%s/np%d_t%d", dir, cases[k].np, cases[k].threads);
        snprintf(plain, sizeof plain, "%s/plain", dir);
        snprintf(args, sizeof args, "optimize " CFG " --out '%s' --threads %d " BUDGET, out,
                 cases[k].threads);
        assert_int_equal(mpi_run(dir, cases[k].np, NULL, args), 0);
        assert_same_run_files(plain, out);
    }
    assert_int_equal(scratch_dir_remove(dir), 0);
}

static void lost_rank_then_resume(void **state)
{
    (void)state;
    skip_without_mpi();
    char dir[1024], run[1200], args[2048], path[1400];
    assert_int_equal(scratch_dir_create(dir, sizeof dir, "test_mpi_lost"), 0);
    plain_run(dir);
    snprintf(run, sizeof run, "%s/run", dir);
    snprintf(args, sizeof args, "optimize " CFG " --out '%s' --threads 1 " BUDGET, run);
    /* rank 1 dies when it gets work of generation 3 */
    int rc = mpi_run(dir, 3, "1:3", args);
    assert_true(rc != 0);
    assert_lost_rank_line(dir, "pmopt optimize: the MPI job was stopped",
                          "continue with --resume");
    /* the last complete generation, nothing of the one in progress */
    assert_checkpoint_counters(run, "\ncounters 2 36 ");
    snprintf(path, sizeof path, "%s/convergence.csv", run);
    char *conv = read_text(path, NULL);
    assert_non_null(conv);
    assert_int_equal(count_lines(conv), 1 + 3);
    free(conv);
    snprintf(path, sizeof path, "%s/front.csv", run);
    assert_false(exists(path));
    /* another rank and thread count completes it to the plain run's bytes */
    snprintf(args, sizeof args, "optimize " CFG " --out '%s' --resume --threads 2 --quiet", run);
    assert_int_equal(mpi_run(dir, 2, NULL, args), 0);
    char plain[1200];
    snprintf(plain, sizeof plain, "%s/plain", dir);
    assert_same_run_files(plain, run);
    assert_int_equal(scratch_dir_remove(dir), 0);
}

static void sweep_same_bytes(void **state)
{
    (void)state;
    skip_without_mpi();
    char dir[1024], args[2048];
    assert_int_equal(scratch_dir_create(dir, sizeof dir, "test_mpi_sweep"), 0);
    /* the knee: every size has a pick at this budget (the default,
     * 'sustaining', selects none), so the picked files are compared too */
    assert_int_equal(sh("'%s' sweep " CFG " --sc-parallel 2,4 --out '%s/plain' --pop 8 "
                        "--generations 2 --pick knee --threads 1 --quiet >/dev/null 2>&1",
                        pmopt(), dir),
                     0);
    snprintf(args, sizeof args,
             "sweep " CFG " --sc-parallel 2,4 --out '%s/mpi' --pop 8 --generations 2 --pick knee "
             "--threads 1 --quiet",
             dir);
    assert_int_equal(mpi_run(dir, 3, NULL, args), 0);
    static const char *const sizes[] = {"sc_2", "sc_4"};
    for (size_t k = 0; k < 2; ++k) {
        char a[1300], b[1300];
        snprintf(a, sizeof a, "%s/plain/%s", dir, sizes[k]);
        snprintf(b, sizeof b, "%s/mpi/%s", dir, sizes[k]);
        assert_same_run_files(a, b);
        /* picked.ini: the same set; its 'source' line names the run's path */
        assert_int_equal(sh("cd '%s' && grep -v '^source = ' plain/%s/picked.ini > a.ini && "
                            "grep -v '^source = ' mpi/%s/picked.ini > b.ini && "
                            "cmp -s a.ini b.ini && "
                            "cmp -s plain/trace_%s.csv mpi/trace_%s.csv && "
                            "cmp -s plain/trace_nonopt_%s.csv mpi/trace_nonopt_%s.csv",
                            dir, sizes[k], sizes[k], sizes[k], sizes[k], sizes[k], sizes[k]),
                         0);
    }
    assert_int_equal(sh("cd '%s' && cmp -s plain/sweep_nonopt.csv mpi/sweep_nonopt.csv && "
                        "cmp -s plain/sweep_charge_balance.csv mpi/sweep_charge_balance.csv",
                        dir),
                     0);
    /* sweep.csv: the same numbers but wall_s, the column named so */
    static const char drop_wall[] =
        "awk -F, 'NR == 1 { for (i = 1; i <= NF; ++i) if ($i == \"wall_s\") w = i }"
        " { for (i = 1; i <= NF; ++i) if (i != w) printf \"%s,\", $i; print \"\" }'";
    assert_int_equal(sh("cd '%s' && head -n 1 plain/sweep.csv | tr , '\\n' | grep -qx wall_s && "
                        "%s plain/sweep.csv > a.csv && %s mpi/sweep.csv > b.csv && "
                        "cmp -s a.csv b.csv",
                        dir, drop_wall, drop_wall),
                     0);
    assert_int_equal(scratch_dir_remove(dir), 0);
}

static void lost_rank_in_sweep(void **state)
{
    (void)state;
    skip_without_mpi();
    char dir[1024], args[2048], path[1400];
    assert_int_equal(scratch_dir_create(dir, sizeof dir, "test_mpi_sweep_lost"), 0);
    snprintf(args, sizeof args,
             "sweep " CFG " --sc-parallel 2,4 --out '%s/mpi' --pop 8 --generations 3 --pick knee "
             "--threads 1 --quiet",
             dir);
    /* rank 2 dies when it gets work of generation 2 of the first size */
    assert_true(mpi_run(dir, 3, "2:2", args) != 0);
    assert_lost_rank_line(dir, "pmopt sweep: the MPI job was stopped",
                          "a sweep has no --resume: run it again into a new directory");
    /* the size in progress holds its generation 1, and nothing of the sweep */
    snprintf(path, sizeof path, "%s/mpi/sc_2", dir);
    assert_checkpoint_counters(path, "\ncounters 1 16 ");
    snprintf(path, sizeof path, "%s/mpi/sweep.csv", dir);
    assert_false(exists(path));
    snprintf(path, sizeof path, "%s/mpi/sc_4", dir);
    assert_false(exists(path));
    assert_int_equal(scratch_dir_remove(dir), 0);
}

static void bad_input_one_line(void **state)
{
    (void)state;
    skip_without_mpi();
    char dir[1024], args[2048], err_path[1200], run[1200];
    assert_int_equal(scratch_dir_create(dir, sizeof dir, "test_mpi_bad"), 0);
    snprintf(err_path, sizeof err_path, "%s/mpi.err", dir);
    snprintf(run, sizeof run, "%s/run", dir);
    static const struct {
        const char *args;
        const char *prefix; /* NULL: FILE:LINE: */
    } cases[] = {
        {"optimize tests/data/bad_cfg_bool.ini --out '%s' --quiet", NULL},
        {"optimize " CFG " --out '%s' --pop 7 --quiet", "--pop: 7 is odd"},
    };
    for (size_t k = 0; k < sizeof cases / sizeof cases[0]; ++k) {
        snprintf(args, sizeof args, cases[k].args, run);
        assert_int_equal(mpi_run(dir, 2, NULL, args), 2);
        char *err = read_text(err_path, NULL);
        assert_non_null(err);
        if (!one_line_shape(err, cases[k].prefix)) {
            fail_msg("case %zu: expected one line, got '%s'", k, err);
        }
        free(err);
        assert_false(exists(run));
    }
    assert_int_equal(scratch_dir_remove(dir), 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(same_bytes_any_rank_count),
        cmocka_unit_test(lost_rank_then_resume),
        cmocka_unit_test(sweep_same_bytes),
        cmocka_unit_test(lost_rank_in_sweep),
        cmocka_unit_test(bad_input_one_line),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
