/*
 * test_fmu.c -- 'pmopt fmu' checked by an independent FMI client, the FMI
 * project's reference simulator fmusim (built from ../shared/third_party
 * by the Makefile; $FMUSIM names it):
 *
 *   - a small campaign is picked as 'make run' picks (--by sustaining, the
 *     knee when no row sustains), its closed loop simulated on the reference
 *     NEDC with --controller-trace (every sample, %.17g);
 *   - the FMUs of that set, FMI 2.0 and 3.0, double and float builds, load
 *     in fmusim (which validates the model description against the FMI
 *     schema) and, fed the trace's inputs at every sample, return the
 *     controller's requests bit for bit: the double FMUs simulate's own
 *     requests (their exact.* strings, and the Float64 outputs as fmusim
 *     prints them, %.16g), the float FMUs the float controller's trace on
 *     the same inputs (fmu_replay_main.c built from controller/ with the
 *     float header; the same program in the double build reproduces
 *     simulate's requests, which checks it);
 *   - the closed-loop FMU (pmopt fmu CONFIG --plant) over the NEDC's speed
 *     at every sample gives simulate's fuel and SoCs within the tolerances
 *     of its one-step load delay (FMU_LOOP_*);
 *   - the multi-set FMU of a two-class file returns, with the NEDC's speed
 *     as the recognizer's input, the multi-set controller's requests and
 *     sets (fmu_replay_main.c with the multi-set header) bit for bit, and
 *     switches sets on the way;
 *   - a tunable parameter set with fmusim's --start-value changes the
 *     outputs as the same change in the parameter file does (bit for bit
 *     against simulate of the changed file, and different from before);
 *   - a communication step other than ts_s is refused with a log line and
 *     an error; the FMU's own sources compile with the strictest flags and
 *     against the standard's headers; the FMI 3 build description validates
 *     against the standard's schema; the same inputs give the same bytes;
 *   - bad input (issue's list): one line, exit 2, nothing written.
 *
 * fmusim finds each step's input row with a linear search, so one run over
 * the 120 000 samples takes minutes; the test runs the NEDC in chunks of
 * FMU_CHUNK samples instead, each chunk starting from the FMU state the
 * last one saved (--final-fmu-state-file, --initial-fmu-state-file): every
 * sample, one instance's state carried through.  (Its tolerance for "the
 * same time", 1e-5 relative, is one 10 ms step at 1000 s: the input rows
 * are timed as fmusim times its steps, and each run stops half a step
 * after its last sample.)
 */
#define _POSIX_C_SOURCE 200809L
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>
#include <math.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "test_util.h"

#define FMU_CHUNK 6000u
#define FMU_TS_S 0.01
#define FMU_MAX_ROWS 200000u
/* The closed loop serves each interval's load one step later than simulate
 * (pmfmu_loop.c): the tolerances of that shift over the NEDC, about ten
 * times what it gave (fuel 7.5e-6 relative, final SoCs 7e-6, SoCs at any
 * sample 7e-5 on the test's set). */
#define FMU_LOOP_FUEL_RTOL 1e-4
#define FMU_LOOP_DSOC_TOL 1e-4
#define FMU_LOOP_TRAJ_TOL 1e-3
#define FMUSIM_VARS                                                                          \
    "--output-variable i_fc_A --output-variable i_bat_A --output-variable i_sc_A "          \
    "--output-variable mode --output-variable status --output-variable bat_saturated "       \
    "--output-variable exact.i_fc_A --output-variable exact.i_bat_A "                        \
    "--output-variable exact.i_sc_A"

/* One sample: the controller's inputs (text as written, and parsed) and what it returned. */
typedef struct fmu_row {
    char t_text[32];
    double in[3];  /* i_board_A, soc_bat, soc_sc */
    double v_mps;  /* the cycle's speed */
    double out[3]; /* i_fc_A, i_bat_A, i_sc_A */
    int mode;
    int sat;
    char out_text[3][32]; /* the FMU's Float64 outputs as fmusim printed them */
    int status;
    int set;              /* the set in use (multi-set), 1 otherwise */
} fmu_row;

typedef struct fmu_trace {
    fmu_row *rows;
    size_t n;
} fmu_trace;

static struct {
    char dir[512];
    char fmusim[1024];
    char params[700];     /* the picked set */
    char sim_dir[700];
    fmu_trace ref;        /* simulate's controller trace */
} T;

static uint64_t bits_of(double v)
{
    uint64_t u;
    memcpy(&u, &v, sizeof u);
    return u;
}

static void trace_free(fmu_trace *t)
{
    free(t->rows);
    t->rows = NULL;
    t->n = 0;
}

