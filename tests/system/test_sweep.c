/*
 * test_sweep.c -- 'pmopt sweep' end to end through $PMOPT (default
 * build/pmopt), run from the repository root.
 *
 * 1. The paper's section-7 sizing sweep on configs/reference.ini, sizes 1, 2,
 *    4, 8 strings (1/4, 1/2, 1 and 2 x the reference of 4) on a reduced
 *    budget: pop 16, 6 generations, seed 1, 2 threads, the default pick rule
 *    (sustaining: |dE_store| within the run's 19.1 kJ).  Every number of
 *    sweep.csv is checked against an independent path: the non-optimal set's
 *    energy account against 'pmopt simulate' on a config file with that
 *    sc_parallel (fuel, H2, J_FC, dE_store, E_total, E_terminal, the losses
 *    and their split, fuel_sustain with the sweep's slope), E_total against
 *    J_FC - dE_store and against load + converter + storage losses (energy
 *    balance), the slope and J1711 intercept against the campaign's own
 *    charge balance in its manifest and against a least-squares refit of
 *    sweep_charge_balance.csv, the statistics against the written traces,
 *    front_size and hv_final against each run's front.csv and
 *    convergence.csv.  The findings as our model gives them on this budget
 *    (measured 2026-12-15; the report states the same):
 *    - no size has a charge-sustaining front row at 112 evaluations (the
 *      nearest |dE_store| 450.1, 283.5, 31.7 kJ at 2, 4, 8 strings): every
 *      picked column is nan and the report says why.  The quarter size has no
 *      feasible set at all (the paper: minimisation is not possible with it
 *      within its iterations); the non-optimal set leaves 164.3 kJ of the
 *      load unmet there and 3.5 kJ at half size.
 *    - "total energy falls as the supercap grows" (fig 25): does NOT hold
 *      on the honest account.  Over the sizes that meet the load the
 *      non-optimal set's E_total = J_FC - dE_store rises 4433.2 -> 4493.4 kJ
 *      from 4 to 8 strings and its charge-sustaining fuel (J1711 intercept)
 *      11446.1 -> 11546.5 kJ.  The paper's terminal measure falls (4147.7,
 *      4142.2, 4126.8 kJ at 2, 4, 8) because it does not see the storage
 *      losses: the self-discharge through R_2 grows with the bank (30.6,
 *      61.0, 119.8, 234.4 kJ; the known 124 kJ at 4 and 235 kJ at 8 within
 *      5 %) while the resistive losses fall (758.8, 295.4, 171.3, 132.2 kJ).
 *      Storage losses at 4 strings: 291.0 kJ (the known 288 kJ within 2 %).
 *    - the smallest size fluctuates most: holds for the non-optimal set
 *      (SoC_sc std 0.186, 0.102, 0.054, 0.030).
 * 1b. The same with --set supercap.r2_module_Ohm=1e9 (no self-discharge;
 *    the config's upper bound) at 4 and 8 strings, --pick sustaining=1000
 *    (a tolerance this budget reaches; the fit's points span about -1000 to
 *    0 kJ, so the correction interpolates): the override recorded in every
 *    manifest and applied by the independent 'pmopt simulate --set', the
 *    picked sets checked like the non-optimal one ('pmopt pick' + 'pmopt
 *    simulate --params'), self-discharge below 0.01 kJ.  Findings (measured
 *    2026-12-15): without self-discharge the paper's fig 25 finding holds
 *    for the non-optimal set (E_total 4310.3 -> 4261.2 kJ, J1711 fuel
 *    11183.8 -> 11062.5 kJ from 4 to 8 strings) and for the picked sets
 *    (fuel at dE_store = 0: 11082.4 -> 10920.9 kJ), and the picked sets use
 *    less charge-corrected fuel than the non-optimal set (-0.9 %, -1.3 %).
 * 2. --n-fc, --pick knee and missing gnuplot (PATH without it) on a 130 s
 *    cycle: the size directories, the overrides recorded per run, the n_fc
 *    column, the FC converter rating scaled with n_fc, every CSV without
 *    any plot.
 * 3. Bad input (among it --set): exit 2, one line on stderr ("--set: ..."
 *    for an override), nothing written.
 * 4. --benchmarks on a 60 s cycle at 2 and 4 strings: every DP and ECMS
 *    column of sweep.csv against 'pmopt dp' and 'pmopt ecms' run on their
 *    own with --set supercap.sc_parallel=K (an independent path through
 *    baselines/), the charge correction against fuel - slope x dE_store
 *    with the size's own slope, the percentages above the DP recomputed;
 *    the rule-based non-optimal set above the DP at every size; the knee
 *    set (--pick knee) against 'pmopt dp' from its own initial SoCs, read
 *    from its picked.ini.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include "test_util.h"
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>

#include "config.h"
#include "pmo_status.h"
#include "overrides.h"
#include "study_util.h"

#define MAX_ROWS 16
#define MAX_COLS 160

static char g_tmp[256]; /* this process's scratch directory */

/* run_pmopt_in with this process's scratch directory */
static void run_pmopt(const char *env, const char *args, run_result *r)
{
    run_pmopt_in(g_tmp, env, args, r);
}

/* A small CSV table: header names and numeric rows ("nan" allowed). */
typedef struct table {
    size_t n_rows, n_cols;
    char names[MAX_COLS][64];
    double v[MAX_ROWS * 4][MAX_COLS];
    char header[4096];
} table;

static void read_table(const char *path, table *t, size_t max_rows)
{
    memset(t, 0, sizeof *t);
    FILE *fp = fopen(path, "r");
    if (fp == NULL) {
        fail_msg("cannot open %s", path);
    }
    static char line[16384];
    size_t row = 0;
    while (fgets(line, sizeof line, fp) != NULL) {
        line[strcspn(line, "\r\n")] = '\0';
        if (t->n_cols == 0) {
            snprintf(t->header, sizeof t->header, "%.4000s", line);
            for (char *tok = strtok(line, ","); tok != NULL && t->n_cols < MAX_COLS;
                 tok = strtok(NULL, ",")) {
                snprintf(t->names[t->n_cols++], 64, "%s", tok);
            }
            continue;
        }
        if (row >= max_rows) {
            break;
        }
        size_t c = 0;
        for (char *p = line; c < t->n_cols; ++c) {
            char *end;
            t->v[row][c] = strtod(p, &end);
            if (end == p) {
                fail_msg("%s: row %zu column %zu not a number", path, row + 1, c);
            }
            p = end;
            if (*p == ',') {
                ++p;
            }
        }
        ++row;
    }
    fclose(fp);
    t->n_rows = row;
}

