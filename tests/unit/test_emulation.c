/*
 * test_emulation.c -- campaign_emulate (campaign/workflows/emulation.h) called as a
 * library with the built-in loopback rig on tests/data/cfg_small.ini
 * (0.05 s samples) at --speed 100, without real-time privileges.
 *
 * 1. Bad input comes back as PMO_ERR_PARSE / PMO_ERR_ARG with one line
 *    ("FILE:LINE: ..." for the config, an override, the parameter file, the
 *    cycle; "--duration: ...", "--spin-us: ..." for the options), the loop
 *    never ran (no on_start, no log line) and the output directory was not
 *    created.
 * 2. A short run: PMO_OK and completed; the summary is DIR/summary.txt byte
 *    for byte and lists the override; on_start was called once, before the
 *    first loop line; every line given to on_log is a line of
 *    DIR/emulation.log, in order; open loop, the plant follows the commands,
 *    so J_FC equals the offline simulation's (j_fc_dev_frac=0).
 * 3. A stop requested from on_start (as a signal handler would): PMO_OK, not
 *    completed, reason "stopped by SIGTERM", every output off, the files
 *    written.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "emulation.h"
#include "test_util.h"

static char g_tmp[600];

static int setup(void **state)
{
    (void)state;
    return scratch_dir_create(g_tmp, sizeof g_tmp, "test_emulation");
}

static int teardown(void **state)
{
    (void)state;
    return scratch_dir_remove(g_tmp);
}

/* What the hooks saw. */
typedef struct hooks_seen {
    size_t starts;
    size_t lines;
    size_t lines_before_start;
    char log[32768];
    size_t log_len;
    volatile sig_atomic_t stop;
    bool stop_at_start;
} hooks_seen;

static void on_log(const char *line, void *user)
{
    hooks_seen *h = user;
    h->lines++;
    if (h->starts == 0) {
        h->lines_before_start++;
    }
    int w = snprintf(h->log + h->log_len, sizeof h->log - h->log_len, "%s\n", line);
    if (w > 0 && h->log_len + (size_t)w < sizeof h->log) {
        h->log_len += (size_t)w;
    }
}

static void on_start(void *user)
{
    hooks_seen *h = user;
    h->starts++;
    if (h->stop_at_start) {
        h->stop = SIGTERM;
    }
}

static void request_small(emulation_request *rq, const char *out_dir, hooks_seen *h)
{
    memset(rq, 0, sizeof *rq);
    memset(h, 0, sizeof *h);
    rq->config_path = "tests/data/cfg_small.ini";
    rq->out_dir = out_dir;
    rq->speed = 100.0;
    rq->duration_s = 5.0;
    rq->rt_priority = 0;
    rq->lock_memory = false;
    rq->stop = &h->stop;
    rq->on_log = on_log;
    rq->on_start = on_start;
    rq->user = h;
}

static void bad_input_runs_nothing(void **state)
{
    (void)state;
    static emulation_outcome out;
    char dir[800];
    snprintf(dir, sizeof dir, "%s/bad", g_tmp);
    const char *bad_set[] = {"objective.formulation=x"};
    static const struct {
        const char *config;
        int what; /* 0 as is, 1 --set, 2 params, 3 duration, 4 spin, 5 cycle */
        pmo_status want;
        const char *prefix, *needle;
    } cases[] = {
        {"tests/data/bad_cfg_nul.ini", 0, PMO_ERR_PARSE, "tests/data/bad_cfg_nul.ini:3: ",
         "NUL byte"},
        {"tests/data/cfg_small.ini", 1, PMO_ERR_PARSE, "--set: [objective] formulation = x",
         "penalty or sustaining"},
        {"tests/data/cfg_small.ini", 2, PMO_ERR_PARSE,
         "tests/data/bad_params_ts_mismatch.ini:146: ", "differs from the config"},
        {"tests/data/cfg_small.ini", 3, PMO_ERR_ARG, "--duration: 5000 out of range",
         "the cycle's duration"},
        {"tests/data/cfg_small.ini", 4, PMO_ERR_ARG, "--spin-us: 600 out of range",
         "below the period, 500 us"},
        {"tests/data/cfg_small.ini", 5, PMO_ERR_PARSE, "tests/data/bad_cycle_one_row.csv:2: ",
         "only one data row"},
    };
    for (size_t k = 0; k < sizeof cases / sizeof cases[0]; ++k) {
        emulation_request rq;
        hooks_seen h;
        request_small(&rq, dir, &h);
        rq.config_path = cases[k].config;
        if (cases[k].what == 1) {
            rq.sets = bad_set;
            rq.n_sets = 1;
        } else if (cases[k].what == 2) {
            rq.params_path = "tests/data/bad_params_ts_mismatch.ini";
        } else if (cases[k].what == 3) {
            rq.duration_s = 5000.0;
        } else if (cases[k].what == 4) {
            rq.spin_us = 600.0;
        } else if (cases[k].what == 5) {
            rq.cycle_path = "tests/data/bad_cycle_one_row.csv";
        }
        pmo_err err;
        pmo_err_clear(&err);
        pmo_status st = campaign_emulate(&rq, &out, &err);
        if (st != cases[k].want || strncmp(err.msg, cases[k].prefix, strlen(cases[k].prefix)) !=
                                       0 ||
            strstr(err.msg, cases[k].needle) == NULL || strchr(err.msg, '\n') != NULL) {
            fail_msg("case %zu: status %d (want %d), '%s' (want '%s...%s...')", k, (int)st,
                     (int)cases[k].want, err.msg, cases[k].prefix, cases[k].needle);
        }
        assert_false(out.ran);
        assert_int_equal(h.starts, 0);
        assert_int_equal(h.lines, 0);
        assert_false(exists(dir));
    }
}