/* controller.csv into 't'. */
static void read_controller_csv(const char *path, fmu_trace *t)
{
    FILE *fp = fopen(path, "r");
    assert_non_null(fp);
    char line[1024];
    assert_non_null(fgets(line, sizeof line, fp));
    assert_string_equal(line, "t_s,i_board_A,soc_bat,soc_sc,i_fc_A,i_bat_A,i_sc_A,mode,"
                              "bat_saturated,v_mps\n");
    t->rows = calloc(FMU_MAX_ROWS, sizeof *t->rows);
    assert_non_null(t->rows);
    t->n = 0;
    while (fgets(line, sizeof line, fp) != NULL) {
        assert_true(t->n < FMU_MAX_ROWS);
        fmu_row *r = &t->rows[t->n++];
        size_t tl = strcspn(line, ",");
        assert_true(tl < sizeof r->t_text);
        memcpy(r->t_text, line, tl);
        r->t_text[tl] = '\0';
        assert_int_equal(sscanf(line + tl + 1, "%lf,%lf,%lf,%lf,%lf,%lf,%d,%d,%lf", &r->in[0],
                                &r->in[1], &r->in[2], &r->out[0], &r->out[1], &r->out[2],
                                &r->mode, &r->sat, &r->v_mps),
                         9);
    }
    fclose(fp);
    assert_true(t->n > 100000u); /* the NEDC at 0.01 s */
}

/* The column of 'name' in fmusim's quoted CSV header, or -1. */
static int column_find(const char *header, const char *name)
{
    char quoted[64];
    snprintf(quoted, sizeof quoted, "\"%s\"", name);
    int col = 0;
    for (const char *p = header; *p != '\0' && *p != '\n'; ++col) {
        size_t len = strcspn(p, ",\n");
        if (len == strlen(quoted) && strncmp(p, quoted, len) == 0) {
            return col;
        }
        p += len;
        if (*p == ',') {
            ++p;
        }
    }
    return -1;
}

/* The column of 'name', which must be there. */
static int column_of(const char *header, const char *name)
{
    int col = column_find(header, name);
    if (col < 0) {
        fail_msg("fmusim output has no column %s", name);
    }
    return col;
}

/* Row 'line' of fmusim's output into r->out (from the exact strings),
 * r->out_text, mode, sat and status. */
static void parse_fmusim_row(const char *header, const char *line, fmu_row *r)
{
    static const char *const names[] = {"i_fc_A",      "i_bat_A",      "i_sc_A",
                                        "mode",        "bat_saturated", "status",
                                        "exact.i_fc_A", "exact.i_bat_A", "exact.i_sc_A"};
    int cols[9];
    for (size_t k = 0; k < 9; ++k) {
        cols[k] = column_of(header, names[k]);
    }
    char field[16][64];
    size_t nf = 0;
    for (const char *p = line; *p != '\0' && *p != '\n' && nf < 16; ++nf) {
        size_t len = strcspn(p, ",\n");
        assert_true(len < sizeof field[0]);
        memcpy(field[nf], p, len);
        field[nf][len] = '\0';
        p += len;
        if (*p == ',') {
            ++p;
        }
    }
    for (size_t k = 0; k < 3; ++k) {
        snprintf(r->out_text[k], sizeof r->out_text[k], "%s", field[cols[k]]);
        char *s = field[cols[6 + k]];
        size_t sl = strlen(s);
        assert_true(sl >= 2 && s[0] == '"' && s[sl - 1] == '"');
        s[sl - 1] = '\0';
        char *end = NULL;
        r->out[k] = strtod(s + 1, &end);
        assert_true(end != NULL && *end == '\0');
    }
    r->mode = atoi(field[cols[3]]);
    r->sat = atoi(field[cols[4]]);
    r->status = atoi(field[cols[5]]);
    int set_col = column_find(header, "active_set");
    r->set = set_col >= 0 ? atoi(field[set_col]) : 1;
}

/* Writes the input row of sample k (its time written by the runner). */
typedef void (*row_writer)(FILE *fp, const fmu_trace *in, size_t k);
/* Takes the output row of sample k (the row after its step). */
typedef void (*row_reader)(const char *header, const char *line, size_t k, void *user);

/* Runs FMU over the samples of 'in' in chunks (see the file's comment):
 * 'inputs' the input file's header, 'write' its rows, 'vars' the
 * --output-variable options, 'extra' more fmusim options; 'read' sees the
 * outputs after every sample's step. */
static void run_chunks(const char *fmu, const fmu_trace *in, const char *inputs, row_writer write,
                       const char *vars, const char *extra, row_reader read, void *user)
{
    char in_path[1024], out_path[1024], state[2][1024], log[1024];
    snprintf(in_path, sizeof in_path, "%s/chunk_in.csv", T.dir);
    snprintf(out_path, sizeof out_path, "%s/chunk_out.csv", T.dir);
    snprintf(log, sizeof log, "%s/fmusim.log", T.dir);
    for (size_t a = 0, c = 0; a < in->n; a += FMU_CHUNK, ++c) {
        size_t b = a + FMU_CHUNK < in->n ? a + FMU_CHUNK : in->n;
        FILE *fp = fopen(in_path, "w");
        assert_non_null(fp);
        /* the times as fmusim computes its communication points (start +
         * n * step), so that each input is read at its own row, not
         * interpolated: the inputs are continuous-time signals */
        const double t0 = strtod(in->rows[a].t_text, NULL);
        fprintf(fp, "t_s,%s\n", inputs);
        for (size_t k = a; k < b; ++k) {
            fprintf(fp, "%.17g,", t0 + (double)(k - a) * FMU_TS_S);
            write(fp, in, k);
        }
        assert_int_equal(fclose(fp), 0);
        snprintf(state[c % 2], sizeof state[0], "%s/state_%zu.bin", T.dir, c % 2);
        char init[1200] = "";
        if (c > 0) {
            snprintf(init, sizeof init, "--initial-fmu-state-file '%s'", state[(c + 1) % 2]);
        }
        /* the stop half a step after the last sample: fmusim ends a run at a
         * time within its relative tolerance 1e-5 of the stop time, which is
         * one step at 1000 s */
        double t1 = t0 + ((double)(b - a) + 0.5) * FMU_TS_S;
        int rc = sh("'%s' --interface-type cs --start-time %s --stop-time %.17g %s "
                    "--final-fmu-state-file '%s' --input-file '%s' --output-file '%s' %s %s "
                    "'%s' > '%s' 2>&1",
                    T.fmusim, in->rows[a].t_text, t1, init, state[c % 2], in_path, out_path,
                    vars, extra, fmu, log);
        if (rc != 0) {
            char msg[4096];
            read_into(log, msg, sizeof msg);
            fail_msg("fmusim on %s, samples %zu..%zu: exit %d: %s", fmu, a, b, rc, msg);
        }
        char *text = read_text(out_path, NULL);
        assert_non_null(text);
        char *header = text;
        char *line = strchr(text, '\n');
        assert_non_null(line);
        *line++ = '\0';
        line = strchr(line, '\n'); /* the row at the start: the state before the chunk */
        assert_non_null(line);
        ++line;
        size_t k = a;
        while (*line != '\0') {
            assert_true(k < b);
            read(header, line, k++, user);
            char *nl = strchr(line, '\n');
            line = nl != NULL ? nl + 1 : line + strlen(line);
        }
        free(text);
        assert_int_equal(k, b);
    }
}