static size_t col(const table *t, const char *name)
{
    for (size_t c = 0; c < t->n_cols; ++c) {
        if (strcmp(t->names[c], name) == 0) {
            return c;
        }
    }
    fail_msg("no column %s", name);
    return 0;
}

/* configs/reference.ini with 'sc_parallel = 4' replaced by K (a plant the
 * study itself did not build). */
static void write_config_k(const char *path, size_t k)
{
    static char text[TEST_OUT_CAP];
    read_into("configs/reference.ini", text, sizeof text);
    char *at = strstr(text, "sc_parallel = 4 ");
    assert_non_null(at);
    FILE *fp = fopen(path, "w");
    assert_non_null(fp);
    fwrite(text, 1, (size_t)(at - text), fp);
    fprintf(fp, "sc_parallel = %zu ", k);
    fputs(at + strlen("sc_parallel = 4 "), fp);
    fclose(fp);
}

static bool gnuplot_here(void)
{
    int rc = system("command -v gnuplot >/dev/null 2>&1");
    return rc == 0;
}

/* ---- 1. the reference sweep ---- */

static const size_t sizes[4] = {1, 2, 4, 8};

/* The energy account's columns (study_util.h), in sweep.csv's order. */
static const char *const account[] = {
    "fuel_kJ",       "h2_g",          "j_fc_kJ",        "de_store_kJ",         "e_total_kJ",
    "fuel_sustain_kJ", "e_terminal_kJ", "e_load_kJ",    "unmet_kJ",            "e_loss_dcdc_kJ",
    "e_loss_bat_kJ", "e_loss_sc_kJ",  "e_loss_resistive_kJ", "e_loss_selfdischarge_kJ"};
#define N_ACCOUNT (sizeof account / sizeof account[0])

static void expect_header(const table *t)
{
    char want[4096];
    size_t n = (size_t)snprintf(want, sizeof want, "sc_parallel,n_fc,row");
    for (size_t k = 0; k < N_ACCOUNT; ++k) {
        n += (size_t)snprintf(want + n, sizeof want - n, ",%s", account[k]);
    }
    n += (size_t)snprintf(want + n, sizeof want - n, ",dsoc_bat,dsoc_sc,soc_sc_std,"
                                                     "soc_bat_range");
    for (size_t k = 0; k < N_ACCOUNT; ++k) {
        n += (size_t)snprintf(want + n, sizeof want - n, ",nonopt_%s", account[k]);
    }
    snprintf(want + n, sizeof want - n,
             ",nonopt_dsoc_bat,nonopt_dsoc_sc,nonopt_soc_sc_std,nonopt_soc_bat_range,"
             "nonopt_intercept_fuel_kJ,sustain_slope,sustain_r2,front_size,hv_final,"
             "evaluations,wall_s,dp_fuel_kJ,dp_fast_fuel_kJ,dp_fast_de_store_kJ,"
             "dp_fuel_sustain_kJ,ecms_fuel_kJ,ecms_de_store_kJ,ecms_fuel_sustain_kJ,ecms_s,"
             "pick_above_dp_pct,nonopt_above_dp_pct,dp_pick_fuel_kJ,dp_pick_fast_fuel_kJ,"
             "dp_pick_fast_de_store_kJ,dp_pick_fuel_sustain_kJ");
    assert_string_equal(t->header, want);
}

/* t's value of column 'prefix''name' in row i. */
static double at(const table *t, size_t i, const char *prefix, const char *name)
{
    char c[96];
    snprintf(c, sizeof c, "%s%s", prefix, name);
    return t->v[i][col(t, c)];
}

/* The number after "key=" in a manifest's text (NaN if absent). */
static double manifest_num(const char *text, const char *key)
{
    char k[80];
    snprintf(k, sizeof k, "\n%s = ", key);
    const char *p = strstr(text, k);
    return p != NULL ? strtod(p + strlen(k), NULL) : NAN;
}

/* The number of data rows of a CSV and the least |de_store_kJ| in it. */
static size_t front_rows(const char *path, double *min_abs_de_kJ)
{
    static table fr;
    read_table(path, &fr, MAX_ROWS * 4);
    *min_abs_de_kJ = INFINITY;
    for (size_t i = 0; i < fr.n_rows; ++i) {
        *min_abs_de_kJ = fmin(*min_abs_de_kJ, fabs(fr.v[i][col(&fr, "de_store_kJ")]));
    }
    return fr.n_rows;
}

/* The least-squares line y = a + b x through the points (independent of
 * the program's fit). */
static void fit_line(const double *x, const double *y, size_t n, double *a, double *b)
{
    double mx = 0, my = 0;
    for (size_t i = 0; i < n; ++i) {
        mx += x[i] / (double)n;
        my += y[i] / (double)n;
    }
    double sxy = 0, sxx = 0;
    for (size_t i = 0; i < n; ++i) {
        sxy += (x[i] - mx) * (y[i] - my);
        sxx += (x[i] - mx) * (x[i] - mx);
    }
    *b = sxy / sxx;
    *a = my - *b * mx;
}