static void short_run_and_its_files(void **state)
{
    (void)state;
    static emulation_outcome out;
    static hooks_seen h;
    char dir[800];
    snprintf(dir, sizeof dir, "%s/run", g_tmp);
    emulation_request rq;
    request_small(&rq, dir, &h);
    const char *sets[] = {"supercap.r2_module_Ohm=1e9"};
    rq.sets = sets;
    rq.n_sets = 1;
    pmo_err err;
    pmo_err_clear(&err);
    if (campaign_emulate(&rq, &out, &err) != PMO_OK) {
        fail_msg("campaign_emulate: %s", err.msg);
    }
    assert_true(out.ran);
    assert_true(out.completed);
    assert_string_equal(out.reason, "completed");
    assert_int_equal(out.res.samples, 100);
    assert_true(out.res.all_off);
    assert_int_equal(h.starts, 1);
    assert_int_equal(h.lines_before_start, 1); /* the provenance line */
    assert_true(h.lines > 5);
    assert_non_null(strstr(out.summary, "status=completed\n"));
    assert_non_null(strstr(out.summary, "\nset=supercap.r2_module_Ohm=1e9\nparams="));
    assert_non_null(strstr(out.summary, "\nj_fc_dev_frac=0\n"));
    assert_true(value_of(out.summary, "samples") == 100.0);
    char path[900];
    snprintf(path, sizeof path, "%s/summary.txt", dir);
    char *text = read_text(path, NULL);
    assert_non_null(text);
    assert_string_equal(text, out.summary);
    free(text);
    snprintf(path, sizeof path, "%s/emulation.log", dir);
    text = read_text(path, NULL);
    assert_non_null(text);
    assert_string_equal(text, h.log);
    free(text);
    snprintf(path, sizeof path, "%s/emulation.csv", dir);
    text = read_text(path, NULL);
    assert_non_null(text);
    assert_int_equal(count_lines(text), 101);
    free(text);
}

static void stop_from_on_start(void **state)
{
    (void)state;
    static emulation_outcome out;
    static hooks_seen h;
    char dir[800];
    snprintf(dir, sizeof dir, "%s/stopped", g_tmp);
    emulation_request rq;
    request_small(&rq, dir, &h);
    h.stop_at_start = true;
    pmo_err err;
    pmo_err_clear(&err);
    if (campaign_emulate(&rq, &out, &err) != PMO_OK) {
        fail_msg("campaign_emulate: %s", err.msg);
    }
    assert_true(out.ran);
    assert_false(out.completed);
    assert_int_equal(out.res.stop, EMU_STOP_SIGNAL);
    assert_string_equal(out.reason, "stopped by SIGTERM");
    assert_true(out.res.all_off);
    assert_non_null(strstr(out.summary, "status=stopped\nstop=signal\nreason=stopped by SIGTERM\n"));
    assert_non_null(strstr(h.log, "run stopped (signal): stopped by SIGTERM"));
    char path[900];
    snprintf(path, sizeof path, "%s/summary.txt", dir);
    assert_true(exists(path));
    snprintf(path, sizeof path, "%s/emulation.csv", dir);
    assert_true(exists(path));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(bad_input_runs_nothing),
        cmocka_unit_test(short_run_and_its_files),
        cmocka_unit_test(stop_from_on_start),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