static void write_ctrl_row(FILE *fp, const fmu_trace *in, size_t k)
{
    const fmu_row *r = &in->rows[k];
    fprintf(fp, "%.17g,%.17g,%.17g\n", r->in[0], r->in[1], r->in[2]);
}

static void read_ctrl_row(const char *header, const char *line, size_t k, void *user)
{
    fmu_trace *out = user;
    parse_fmusim_row(header, line, &out->rows[k]);
    out->n = k + 1;
}

/* The controller FMU over the inputs of 'in' with the extra fmusim options
 * 'extra'; its outputs after each step into 'out' (row k: sample k). */
static void run_fmusim(const char *fmu, const fmu_trace *in, const char *extra, fmu_trace *out)
{
    out->rows = calloc(in->n, sizeof *out->rows);
    assert_non_null(out->rows);
    out->n = 0;
    run_chunks(fmu, in, "i_board_A,soc_bat,soc_sc", write_ctrl_row, FMUSIM_VARS, extra,
               read_ctrl_row, out);
    assert_int_equal(out->n, in->n);
}

/* The FMU's requests equal 'want' at every sample, bit for bit; 'check_text':
 * also the Float64 outputs as fmusim printed them equal %.16g of 'want'. */
static void assert_same_requests(const fmu_trace *got, const fmu_trace *want, bool check_text,
                                 const char *what)
{
    assert_int_equal(got->n, want->n);
    size_t differ = 0;
    for (size_t k = 0; k < want->n; ++k) {
        const fmu_row *g = &got->rows[k], *w = &want->rows[k];
        bool same = g->mode == w->mode && g->sat == w->sat && g->status == 0 &&
                    (w->set == 0 || g->set == w->set);
        for (size_t j = 0; j < 3; ++j) {
            same = same && bits_of(g->out[j]) == bits_of(w->out[j]);
            if (check_text) {
                char text[40];
                snprintf(text, sizeof text, "%.16g", w->out[j]);
                same = same && strcmp(text, g->out_text[j]) == 0;
            }
        }
        if (!same && differ++ < 3) {
            print_error("%s: sample %zu (t %s): FMU %a %a %a mode %d sat %d status %d, "
                        "expected %a %a %a mode %d sat %d\n",
                        what, k, w->t_text, g->out[0], g->out[1], g->out[2], g->mode, g->sat,
                        g->status, w->out[0], w->out[1], w->out[2], w->mode, w->sat);
        }
    }
    if (differ != 0) {
        fail_msg("%s: %zu of %zu samples differ", what, differ, want->n);
    }
}

/* The replay program for 'params' (a parameter or multi-set file) in the
 * build 'float_build' run on the trace's inputs: the controller's requests
 * of that build into 'out'. */