/* The std-dev of SoC_sc and the number of rows of a 10 Hz trace. */
static double trace_sc_std(const char *path, double *rows)
{
    FILE *fp = fopen(path, "r");
    if (fp == NULL) {
        fail_msg("cannot open %s", path);
    }
    static char line[512];
    assert_non_null(fgets(line, sizeof line, fp));
    assert_string_equal(line, "t_s,soc_bat,soc_sc,p_fc_kW,i_board_A,i_fc_A,i_bat_A,i_sc_A,"
                              "mode\n");
    double n = 0, mean = 0, m2 = 0;
    while (fgets(line, sizeof line, fp) != NULL) {
        double ts, sb, ssc;
        assert_int_equal(sscanf(line, "%lf,%lf,%lf", &ts, &sb, &ssc), 3);
        n += 1;
        double d = ssc - mean;
        mean += d / n;
        m2 += d * (ssc - mean);
    }
    fclose(fp);
    *rows = n;
    return sqrt(m2 / n);
}

/* Row i of a sweep's account 'prefix' ("" or "nonopt_") against the output
 * of 'pmopt simulate' on the same plant and set ('s'), with the sweep's
 * own slope for the charge correction, and the energy balances. */
static void check_account(const table *t, size_t i, const char *prefix, const char *s)
{
    for (size_t k = 0; k < N_ACCOUNT; ++k) {
        if (strcmp(account[k], "fuel_sustain_kJ") == 0 ||
            strstr(account[k], "_loss_resistive") != NULL ||
            strstr(account[k], "_loss_selfdischarge") != NULL) {
            continue;
        }
        double want = value_of(s, account[k]);
        if (!pmo_near(at(t, i, prefix, account[k]), want, 1e-7, 2e-5)) {
            fail_msg("row %zu %s%s = %.9g, simulate %.9g", i, prefix, account[k],
                     at(t, i, prefix, account[k]), want);
        }
    }
    double fuel = value_of(s, "fuel_kJ"), de = value_of(s, "de_store_kJ");
    double slope = at(t, i, "", "sustain_slope");
    assert_true(pmo_near(at(t, i, prefix, "fuel_sustain_kJ"), fuel - slope * de, 1e-7, 1e-4));
    /* the loss split from simulate's own terms */
    assert_true(pmo_near(at(t, i, prefix, "e_loss_resistive_kJ"),
                         value_of(s, "e_loss_bat_kJ") + value_of(s, "e_loss_sc_series_kJ"), 1e-7,
                         2e-5));
    assert_true(pmo_near(at(t, i, prefix, "e_loss_selfdischarge_kJ"),
                         value_of(s, "e_loss_sc_leak_kJ"), 1e-7, 2e-5));
    /* E_total = J_FC - dE_store, and = load + converters + storage losses */
    double e_total = at(t, i, prefix, "e_total_kJ");
    assert_true(pmo_near(e_total, value_of(s, "j_fc_kJ") - de, 1e-8, 2e-5));
    assert_true(pmo_near(e_total, value_of(s, "e_load_kJ") + value_of(s, "e_loss_dcdc_kJ") +
                                      value_of(s, "e_loss_bat_kJ") + value_of(s, "e_loss_sc_kJ"),
                         1e-8, 1e-4));
    /* the split sums to the storage losses up to the per-sample integration */
    double storage = at(t, i, prefix, "e_loss_bat_kJ") + at(t, i, prefix, "e_loss_sc_kJ");
    assert_true(pmo_near(at(t, i, prefix, "e_loss_resistive_kJ") +
                             at(t, i, prefix, "e_loss_selfdischarge_kJ"),
                         storage, 2e-3, 0.1));
}

/* Column checks shared by both sweeps for the non-optimal set of row i
 * (size k): 'pmopt simulate' on a file of that size, the run's manifest
 * (its own charge balance) and a refit of sweep_charge_balance.csv. */
static void check_nonopt(const char *dir, const table *t, size_t i, size_t k, const char *sets,
                         run_result *s)
{
    char cfg_k[700], args[2048], path[1400];
    snprintf(cfg_k, sizeof cfg_k, "%s/ref_sc%zu.ini", g_tmp, k);
    write_config_k(cfg_k, k);
    snprintf(args, sizeof args, "simulate %s%s", cfg_k, sets);
    run_pmopt("", args, s);
    assert_int_equal(s->rc, 0);
    check_account(t, i, "nonopt_", s->out);
    /* the non-optimal set's fuel_sustain is simulate's own: the same fit */
    assert_true(pmo_near(at(t, i, "", "sustain_slope"), value_of(s->out, "sustain_slope"), 1e-8,
                         0));
    assert_true(pmo_near(at(t, i, "nonopt_", "fuel_sustain_kJ"),
                         value_of(s->out, "fuel_sustain_kJ"), 1e-8, 1e-4));
    assert_true(pmo_near(at(t, i, "", "nonopt_soc_bat_range"),
                         value_of(s->out, "soc_bat_max") - value_of(s->out, "soc_bat_min"), 0,
                         2e-6));
    /* the campaign's own charge balance at this size (manifest.ini) */
    static char text[TEST_OUT_CAP];
    snprintf(path, sizeof path, "%s/sc_%zu/manifest.ini", dir, k);
    read_into(path, text, sizeof text);
    assert_non_null(strstr(text, "sustain_quantity = fuel_kJ\n"));
    assert_true(pmo_near(manifest_num(text, "sustain_slope"), at(t, i, "", "sustain_slope"),
                         1e-8, 0));
    assert_true(pmo_near(manifest_num(text, "sustain_intercept"),
                         at(t, i, "", "nonopt_intercept_fuel_kJ"), 1e-8, 0));
    /* a refit of the points the sweep wrote */
    static table cb;
    snprintf(path, sizeof path, "%s/sweep_charge_balance.csv", dir);
    read_table(path, &cb, MAX_ROWS * 4);
    double x[16], y[16];
    size_t n = 0;
    for (size_t r = 0; r < cb.n_rows; ++r) {
        if (cb.v[r][0] == (double)k && n < 16) {
            x[n] = cb.v[r][col(&cb, "de_store_kJ")];
            y[n++] = cb.v[r][col(&cb, "fuel_kJ")];
        }
    }
    assert_int_equal(n, 12);
    double a, b;
    fit_line(x, y, n, &a, &b);
    assert_true(pmo_near(a, at(t, i, "", "nonopt_intercept_fuel_kJ"), 1e-7, 0));
    assert_true(pmo_near(b, at(t, i, "", "sustain_slope"), 1e-6, 0));
    /* the statistics from the non-optimal trace */
    double rows;
    snprintf(path, sizeof path, "%s/trace_nonopt_sc_%zu.csv", dir, k);
    double sd = trace_sc_std(path, &rows);
    assert_true(rows == 12000.0);
    assert_true(pmo_near(at(t, i, "", "nonopt_soc_sc_std"), sd, 0.01, 1e-4));
}

static void reference_sweep(void **state)
{
    (void)state;
    char dir[600], args[2048], path[1400];
    snprintf(dir, sizeof dir, "%s/ref", g_tmp);
    snprintf(args, sizeof args,
             "sweep configs/reference.ini --sc-parallel 8,4,2,1 --out %s --pop 16 "
             "--generations 6 --seed 1 --threads 2 --quiet",
             dir);
    static run_result r;
    run_pmopt("", args, &r);
    if (r.rc != 0) {
        fail_msg("rc=%d stderr=%s", r.rc, r.err);
    }
    assert_true(value_of(r.out, "sizes") == 4.0);
    assert_true(value_of(r.out, "picked") == 0.0); /* no charge-sustaining row: see header */
    static table t;
    snprintf(path, sizeof path, "%s/sweep.csv", dir);
    read_table(path, &t, MAX_ROWS);
    expect_header(&t);
    assert_int_equal(t.n_rows, 4);
    static table nt;
    snprintf(path, sizeof path, "%s/sweep_nonopt.csv", dir);
    read_table(path, &nt, MAX_ROWS);
    assert_int_equal(nt.n_rows, 4);
    double e_no[4], icpt[4], e_term[4], unmet[4], sd[4], res[4], std_no[4], near[4];
    for (size_t i = 0; i < 4; ++i) {
        size_t k = sizes[i];
        /* sorted, one row per size, same budget and threads in every run */
        assert_true(at(&t, i, "", "sc_parallel") == (double)k);
        assert_true(at(&t, i, "", "n_fc") == 4.0);
        assert_true(at(&t, i, "", "evaluations") == 16.0 * 7.0);
        assert_true(at(&t, i, "", "wall_s") > 0.0);
        char man[1400], text[TEST_OUT_CAP];
        snprintf(man, sizeof man, "%s/sc_%zu/manifest.ini", dir, k);
        read_into(man, text, sizeof text);
        char want[64];
        snprintf(want, sizeof want, "overrides = sc_parallel=%zu\n", k);
        assert_non_null(strstr(text, want));
        assert_non_null(strstr(text, "threads = 2\n"));
        assert_non_null(strstr(text, "seed = 1\n"));
        assert_null(strstr(text, "set_1 ="));
        /* hv_final: the run's last convergence row */
        static table conv;
        snprintf(path, sizeof path, "%s/sc_%zu/convergence.csv", dir, k);
        read_table(path, &conv, MAX_ROWS * 4);
        assert_int_equal(conv.n_rows, 7);
        assert_true(pmo_near(at(&t, i, "", "hv_final"), conv.v[6][col(&conv, "hypervolume")],
                             1e-8, 1e-9));
        /* front_size and why nothing is picked: the front's own rows */
        snprintf(path, sizeof path, "%s/sc_%zu/front.csv", dir, k);
        size_t rows = front_rows(path, &near[i]);
        assert_true(at(&t, i, "", "front_size") == (double)rows);
        /* the picked set's columns are nan, the rest is there */
        assert_true(isnan(at(&t, i, "", "row")));
        for (size_t c = 0; c < N_ACCOUNT; ++c) {
            assert_true(isnan(at(&t, i, "", account[c])));
        }
        snprintf(path, sizeof path, "%s/trace_sc_%zu.csv", dir, k);
        assert_false(exists(path));
        /* the non-optimal set against independent paths */
        static run_result s;
        check_nonopt(dir, &t, i, k, "", &s);
        for (size_t c = 0; c < N_ACCOUNT; ++c) {
            assert_true(pmo_near(nt.v[i][col(&nt, account[c])], at(&t, i, "nonopt_", account[c]),
                                 1e-12, 0) ||
                        (isnan(nt.v[i][col(&nt, account[c])]) &&
                         isnan(at(&t, i, "nonopt_", account[c]))));
        }
        assert_true(pmo_near(nt.v[i][col(&nt, "e_loss_sc_leak_kJ")],
                             value_of(s.out, "e_loss_sc_leak_kJ"), 1e-7, 2e-5));
        e_no[i] = at(&t, i, "nonopt_", "e_total_kJ");
        icpt[i] = at(&t, i, "", "nonopt_intercept_fuel_kJ");
        e_term[i] = at(&t, i, "nonopt_", "e_terminal_kJ");
        unmet[i] = at(&t, i, "nonopt_", "unmet_kJ");
        sd[i] = at(&t, i, "nonopt_", "e_loss_selfdischarge_kJ");
        res[i] = at(&t, i, "nonopt_", "e_loss_resistive_kJ");
        std_no[i] = at(&t, i, "", "nonopt_soc_sc_std");
        if (i == 2) {
            /* the reference size: storage losses ~288 kJ, self-discharge ~124 kJ */
            double storage = at(&t, i, "nonopt_", "e_loss_bat_kJ") +
                             at(&t, i, "nonopt_", "e_loss_sc_kJ");
            assert_true(pmo_near(storage, 288.0, 0.02, 0));
            assert_true(pmo_near(sd[i], 124.0, 0.05, 0));
        }
    }
    /* the paper's findings as our model gives them (see the header) */
    assert_true(at(&t, 0, "", "front_size") == 0.0);        /* quarter: nothing feasible */
    assert_true(unmet[0] > 100.0 && unmet[1] > 1.0);         /* non-opt: load not met */
    assert_true(unmet[2] <= 0.01 && unmet[3] <= 0.01);
    for (size_t i = 1; i < 4; ++i) {
        assert_true(near[i] > 19.2);                         /* no sustaining row */
    }
    assert_true(e_no[3] > e_no[2]);                          /* E_total rises 4 -> 8 */
    assert_true(icpt[3] > icpt[2]);                          /* and the J1711 fuel */
    assert_true(e_term[1] > e_term[2] && e_term[2] > e_term[3]); /* fig 25's measure falls */
    for (size_t i = 1; i < 4; ++i) {
        assert_true(sd[i] > sd[i - 1]);                      /* self-discharge grows */
        assert_true(res[i] < res[i - 1]);                    /* resistive falls */
        assert_true(std_no[0] > std_no[i]);                  /* quarter fluctuates most */
    }
    assert_true(pmo_near(sd[3], 235.0, 0.05, 0));            /* ~235 kJ at 8 strings */
    /* the report says the same, and how it was run */
    static char rep[TEST_OUT_CAP];
    snprintf(path, sizeof path, "%s/report.md", dir);
    read_into(path, rep, sizeof rep);
    assert_non_null(strstr(rep, "seed 1, population 16, 6 generations, 2 threads"));
    assert_non_null(strstr(rep, "pmopt 0."));
    assert_non_null(strstr(rep, "- --set: none\n"));
    assert_non_null(strstr(rep, "pick rule per size: `sustaining`"));
    assert_non_null(strstr(rep, "**No picked set at sc_parallel 1**: the campaign found no "
                                "feasible parameter set in 112 evaluations"));
    assert_non_null(strstr(rep, "**No picked set at sc_parallel 4**: the rule `sustaining` "
                                "selects none of the 16 front rows"));
    assert_non_null(strstr(rep, "left out: sc_parallel 1, 164.3 kJ unmet, sc_parallel 2, "
                                "3.5 kJ unmet"));
    assert_non_null(strstr(rep, "E_total = J_FC - dE_store 4433.2, 4493.4 kJ: **does not "
                                "hold** (rises throughout)"));
    assert_non_null(strstr(rep, "charge-sustaining fuel (J1711 intercept) 11446.1, 11546.5 kJ: "
                                "**does not hold** (rises throughout)"));
    assert_non_null(strstr(rep, "fluctuates most): non-optimal set **holds**"));
    assert_non_null(strstr(rep, "self-discharge 30.6, 61.0, 119.8, 234.4 kJ **rises**"));
    assert_non_null(strstr(rep, "| `sc_8` | - | `sustaining` | no pick"));
    if (gnuplot_here()) {
        static const char *const plots[] = {"convergence", "soc_fc", "energy"};
        for (size_t p = 0; p < 3; ++p) {
            for (size_t e = 0; e < 3; ++e) {
                static const char *const ext[] = {"gp", "png", "svg"};
                snprintf(path, sizeof path, "%s/%s.%s", dir, plots[p], ext[e]);
                if (!exists(path)) {
                    fail_msg("missing %s", path);
                }
            }
        }
        assert_non_null(strstr(rep, "![energy](energy.png) ([SVG](energy.svg))"));
        assert_non_null(strstr(r.out, "plots=made\n"));
    }
}