static void replay(const char *params, bool float_build, bool multi, const fmu_trace *in,
                   fmu_trace *out)
{
    const char *tag = multi ? "multi" : float_build ? "f32" : "f64";
    char hdr[1024], exe[1024], csv[1024], res[1024];
    snprintf(hdr, sizeof hdr, "%s/rp_%s.h", T.dir, tag);
    snprintf(exe, sizeof exe, "%s/rp_%s", T.dir, tag);
    snprintf(csv, sizeof csv, "%s/controller.csv", T.sim_dir);
    snprintf(res, sizeof res, "%s/rp_%s.txt", T.dir, tag);
    assert_int_equal(sh("'%s' codegen '%s' --out '%s' --symbol rp %s > /dev/null", pmopt(), params,
                        hdr, float_build ? "--real float" : ""),
                     0);
    assert_int_equal(sh("cc " STRICT_FLAGS " -DPM_FIRMWARE_ONLY %s -I. -Icontroller "
                        "'-DRP_HEADER=\"%s\"' %s controller/pm_ctrl.c "
                        "controller/pm_modes.c controller/pm_valid.c controller/pm_multi.c "
                        "controller/pm_rec.c tests/fmu_replay_main.c -o '%s'",
                        float_build ? "-DPM_REAL_FLOAT" : "", hdr,
                        multi ? "-DRP_MULTI=rp_multi" : "-DRP_PARAMS=rp_params", exe),
                     0);
    assert_int_equal(sh("'%s' < '%s' > '%s'", exe, csv, res), 0);
    FILE *fp = fopen(res, "r");
    assert_non_null(fp);
    out->rows = calloc(in->n, sizeof *out->rows);
    assert_non_null(out->rows);
    out->n = 0;
    char a[3][64];
    int mode = 0, sat = 0, st = 0, set = 0;
    while (fscanf(fp, "%63s %63s %63s %d %d %d %d", a[0], a[1], a[2], &mode, &sat, &st, &set) ==
           7) {
        assert_true(out->n < in->n);
        fmu_row *r = &out->rows[out->n++];
        *r = in->rows[out->n - 1];
        for (size_t j = 0; j < 3; ++j) {
            r->out[j] = strtod(a[j], NULL);
        }
        r->mode = mode;
        r->sat = sat;
        r->set = multi ? set : 0;
        assert_int_equal(st, 0);
    }
    fclose(fp);
    assert_int_equal(out->n, in->n);
}

/* 'pmopt fmu' of 'params' into DIR/NAME.fmu. */
static void make_fmu(const char *params, const char *name, const char *opts, char *path, size_t n)
{
    snprintf(path, n, "%s/%s.fmu", T.dir, name);
    assert_int_equal(sh("'%s' fmu '%s' --out '%s' %s > '%s/%s.txt'", pmopt(), params, path, opts,
                        T.dir, name),
                     0);
}

static int setup(void **state)
{
    (void)state;
    char rel[512], cwd[4096];
    if (scratch_dir_create(rel, sizeof rel, "test_fmu") != 0 || getcwd(cwd, sizeof cwd) == NULL) {
        return -1;
    }
    /* absolute: some commands run in subdirectories */
    int w = rel[0] == '/' ? snprintf(T.dir, sizeof T.dir, "%s", rel)
                          : snprintf(T.dir, sizeof T.dir, "%.400s/%.100s", cwd, rel);
    if (w < 0 || (size_t)w >= sizeof T.dir) {
        return -1;
    }
    const char *f = getenv("FMUSIM");
    snprintf(T.fmusim, sizeof T.fmusim, "%s", f != NULL && f[0] != '\0' ? f : "");
    if (T.fmusim[0] == '\0') {
        snprintf(T.fmusim, sizeof T.fmusim, "%s/fmusim/fmusim", build_dir());
    }
    if (access(T.fmusim, X_OK) != 0) {
        fprintf(stderr, "test_fmu: no fmusim at %s (expected 'make test' to build it from "
                        "../shared/third_party/build-fmusim.sh)\n",
                T.fmusim);
        return -1;
    }
    /* make run's chain on a small budget: campaign, sustaining pick */
    char run[600];
    snprintf(run, sizeof run, "%s/run", T.dir);
    snprintf(T.params, sizeof T.params, "%s/picked.ini", run);
    if (sh("'%s' optimize configs/reference.ini --out '%s' --pop 8 --generations 2 --seed 7 "
           "--quiet > /dev/null",
           pmopt(), run) != 0) {
        return -1;
    }
    if (sh("'%s' pick '%s' --by sustaining --out '%s' > /dev/null 2>&1", pmopt(), run,
           T.params) != 0 &&
        sh("'%s' pick '%s' --by knee --out '%s' > /dev/null 2>&1", pmopt(), run, T.params) != 0) {
        return -1;
    }
    snprintf(T.sim_dir, sizeof T.sim_dir, "%s/sim", T.dir);
    if (sh("'%s' simulate configs/reference.ini --params '%s' --out '%s' --controller-trace "
           "> '%s/sim.txt'",
           pmopt(), T.params, T.sim_dir, T.dir) != 0) {
        return -1;
    }
    char csv[1024];
    snprintf(csv, sizeof csv, "%s/controller.csv", T.sim_dir);
    read_controller_csv(csv, &T.ref);
    return 0;
}

static int teardown(void **state)
{
    (void)state;
    trace_free(&T.ref);
    return scratch_dir_remove(T.dir);
}

/* The replay program in the double build is simulate's controller: the
 * check that makes it a reference for the float build. */
static void replay_reproduces_simulate(void **state)
{
    (void)state;
    fmu_trace rp;
    replay(T.params, false, false, &T.ref, &rp);
    assert_same_requests(&rp, &T.ref, false, "replay (double) against simulate");
    trace_free(&rp);
}

static void check_double(unsigned fmi)
{
    char fmu[1024], name[32], opts[32];
    snprintf(name, sizeof name, "ctrl_fmi%u_f64", fmi);
    snprintf(opts, sizeof opts, "--fmi %u", fmi);
    make_fmu(T.params, name, opts, fmu, sizeof fmu);
    fmu_trace got;
    run_fmusim(fmu, &T.ref, "", &got);
    char what[64];
    snprintf(what, sizeof what, "FMI %u double FMU against simulate", fmi);
    assert_same_requests(&got, &T.ref, true, what);
    trace_free(&got);
}