/* ---- 1b. picked sets, with --set: no self-discharge ---- */

static void picked_sweep_without_self_discharge(void **state)
{
    (void)state;
    static const size_t ks[2] = {4, 8};
    static const char *const set = " --set supercap.r2_module_Ohm=1e9";
    char dir[600], args[2048], path[1400];
    snprintf(dir, sizeof dir, "%s/picked", g_tmp);
    snprintf(args, sizeof args,
             "sweep configs/reference.ini --sc-parallel 4,8 --out %s --pop 16 "
             "--generations 6 --seed 1 --threads 2 --quiet --pick sustaining=1000%s",
             dir, set);
    static run_result r;
    run_pmopt("", args, &r);
    if (r.rc != 0) {
        fail_msg("rc=%d stderr=%s", r.rc, r.err);
    }
    assert_true(value_of(r.out, "picked") == 2.0);
    static table t;
    snprintf(path, sizeof path, "%s/sweep.csv", dir);
    read_table(path, &t, MAX_ROWS);
    expect_header(&t);
    assert_int_equal(t.n_rows, 2);
    double sust[2], icpt[2], e_no[2];
    for (size_t i = 0; i < 2; ++i) {
        size_t k = ks[i];
        char text[TEST_OUT_CAP];
        snprintf(path, sizeof path, "%s/sc_%zu/manifest.ini", dir, k);
        read_into(path, text, sizeof text);
        assert_non_null(strstr(text, "set_1 = supercap.r2_module_Ohm=1e9\n"));
        static run_result s;
        check_nonopt(dir, &t, i, k, set, &s);
        /* no self-discharge: nothing leaks (the R_3 bleed does not close) */
        assert_true(fabs(at(&t, i, "nonopt_", "e_loss_selfdischarge_kJ")) < 0.01);
        /* no --benchmarks: no DP or ECMS figure */
        assert_true(isnan(at(&t, i, "", "dp_fuel_sustain_kJ")));
        assert_true(isnan(at(&t, i, "", "ecms_s")));
        /* the picked set: 'pmopt pick' + 'pmopt simulate --params' */
        char picked[700], cfg_k[700];
        snprintf(cfg_k, sizeof cfg_k, "%s/ref_sc%zu.ini", g_tmp, k);
        snprintf(picked, sizeof picked, "%s/picked_sc%zu.ini", g_tmp, k);
        snprintf(args, sizeof args, "pick %s/sc_%zu --by sustaining=1000 --out %s", dir, k,
                 picked);
        run_pmopt("", args, &s);
        assert_int_equal(s.rc, 0);
        assert_true(value_of(s.out, "row") == at(&t, i, "", "row"));
        snprintf(args, sizeof args, "simulate %s --params %s%s", cfg_k, picked, set);
        run_pmopt("", args, &s);
        assert_int_equal(s.rc, 0);
        check_account(&t, i, "", s.out);
        assert_true(fabs(at(&t, i, "", "de_store_kJ")) <= 1000.0);
        assert_true(pmo_near(at(&t, i, "", "dsoc_bat"), value_of(s.out, "dsoc_bat"), 0, 2e-9));
        assert_true(pmo_near(at(&t, i, "", "dsoc_sc"), value_of(s.out, "dsoc_sc"), 0, 2e-9));
        assert_true(pmo_near(at(&t, i, "", "soc_bat_range"),
                             value_of(s.out, "soc_bat_max") - value_of(s.out, "soc_bat_min"), 0,
                             2e-6));
        double rows;
        snprintf(path, sizeof path, "%s/trace_sc_%zu.csv", dir, k);
        double sd = trace_sc_std(path, &rows);
        assert_true(rows == 12000.0);
        assert_true(pmo_near(at(&t, i, "", "soc_sc_std"), sd, 0.01, 1e-4));
        sust[i] = at(&t, i, "", "fuel_sustain_kJ");
        icpt[i] = at(&t, i, "", "nonopt_intercept_fuel_kJ");
        e_no[i] = at(&t, i, "nonopt_", "e_total_kJ");
    }
    /* without self-discharge the non-optimal set's E_total and charge-
     * sustaining fuel fall from 4 to 8 strings (they rise with R_2 = 200
     * Ohm: reference_sweep) */
    assert_true(e_no[1] < e_no[0]);
    assert_true(icpt[1] < icpt[0]);
    for (size_t i = 0; i < 2; ++i) {
        assert_true(sust[i] < icpt[i]); /* measured: the picked sets win (see the header) */
    }
    assert_true(sust[1] < sust[0]);
    static char rep[TEST_OUT_CAP];
    snprintf(path, sizeof path, "%s/report.md", dir);
    read_into(path, rep, sizeof rep);
    assert_non_null(strstr(rep, "- --set: `supercap.r2_module_Ohm=1e9` (applied to every size"));
    assert_non_null(strstr(rep, "pick rule per size: `sustaining=1000`"));
    assert_non_null(strstr(rep, "E_total = J_FC - dE_store 4310.3, 4261.2 kJ: **holds**"));
    assert_non_null(strstr(rep, "(paper: less energy at every size), on the fuel at zero "
                                "stored-energy change: **holds**, at 2 of 2"));
    assert_non_null(strstr(rep, "self-discharge is negligible"));
}