static void check_float(unsigned fmi)
{
    char fmu[1024], name[32], opts[48];
    snprintf(name, sizeof name, "ctrl_fmi%u_f32", fmi);
    snprintf(opts, sizeof opts, "--fmi %u --real float", fmi);
    make_fmu(T.params, name, opts, fmu, sizeof fmu);
    fmu_trace want, got;
    replay(T.params, true, false, &T.ref, &want);
    run_fmusim(fmu, &T.ref, "", &got);
    char what[64];
    snprintf(what, sizeof what, "FMI %u float FMU against the float controller", fmi);
    assert_same_requests(&got, &want, true, what);
    /* the float build is another controller: it does differ from the double one */
    size_t differ = 0;
    for (size_t k = 0; k < want.n; ++k) {
        differ += bits_of(want.rows[k].out[1]) != bits_of(T.ref.rows[k].out[1]);
    }
    assert_true(differ > 0);
    trace_free(&want);
    trace_free(&got);
}

static void fmi2_double_is_simulate_bit_for_bit(void **state)
{
    (void)state;
    check_double(2u);
}

static void fmi3_double_is_simulate_bit_for_bit(void **state)
{
    (void)state;
    check_double(3u);
}

static void fmi2_float_is_the_float_controller(void **state)
{
    (void)state;
    check_float(2u);
}

static void fmi3_float_is_the_float_controller(void **state)
{
    (void)state;
    check_float(3u);
}

static void write_multi_row(FILE *fp, const fmu_trace *in, size_t k)
{
    const fmu_row *r = &in->rows[k];
    fprintf(fp, "%.17g,%.17g,%.17g,%.17g\n", r->in[0], r->in[1], r->in[2], r->v_mps);
}

/* The multi-set FMU (two sets, the recognizer on the NEDC's speed) is the
 * multi-set controller of controller/pm_multi.h on the same inputs, bit for
 * bit, and its recognizer does switch. */
static void multiset_fmu_is_the_multiset_controller(void **state)
{
    (void)state;
    char ms[1024], cwd[2048], fmu[1024];
    snprintf(ms, sizeof ms, "%s/multiset.ini", T.dir);
    assert_non_null(getcwd(cwd, sizeof cwd));
    FILE *fp = fopen(ms, "w");
    assert_non_null(fp);
    /* class 1 near the urban part's features, class 2 near the EUDC's */
    fprintf(fp, "[multiset]\nsource = test_fmu: the picked set in town, the non-optimal one "
                "out of it\nn_classes = 2\nts_s = 0.01\nblock_s = 1\nwindow_s = 60\n"
                "dwell_s = 60\nmargin = 0.5\nv_stop_mps = 0.5\ninitial_class = 1\n"
                "[normalisation]\nmean = 10, 15, 0.3, 0.3\nscale = 0.1, 0.1, 2, 2\n"
                "[class.1]\ncentroid = -0.5, -0.5, 0, 0.5\nparams = %s\n"
                "[class.2]\ncentroid = 0.8, 1.5, 0, -0.6\nparams = %s/configs/nonoptimal.ini\n",
            T.params, cwd);
    assert_int_equal(fclose(fp), 0);
    fmu_trace want, got;
    replay(ms, false, true, &T.ref, &want);
    make_fmu(ms, "multi", "--fmi 3", fmu, sizeof fmu);
    got.rows = calloc(T.ref.n, sizeof *got.rows);
    assert_non_null(got.rows);
    got.n = 0;
    run_chunks(fmu, &T.ref, "i_board_A,soc_bat,soc_sc,v_mps", write_multi_row,
               FMUSIM_VARS " --output-variable active_set", "", read_ctrl_row, &got);
    assert_same_requests(&got, &want, true, "multi-set FMU against the multi-set controller");
    size_t in_set2 = 0;
    for (size_t k = 0; k < want.n; ++k) {
        in_set2 += want.rows[k].set == 2;
    }
    print_message("multi-set FMU: %zu of %zu samples with set 2\n", in_set2, want.n);
    assert_true(in_set2 > 0 && in_set2 < want.n);
    trace_free(&want);
    trace_free(&got);
}

/* Copies the parameter file with [mode.SECTION] KEY set to 'value'. */
static void edit_params(const char *from, const char *to, const char *section, const char *key,
                        double value, double *old)
{
    size_t len = 0;
    char *text = read_text(from, &len);
    assert_non_null(text);
    char head[128], keyeq[64];
    snprintf(head, sizeof head, "[mode.%s]", section);
    snprintf(keyeq, sizeof keyeq, "\n%s = ", key);
    char *sec = strstr(text, head);
    assert_non_null(sec);
    char *k = strstr(sec, keyeq);
    assert_non_null(k);
    char *val = k + strlen(keyeq);
    *old = strtod(val, NULL);
    char *eol = strchr(val, '\n');
    assert_non_null(eol);
    FILE *fp = fopen(to, "w");
    assert_non_null(fp);
    fprintf(fp, "%.*s%.17g%s", (int)(val - text), text, value, eol);
    assert_int_equal(fclose(fp), 0);
    free(text);
}

static void start_value_acts_as_the_parameter_file(void **state)
{
    (void)state;
    /* stand_normal (mode 13) is where the NEDC's standstills run */
    char edited[1024], sim2[1024], csv[1200];
    snprintf(edited, sizeof edited, "%s/edited.ini", T.dir);
    snprintf(sim2, sizeof sim2, "%s/sim_edited", T.dir);
    double old = 0.0;
    edit_params(T.params, edited, "stand_normal", "i_fcin_A", 0.0, &old);
    double value = old + 0.375;
    edit_params(T.params, edited, "stand_normal", "i_fcin_A", value, &old);
    assert_int_equal(sh("'%s' simulate configs/reference.ini --params '%s' --out '%s' "
                        "--controller-trace > /dev/null",
                        pmopt(), edited, sim2),
                     0);
    snprintf(csv, sizeof csv, "%s/controller.csv", sim2);
    fmu_trace want;
    read_controller_csv(csv, &want);
    char fmu[1024];
    snprintf(fmu, sizeof fmu, "%s/ctrl_fmi3_f64.fmu", T.dir);
    if (!exists(fmu)) {
        make_fmu(T.params, "ctrl_fmi3_f64", "--fmi 3", fmu, sizeof fmu);
    }
    char extra[128];
    snprintf(extra, sizeof extra, "--start-value stand_normal.i_fcin_A %.17g", value);
    fmu_trace got;
    run_fmusim(fmu, &want, extra, &got);
    assert_same_requests(&got, &want, true, "FMU with --start-value against the edited file");
    size_t differ = 0;
    for (size_t k = 0; k < want.n && k < T.ref.n; ++k) {
        differ += bits_of(want.rows[k].out[0]) != bits_of(T.ref.rows[k].out[0]);
    }
    assert_true(differ > 1000u); /* the change shows in the fuel-cell request */
    trace_free(&want);
    trace_free(&got);
}

static void another_step_size_is_refused(void **state)
{
    (void)state;
    char fmu[1024], log[1024];
    for (unsigned fmi = 2; fmi <= 3; ++fmi) {
        char name[32], opts[16];
        snprintf(name, sizeof name, "step_fmi%u", fmi);
        snprintf(opts, sizeof opts, "--fmi %u", fmi);
        make_fmu(T.params, name, opts, fmu, sizeof fmu);
        snprintf(log, sizeof log, "%s/step.log", T.dir);
        int rc = sh("'%s' --interface-type cs --stop-time 0.1 --output-interval 0.02 '%s' > '%s' "
                    "2>&1",
                    T.fmusim, fmu, log);
        char text[8192];
        read_into(log, text, sizeof text);
        assert_int_not_equal(rc, 0);
        assert_non_null(strstr(text, "[Error] doStep: communication step 0.02"));
        assert_non_null(strstr(text, "expected the controller's fixed sample period 0.01"));
    }
}

static void sources_build_strictly_and_against_the_standard(void **state)
{
    (void)state;
    const char *inc = "../shared/third_party/fmusim/include";
    for (unsigned fmi = 2; fmi <= 3; ++fmi) {
        char fmu[1024], src[1024];
        snprintf(fmu, sizeof fmu, "%s/ctrl_fmi%u_f32.fmu", T.dir, fmi);
        if (!exists(fmu)) {
            char name[32], opts[48];
            snprintf(name, sizeof name, "ctrl_fmi%u_f32", fmi);
            snprintf(opts, sizeof opts, "--fmi %u --real float", fmi);
            make_fmu(T.params, name, opts, fmu, sizeof fmu);
        }
        snprintf(src, sizeof src, "%s/src%u", T.dir, fmi);
        assert_int_equal(sh("rm -rf '%s' && mkdir -p '%s' && cd '%s' && unzip -q '%s'", src, src,
                            src, fmu),
                         0);
        /* the shipped sources, as the FMU was built and with every warning an error */
        assert_int_equal(sh("cd '%s/sources' && cc " STRICT_FLAGS " -fPIC -shared "
                            "-fvisibility=hidden -DPM_FIRMWARE_ONLY -DPM_REAL_FLOAT -I. *.c "
                            "-o '%s/strict.so'",
                            src, src),
                         0);
        /* the FMI adapter against the standard's own headers: every
         * signature is the standard's */
        assert_int_equal(sh("cc -std=c99 -pedantic -Wall -Wextra -Werror -fsyntax-only "
                            "-DPMFMU_WITH_FMI_HEADERS -I'%s' -Ifmu fmu/pmfmu_fmi%u.c",
                            inc, fmi),
                         0);
        assert_int_equal(sh("nm -D --defined-only '%s/strict.so' | awk '{print $3}' | "
                            "grep -v '^fmi%u' | grep -q . && exit 1 || exit 0",
                            src, fmi),
                         0); /* nothing but the fmiN functions is exported */
    }
}