/* ---- 2. --n-fc, no gnuplot ---- */

static void n_fc_without_gnuplot(void **state)
{
    (void)state;
    char dir[600], args[2048], path[1400];
    snprintf(dir, sizeof dir, "%s/nfc", g_tmp);
    snprintf(args, sizeof args,
             "sweep configs/reference.ini --sc-parallel 4,2 --n-fc 8,4 --cycle "
             "tests/data/cycle_small_mps.csv --out %s --pop 4 --generations 0 --threads 2 "
             "--pick knee --quiet",
             dir);
    static run_result r;
    run_pmopt("PATH=/nonexistent", args, &r);
    if (r.rc != 0) {
        fail_msg("rc=%d stderr=%s", r.rc, r.err);
    }
    assert_non_null(strstr(r.out, "plots=skipped\n"));
    assert_non_null(strstr(r.err, "pmopt sweep: plots skipped"));
    static table t;
    snprintf(path, sizeof path, "%s/sweep.csv", dir);
    read_table(path, &t, MAX_ROWS);
    assert_int_equal(t.n_rows, 4);
    const size_t want[4][2] = {{2, 4}, {4, 4}, {2, 8}, {4, 8}};
    for (size_t i = 0; i < 4; ++i) {
        assert_true(t.v[i][0] == (double)want[i][0] && t.v[i][1] == (double)want[i][1]);
        char man[1400], text[TEST_OUT_CAP], key[80];
        snprintf(man, sizeof man, "%s/sc_%zu_fc_%zu/manifest.ini", dir, want[i][0], want[i][1]);
        read_into(man, text, sizeof text);
        snprintf(key, sizeof key, "overrides = sc_parallel=%zu,n_fc=%zu\n", want[i][0],
                 want[i][1]);
        assert_non_null(strstr(text, key));
        snprintf(path, sizeof path, "%s/trace_sc_%zu_fc_%zu.csv", dir, want[i][0], want[i][1]);
        assert_true(exists(path));
        snprintf(path, sizeof path, "%s/trace_nonopt_sc_%zu_fc_%zu.csv", dir, want[i][0],
                 want[i][1]);
        assert_true(exists(path));
    }
    /* every script, no picture */
    static const char *const plots[] = {"convergence", "soc_fc", "energy"};
    for (size_t p = 0; p < 3; ++p) {
        snprintf(path, sizeof path, "%s/%s.gp", dir, plots[p]);
        assert_true(exists(path));
        snprintf(path, sizeof path, "%s/%s.png", dir, plots[p]);
        assert_false(exists(path));
        snprintf(path, sizeof path, "%s/%s.svg", dir, plots[p]);
        assert_false(exists(path));
    }
    static char rep[TEST_OUT_CAP];
    snprintf(path, sizeof path, "%s/report.md", dir);
    read_into(path, rep, sizeof rep);
    assert_non_null(strstr(rep, "Plots skipped"));
    assert_non_null(strstr(rep, "scales [dcdc_fc] p_rated_kW"));
}