static void build_description_validates(void **state)
{
    (void)state;
    if (!have_tool("xmllint")) {
        skip();
    }
    char dump_c[1024], dump[1024], xsd[1024], src[1024];
    snprintf(dump_c, sizeof dump_c, "%s/dump_xsd.c", T.dir);
    snprintf(dump, sizeof dump, "%s/dump_xsd", T.dir);
    snprintf(xsd, sizeof xsd, "%s/buildDescription.xsd", T.dir);
    write_text(dump_c, "#include <stdio.h>\n#include \"fmi3BuildDescriptionSchema.h\"\n"
                       "int main(void) { return fwrite(fmi3BuildDescriptionMerged_xsd, 1, "
                       "sizeof fmi3BuildDescriptionMerged_xsd, stdout) == "
                       "sizeof fmi3BuildDescriptionMerged_xsd ? 0 : 1; }\n");
    assert_int_equal(sh("cc -I../shared/third_party/fmusim/fmusim '%s' -o '%s' && '%s' > '%s'",
                        dump_c, dump, dump, xsd),
                     0);
    snprintf(src, sizeof src, "%s/src3", T.dir);
    char fmu[1024];
    snprintf(fmu, sizeof fmu, "%s/bd.fmu", T.dir);
    make_fmu(T.params, "bd", "--fmi 3 --real float", fmu, sizeof fmu);
    assert_int_equal(sh("rm -rf '%s' && mkdir -p '%s' && cd '%s' && unzip -q '%s'", src, src, src,
                        fmu),
                     0);
    assert_int_equal(sh("xmllint --noout --schema '%s' '%s/sources/buildDescription.xml' "
                        "2> /dev/null",
                        xsd, src),
                     0);
    char text[4096];
    char path[1200];
    snprintf(path, sizeof path, "%s/sources/buildDescription.xml", src);
    read_into(path, text, sizeof text);
    assert_non_null(strstr(text, "<PreprocessorDefinition name=\"PM_REAL_FLOAT\"/>"));
}

static void same_inputs_same_bytes_and_provenance(void **state)
{
    (void)state;
    char a[1024], b[1024];
    make_fmu(T.params, "same", "--fmi 3", a, sizeof a);
    snprintf(b, sizeof b, "%s/same_copy.fmu", T.dir);
    assert_int_equal(sh("cp '%s' '%s'", a, b), 0);
    make_fmu(T.params, "same", "--fmi 3", a, sizeof a); /* replaces pmopt's own FMU */
    assert_true(same_file(a, b));
    char md[1200], text[65536];
    snprintf(md, sizeof md, "%s/md.xml", T.dir);
    assert_int_equal(sh("unzip -p '%s' modelDescription.xml > '%s'", a, md), 0);
    read_into(md, text, sizeof text);
    assert_non_null(strstr(text, "generationTool=\"pmopt fmu"));
    assert_non_null(strstr(text, "picked.ini (FNV-1a 64 "));
    assert_non_null(strstr(text, "row="));      /* pick's provenance line */
    assert_non_null(strstr(text, "config_hash="));
    assert_non_null(strstr(text, "name=\"drive_normal.i_fcin_A\" valueReference=\"1024\" "
                                 "causality=\"parameter\" variability=\"tunable\""));
    assert_non_null(strstr(text, "fixedInternalStepSize=\"0.01\""));
}

/* One bad invocation: exit 2 and one line on stderr naming 'needle'. */
static void expect_bad(const char *env, const char *args, const char *needle)
{
    static run_result r;
    run_pmopt_in(T.dir, env, args, &r);
    if (r.rc != 2 || count_lines(r.err) != 1 || strstr(r.err, needle) == NULL) {
        fail_msg("pmopt %s: exit %d, stderr '%s' (expected exit 2, one line with '%s')", args,
                 r.rc, r.err, needle);
    }
}

static void bad_input_exits_2_and_writes_nothing(void **state)
{
    (void)state;
    char out[1024], notours[1024], badset[1024], args[4096], before[4096], after[4096];
    snprintf(out, sizeof out, "%s/bad.fmu", T.dir);
    snprintf(notours, sizeof notours, "%s/notours.fmu", T.dir);
    snprintf(badset, sizeof badset, "%s/bad_set.ini", T.dir);
    write_text(notours, "not an FMU\n");
    double old = 0.0;
    edit_params("configs/nonoptimal.ini", badset, "drive_normal", "i_fcin_A", NAN, &old);
    struct {
        const char *env;
        const char *fmt;
        const char *needle;
    } cases[] = {
        {"", "fmu %s --out %s", "bad_set.ini:"},
        {"", "fmu configs/nonoptimal.ini --out %s --fmi 4", "--fmi: '4' (expected 2 or 3)"},
        {"", "fmu configs/nonoptimal.ini --out %s --real half", "expected double or float"},
        {"", "fmu configs/nonoptimal.ini --out %s.zip", "expected a file name ending in .fmu"},
        {"CC=/nonexistent/cc", "fmu configs/nonoptimal.ini --out %s", "no C compiler"},
        {"CC=no-such-compiler-here", "fmu configs/nonoptimal.ini --out %s", "no C compiler"},
        {"", "fmu configs/nonoptimal.ini", "--out NAME.fmu is required"},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; ++i) {
        if (i == 0) {
            snprintf(args, sizeof args, cases[i].fmt, badset, out);
        } else {
            snprintf(args, sizeof args, cases[i].fmt, out);
        }
        expect_bad(cases[i].env, args, cases[i].needle);
        assert_false(exists(out));
    }
    read_into(notours, before, sizeof before);
    snprintf(args, sizeof args, "fmu configs/nonoptimal.ini --out %s", notours);
    expect_bad("", args, "exists and is not an FMU that pmopt wrote");
    read_into(notours, after, sizeof after);
    assert_string_equal(before, after);
    /* nothing left beside the out names (no temporary) */
    assert_int_equal(sh("ls '%s' | grep -q 'tmp' && exit 1 || exit 0", T.dir), 0);
}

/* The closed loop's outputs after each step (exact strings). */
typedef struct loop_trace {
    size_t n;
    double *soc_bat, *soc_sc, *fuel_kJ;
} loop_trace;

static void write_loop_row(FILE *fp, const fmu_trace *in, size_t k)
{
    fprintf(fp, "%.17g\n", in->rows[k].v_mps);
}

static double exact_field(const char *header, const char *line, const char *name)
{
    int col = column_of(header, name);
    const char *p = line;
    for (int c = 0; c < col; ++c) {
        p = strchr(p, ',');
        assert_non_null(p);
        ++p;
    }
    assert_true(*p == '"');
    char *end = NULL;
    double v = strtod(p + 1, &end);
    assert_true(end != NULL && *end == '"');
    return v;
}

static void read_loop_row(const char *header, const char *line, size_t k, void *user)
{
    loop_trace *t = user;
    t->soc_bat[k] = exact_field(header, line, "exact.soc_bat");
    t->soc_sc[k] = exact_field(header, line, "exact.soc_sc");
    t->fuel_kJ[k] = exact_field(header, line, "exact.fuel_kJ");
    t->n = k + 1;
}

static void closed_loop_fmu_reproduces_simulate(void **state)
{
    (void)state;
    char fmu[1024];
    snprintf(fmu, sizeof fmu, "%s/loop.fmu", T.dir);
    assert_int_equal(sh("'%s' fmu configs/reference.ini --plant --params '%s' --out '%s' --fmi 3 "
                        "> /dev/null",
                        pmopt(), T.params, fmu),
                     0);
    loop_trace lt = {0, calloc(T.ref.n, sizeof(double)), calloc(T.ref.n, sizeof(double)),
                     calloc(T.ref.n, sizeof(double))};
    assert_true(lt.soc_bat != NULL && lt.soc_sc != NULL && lt.fuel_kJ != NULL);
    run_chunks(fmu, &T.ref, "v_mps", write_loop_row,
               "--output-variable exact.soc_bat --output-variable exact.soc_sc "
               "--output-variable exact.fuel_kJ",
               "", read_loop_row, &lt);
    assert_int_equal(lt.n, T.ref.n);
    /* simulate's summary of the same run */
    char sim[1200], text[TEST_OUT_CAP];
    snprintf(sim, sizeof sim, "%s/sim.txt", T.dir);
    read_into(sim, text, sizeof text);
    const double fuel_kJ = value_of(text, "fuel_kJ");
    const double dsoc_bat = value_of(text, "dsoc_bat");
    const double dsoc_sc = value_of(text, "dsoc_sc");
    const size_t n = lt.n;
    const double d_fuel = lt.fuel_kJ[n - 1] - fuel_kJ;
    const double d_bat = (lt.soc_bat[n - 1] - T.ref.rows[0].in[1]) - dsoc_bat;
    const double d_sc = (lt.soc_sc[n - 1] - T.ref.rows[0].in[2]) - dsoc_sc;
    /* the SoCs at every sample against simulate's (its next sample's inputs) */
    double max_bat = 0.0, max_sc = 0.0;
    for (size_t k = 0; k + 1 < n; ++k) {
        max_bat = fmax(max_bat, fabs(lt.soc_bat[k] - T.ref.rows[k + 1].in[1]));
        max_sc = fmax(max_sc, fabs(lt.soc_sc[k] - T.ref.rows[k + 1].in[2]));
    }
    print_message("closed-loop FMU against simulate over the NEDC: fuel %.6f kJ (%+.3g kJ, "
                  "%+.3g %%), dsoc_bat %+.3g, dsoc_sc %+.3g, largest SoC gap %.3g / %.3g\n",
                  lt.fuel_kJ[n - 1], d_fuel, 100.0 * d_fuel / fuel_kJ, d_bat, d_sc, max_bat,
                  max_sc);
    assert_true(fabs(d_fuel) <= FMU_LOOP_FUEL_RTOL * fuel_kJ);
    assert_true(fabs(d_bat) <= FMU_LOOP_DSOC_TOL && fabs(d_sc) <= FMU_LOOP_DSOC_TOL);
    assert_true(max_bat <= FMU_LOOP_TRAJ_TOL && max_sc <= FMU_LOOP_TRAJ_TOL);
    free(lt.soc_bat);
    free(lt.soc_sc);
    free(lt.fuel_kJ);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(replay_reproduces_simulate),
        cmocka_unit_test(fmi2_double_is_simulate_bit_for_bit),
        cmocka_unit_test(fmi3_double_is_simulate_bit_for_bit),
        cmocka_unit_test(fmi2_float_is_the_float_controller),
        cmocka_unit_test(fmi3_float_is_the_float_controller),
        cmocka_unit_test(start_value_acts_as_the_parameter_file),
        cmocka_unit_test(multiset_fmu_is_the_multiset_controller),
        cmocka_unit_test(closed_loop_fmu_reproduces_simulate),
        cmocka_unit_test(another_step_size_is_refused),
        cmocka_unit_test(sources_build_strictly_and_against_the_standard),
        cmocka_unit_test(build_description_validates),
        cmocka_unit_test(same_inputs_same_bytes_and_provenance),
        cmocka_unit_test(bad_input_exits_2_and_writes_nothing),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