/* The override text applied to a config: n_fc scales the FC converter. */
static void sizing_overrides(void **state)
{
    (void)state;
    pmopt_config *cfg = malloc(sizeof *cfg);
    assert_non_null(cfg);
    pmo_err err;
    assert_int_equal(pmopt_config_load("configs/reference.ini", cfg, &err), PMO_OK);
    double p_rated_W = cfg->plant.dcdc_fc.p_rated_W;
    assert_int_equal(cfg->plant.fc.n_fc, 4);
    assert_int_equal(overrides_apply(cfg, "sc_parallel=2,n_fc=8", "x", &err), PMO_OK);
    assert_int_equal(cfg->plant.sc.n_parallel, 2);
    assert_int_equal(cfg->plant.fc.n_fc, 8);
    assert_true(pmo_near(cfg->plant.dcdc_fc.p_rated_W, 2.0 * p_rated_W, 1e-15, 0));
    assert_int_equal(overrides_apply(cfg, "none", "x", &err), PMO_OK);
    assert_int_equal(cfg->plant.sc.n_parallel, 2);
    static const char *const bad[] = {"sc_parallel=0", "sc_parallel=", "sc_parallel=x",
                                      "n_fc=1001",     "foo=2",        "sc_parallel=2,",
                                      "sc_parallel",   ",",            "sc_parallel=-1"};
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; ++i) {
        if (overrides_apply(cfg, bad[i], "M:3", &err) != PMO_ERR_PARSE) {
            fail_msg("override '%s' accepted", bad[i]);
        }
        assert_non_null(strstr(err.msg, "M:3: "));
        assert_int_equal(cfg->plant.sc.n_parallel, 2); /* unchanged */
    }
    char buf[OVERRIDES_LEN];
    overrides_format(8, 0, buf, sizeof buf);
    assert_string_equal(buf, "sc_parallel=8");
    overrides_format(8, 5, buf, sizeof buf);
    assert_string_equal(buf, "sc_parallel=8,n_fc=5");
    free(cfg);
}

/* ---- 3. bad input ---- */

static void bad_input_exit_2(void **state)
{
    (void)state;
    char dir[600], args[2048];
    snprintf(dir, sizeof dir, "%s/bad", g_tmp);
    static const char *const cases[] = {
        "--sc-parallel '' --out DIR",
        "--sc-parallel 0 --out DIR",
        "--sc-parallel 1,a --out DIR",
        "--sc-parallel 2,2 --out DIR",
        "--sc-parallel 1,,2 --out DIR",
        "--sc-parallel 1, --out DIR",
        "--sc-parallel 1001 --out DIR",
        "--sc-parallel 1 --n-fc 0 --out DIR",
        "--sc-parallel 1 --out DIR --pick nope",
        "--sc-parallel 1 --out DIR --pop 5",
        "--sc-parallel 1 --out DIR --generations x",
        "--sc-parallel 1 --out DIR --cycle tests/data/no_such_cycle.csv",
        "--sc-parallel 1",
        "--out DIR",
        "--sc-parallel 1 --out DIR --bogus",
        "--sc-parallel 1 --out DIR --set",
        "--sc-parallel 1 --out DIR --set supercap.sc_parallel=2",
        "--sc-parallel 1 --n-fc 2 --out DIR --set fuelcell.n_fc=3",
        "--sc-parallel 1 --out DIR --set supercap.r2_module_Ohm=-1",
        "--sc-parallel 1 --out DIR --set supercap.r2_module_Ohm=1e12",
        "--sc-parallel 1 --out DIR --set nosuch.key=1",
        "--sc-parallel 1 --out DIR --set supercap.no_such_key=1",
        "--sc-parallel 1 --out DIR --set supercap.r2_module_Ohm",
        "--sc-parallel 1 --out DIR --set objective.f1=co2",
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; ++i) {
        char opts[1024];
        const char *at = strstr(cases[i], "DIR");
        if (at != NULL) {
            snprintf(opts, sizeof opts, "%.*s%s%s", (int)(at - cases[i]), cases[i], dir, at + 3);
        } else {
            snprintf(opts, sizeof opts, "%s", cases[i]);
        }
        snprintf(args, sizeof args, "sweep configs/reference.ini %s", opts);
        static run_result r;
        run_pmopt("", args, &r);
        if (r.rc != 2 || count_lines(r.err) != 1 || r.out[0] != '\0') {
            fail_msg("'%s': rc=%d stderr=%s stdout=%s", opts, r.rc, r.err, r.out);
        }
        /* an override that does not load says so first */
        const char *set = strstr(cases[i], "--set ");
        if (set != NULL && strncmp(r.err, "--set: ", 7) != 0) {
            fail_msg("'%s': stderr=%s (expected '--set: ...')", opts, r.err);
        }
        assert_false(exists(dir));
    }
    /* a missing config, and a directory that holds a size already */
    static run_result r;
    snprintf(args, sizeof args, "sweep tests/data/no_such.ini --sc-parallel 1 --out %s", dir);
    run_pmopt("", args, &r);
    assert_int_equal(r.rc, 2);
    assert_int_equal(count_lines(r.err), 1);
    assert_false(exists(dir));
    char sub[700];
    snprintf(sub, sizeof sub, "mkdir -p %s/sc_4", dir);
    assert_int_equal(system(sub), 0);
    snprintf(args, sizeof args, "sweep configs/reference.ini --sc-parallel 2,4 --out %s", dir);
    run_pmopt("", args, &r);
    assert_int_equal(r.rc, 2);
    assert_int_equal(count_lines(r.err), 1);
    assert_non_null(strstr(r.err, "sc_4:0: exists already"));
    char p2[700];
    snprintf(p2, sizeof p2, "%s/sc_2", dir);
    assert_false(exists(p2));
    /* help */
    run_pmopt("", "sweep --help", &r);
    assert_int_equal(r.rc, 0);
    assert_non_null(strstr(r.out, "--sc-parallel"));
}

/* ---- 4. the DP optimum and ECMS per size ---- */

static void benchmarks_per_size(void **state)
{
    (void)state;
    char dir[600], cyc[600], args[2048], path[1400];
    snprintf(cyc, sizeof cyc, "%s/short60.csv", g_tmp);
    FILE *fp = fopen(cyc, "w");
    assert_non_null(fp);
    fputs("time_s,speed_mps\n0,0\n5,0\n15,12\n30,12\n40,0\n60,0\n", fp);
    assert_int_equal(fclose(fp), 0);
    snprintf(dir, sizeof dir, "%s/bench", g_tmp);
    snprintf(args, sizeof args,
             "sweep configs/reference.ini --sc-parallel 2,4 --cycle %s --out %s --pop 4 "
             "--generations 0 --seed 1 --threads 2 --quiet --benchmarks --pick knee",
             cyc, dir);
    static run_result r;
    run_pmopt("", args, &r);
    if (r.rc != 0) {
        fail_msg("rc=%d stderr=%s", r.rc, r.err);
    }
    static table t;
    snprintf(path, sizeof path, "%s/sweep.csv", dir);
    read_table(path, &t, MAX_ROWS);
    expect_header(&t);
    assert_int_equal(t.n_rows, 2);
    for (size_t i = 0; i < 2; ++i) {
        size_t k = i == 0 ? 2 : 4;
        assert_true(at(&t, i, "", "sc_parallel") == (double)k);
        static run_result d, e;
        char out[800];
        snprintf(out, sizeof out, "%s/dp_%zu", g_tmp, k);
        snprintf(args, sizeof args,
                 "dp configs/reference.ini --cycle %s --set supercap.sc_parallel=%zu --out %s",
                 cyc, k, out);
        run_pmopt("", args, &d);
        assert_int_equal(d.rc, 0);
        snprintf(out, sizeof out, "%s/ecms_%zu", g_tmp, k);
        snprintf(args, sizeof args,
                 "ecms configs/reference.ini --cycle %s --set supercap.sc_parallel=%zu --out %s",
                 cyc, k, out);
        run_pmopt("", args, &e);
        assert_int_equal(e.rc, 0);
        /* the same solver on the same problem: the printed digits */
        assert_true(pmo_near(at(&t, i, "", "dp_fuel_kJ"), value_of(d.out, "fuel_kJ"), 1e-9, 1e-5));
        assert_true(
            pmo_near(at(&t, i, "", "dp_fast_fuel_kJ"), value_of(d.out, "fast_fuel_kJ"), 1e-9, 1e-5));
        assert_true(pmo_near(at(&t, i, "", "dp_fast_de_store_kJ"),
                             value_of(d.out, "fast_de_store_kJ"), 1e-9, 1e-5));
        assert_true(pmo_near(at(&t, i, "", "ecms_fuel_kJ"), value_of(e.out, "fuel_kJ"), 1e-9, 1e-5));
        assert_true(pmo_near(at(&t, i, "", "ecms_de_store_kJ"), value_of(e.out, "de_store_kJ"),
                             1e-6, 1e-6));
        assert_true(pmo_near(at(&t, i, "", "ecms_s"), value_of(e.out, "s"), 1e-9, 1e-5));
        /* at dE_store = 0 with the size's own J1711 slope */
        double slope = at(&t, i, "", "sustain_slope");
        double dp0 = at(&t, i, "", "dp_fuel_sustain_kJ");
        assert_true(pmo_near(dp0,
                             value_of(d.out, "fast_fuel_kJ") -
                                 slope * value_of(d.out, "fast_de_store_kJ"),
                             0, 1e-6));
        assert_true(pmo_near(at(&t, i, "", "ecms_fuel_sustain_kJ"),
                             value_of(e.out, "fuel_kJ") - slope * value_of(e.out, "de_store_kJ"),
                             0, 1e-6));
        double icpt = at(&t, i, "", "nonopt_intercept_fuel_kJ");
        assert_true(pmo_near(at(&t, i, "", "nonopt_above_dp_pct"), 100.0 * (icpt / dp0 - 1.0),
                             0, 1e-6));
        assert_true(icpt > dp0); /* the rule-based set does not beat the optimum */
        /* the picked set against the DP from its own initial SoCs */
        double pick = at(&t, i, "", "fuel_sustain_kJ");
        assert_false(isnan(pick));
        char text[TEST_OUT_CAP];
        snprintf(path, sizeof path, "%s/sc_%zu/picked.ini", dir, k);
        read_into(path, text, sizeof text);
        const char *b = strstr(text, "\nsoc_bat_init = ");
        const char *c = strstr(text, "\nsoc_sc_init = ");
        assert_non_null(b);
        assert_non_null(c);
        double soc_b = strtod(b + strlen("\nsoc_bat_init = "), NULL);
        double soc_c = strtod(c + strlen("\nsoc_sc_init = "), NULL);
        snprintf(out, sizeof out, "%s/dp_pick_%zu", g_tmp, k);
        snprintf(args, sizeof args,
                 "dp configs/reference.ini --cycle %s --set supercap.sc_parallel=%zu "
                 "--soc-bat-init %.17g --soc-sc-init %.17g --objective h2 --out %s",
                 cyc, k, soc_b, soc_c, out);
        run_pmopt("", args, &d);
        assert_int_equal(d.rc, 0);
        assert_true(
            pmo_near(at(&t, i, "", "dp_pick_fuel_kJ"), value_of(d.out, "fuel_kJ"), 1e-9, 1e-5));
        assert_true(pmo_near(at(&t, i, "", "dp_pick_fast_fuel_kJ"),
                             value_of(d.out, "fast_fuel_kJ"), 1e-9, 1e-5));
        double dpp0 = value_of(d.out, "fast_fuel_kJ") -
                      slope * value_of(d.out, "fast_de_store_kJ");
        assert_true(pmo_near(at(&t, i, "", "dp_pick_fuel_sustain_kJ"), dpp0, 1e-9, 1e-5));
        assert_true(pmo_near(at(&t, i, "", "pick_above_dp_pct"), 100.0 * (pick / dpp0 - 1.0),
                             1e-9, 1e-5));
    }
    static char rep[TEST_OUT_CAP];
    snprintf(path, sizeof path, "%s/report.md", dir);
    read_into(path, rep, sizeof rep);
    assert_non_null(strstr(rep, "## What each size allows at best"));
    assert_non_null(strstr(rep, "| `sc_4` |"));
}

static int setup(void **state)
{
    (void)state;
    return scratch_dir_create(g_tmp, sizeof g_tmp, "test_sweep");
}

static int teardown(void **state)
{
    (void)state;
    return scratch_dir_remove(g_tmp);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(sizing_overrides),
        cmocka_unit_test(bad_input_exit_2),
        cmocka_unit_test(n_fc_without_gnuplot),
        cmocka_unit_test(benchmarks_per_size),
        cmocka_unit_test(reference_sweep),
        cmocka_unit_test(picked_sweep_without_self_discharge),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
