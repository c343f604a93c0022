/*
 * sweep_files.c -- the tables and plots of a sizing sweep (sweep_report.h):
 * sweep.csv, sweep_nonopt.csv, sweep_charge_balance.csv and the gnuplot
 * scripts of figs 21, 23 and 25 with their PNG and SVG.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "plot.h"
#include "pmo_io.h"
#include "pmo_util.h"
#include "sweep_report.h"
#include "units.h"

/* ---- sweep.csv ---- */

static void put_num(FILE *fp, double v)
{
    if (isnan(v)) {
        fputs(",nan", fp);
    } else {
        fprintf(fp, ",%.9g", v);
    }
}

/* The header of an account block: ",PREFIXfuel_kJ,PREFIXh2_g,...". */
static void put_energy_names(FILE *fp, const char *prefix)
{
    for (size_t k = 0; k < STUDY_E_N; ++k) {
        fprintf(fp, ",%s%s", prefix, study_energy_name((study_energy_item)k));
    }
}

static void put_energy(FILE *fp, const double v[STUDY_E_N], bool ok)
{
    for (size_t k = 0; k < STUDY_E_N; ++k) {
        put_num(fp, ok ? v[k] : NAN);
    }
}

/* The non-optimal set's fuel fit of size z (NaN fields without one). */
static cb_fit fuel_fit_of(const sweep_size *z)
{
    cb_fit nan_fit = {NAN, NAN, NAN};
    return z->cb_ok ? z->cb.fit[CB_FUEL_KJ] : nan_fit;
}

double sweep_bl_fuel_sustain_kJ(const sweep_size *z, const bl_run_result *r)
{
    cb_fit fit = fuel_fit_of(z);
    return (r->fuel_J - fit.slope * r->de_store_J) / PMO_J_PER_KJ;
}

double sweep_ecms_fuel_sustain_kJ(const sweep_size *z)
{
    return z->have_ecms && z->ecms_converged ? sweep_bl_fuel_sustain_kJ(z, &z->ecms) : NAN;
}

double sweep_above_dp_pct(const sweep_size *z, double fuel_kJ, bool from_pick)
{
    if (from_pick ? !z->have_dp_pick : !z->have_dp) {
        return NAN;
    }
    double dp_kJ = sweep_bl_fuel_sustain_kJ(z, from_pick ? &z->dp_pick : &z->dp_fast);
    return 100.0 * (fuel_kJ / dp_kJ - 1.0);
}


pmo_status sweep_csv_write(const sweep_result *sc, pmo_err *err)
{
    char path[SWEEP_PATH_LEN + 64];
    snprintf(path, sizeof path, "%s/sweep.csv", sc->out_dir);
    pmo_atomic_file f;
    pmo_status st = pmo_atomic_open(&f, path, err);
    if (st != PMO_OK) {
        return st;
    }
    fprintf(f.fp, "sc_parallel,n_fc,row");
    put_energy_names(f.fp, "");
    fprintf(f.fp, ",dsoc_bat,dsoc_sc,soc_sc_std,soc_bat_range");
    put_energy_names(f.fp, "nonopt_");
    fprintf(f.fp, ",nonopt_dsoc_bat,nonopt_dsoc_sc,nonopt_soc_sc_std,nonopt_soc_bat_range,"
                  "nonopt_intercept_fuel_kJ,sustain_slope,sustain_r2,front_size,hv_final,"
                  "evaluations,wall_s,dp_fuel_kJ,dp_fast_fuel_kJ,dp_fast_de_store_kJ,"
                  "dp_fuel_sustain_kJ,ecms_fuel_kJ,ecms_de_store_kJ,ecms_fuel_sustain_kJ,"
                  "ecms_s,pick_above_dp_pct,nonopt_above_dp_pct,dp_pick_fuel_kJ,"
                  "dp_pick_fast_fuel_kJ,dp_pick_fast_de_store_kJ,dp_pick_fuel_sustain_kJ\n");
    for (size_t i = 0; i < sc->n_sizes; ++i) {
        const sweep_size *z = &sc->sizes[i];
        bool ok = z->picked;
        fprintf(f.fp, "%zu,%zu", z->sc, z->fc);
        put_num(f.fp, ok ? (double)z->pick_row : NAN);
        put_energy(f.fp, z->e_opt, ok);
        put_num(f.fp, ok ? z->opt.res.dsoc_bat : NAN);
        put_num(f.fp, ok ? z->opt.res.dsoc_sc : NAN);
        put_num(f.fp, ok ? z->opt.soc_sc_std : NAN);
        put_num(f.fp, ok ? z->opt.soc_bat_range : NAN);
        put_energy(f.fp, z->e_nonopt, true);
        put_num(f.fp, z->nonopt.res.dsoc_bat);
        put_num(f.fp, z->nonopt.res.dsoc_sc);
        put_num(f.fp, z->nonopt.soc_sc_std);
        put_num(f.fp, z->nonopt.soc_bat_range);
        cb_fit fit = fuel_fit_of(z);
        put_num(f.fp, fit.intercept);
        put_num(f.fp, fit.slope);
        put_num(f.fp, fit.r2);
        fprintf(f.fp, ",%zu", z->front_size);
        put_num(f.fp, z->hv);
        fprintf(f.fp, ",%zu,%.3f", z->evaluations, z->wall_s);
        put_num(f.fp, z->have_dp ? z->dp_fuel_kJ : NAN);
        put_num(f.fp, z->have_dp ? z->dp_fast.fuel_J / PMO_J_PER_KJ : NAN);
        put_num(f.fp, z->have_dp ? z->dp_fast.de_store_J / PMO_J_PER_KJ : NAN);
        put_num(f.fp, z->have_dp ? sweep_bl_fuel_sustain_kJ(z, &z->dp_fast) : NAN);
        put_num(f.fp, z->have_ecms ? z->ecms.fuel_J / PMO_J_PER_KJ : NAN);
        put_num(f.fp, z->have_ecms ? z->ecms.de_store_J / PMO_J_PER_KJ : NAN);
        put_num(f.fp, sweep_ecms_fuel_sustain_kJ(z));
        put_num(f.fp, z->have_ecms ? z->ecms_s : NAN);
        put_num(f.fp, ok ? sweep_above_dp_pct(z, z->e_opt[STUDY_E_FUEL_SUSTAIN_KJ], true) : NAN);
        put_num(f.fp, sweep_above_dp_pct(z, fit.intercept, false));
        bool dpp = ok && z->have_dp_pick;
        put_num(f.fp, dpp ? z->dp_pick_fuel_kJ : NAN);
        put_num(f.fp, dpp ? z->dp_pick.fuel_J / PMO_J_PER_KJ : NAN);
        put_num(f.fp, dpp ? z->dp_pick.de_store_J / PMO_J_PER_KJ : NAN);
        put_num(f.fp, dpp ? sweep_bl_fuel_sustain_kJ(z, &z->dp_pick) : NAN);
        fputc('\n', f.fp);
    }
    return pmo_atomic_commit(&f, err);
}

pmo_status sweep_nonopt_csv_write(const sweep_result *sc, pmo_err *err)
{
    char path[SWEEP_PATH_LEN + 64];
    snprintf(path, sizeof path, "%s/sweep_nonopt.csv", sc->out_dir);
    pmo_atomic_file f;
    pmo_status st = pmo_atomic_open(&f, path, err);
    if (st != PMO_OK) {
        return st;
    }
    fprintf(f.fp, "sc_parallel,n_fc");
    put_energy_names(f.fp, "");
    fprintf(f.fp, ",e_loss_sc_series_kJ,e_loss_sc_leak_kJ,dsoc_bat,dsoc_sc,soc_sc_std,"
                  "soc_bat_range,soc_sc_min,intercept_fuel_kJ,slope,r2,points\n");
    for (size_t i = 0; i < sc->n_sizes; ++i) {
        const sweep_size *z = &sc->sizes[i];
        const sim_result *r = &z->nonopt.res;
        fprintf(f.fp, "%zu,%zu", z->sc, z->fc);
        put_energy(f.fp, z->e_nonopt, true);
        put_num(f.fp, r->e_loss_sc_series_J / PMO_J_PER_KJ);
        put_num(f.fp, r->e_loss_sc_leak_J / PMO_J_PER_KJ);
        put_num(f.fp, r->dsoc_bat);
        put_num(f.fp, r->dsoc_sc);
        put_num(f.fp, z->nonopt.soc_sc_std);
        put_num(f.fp, z->nonopt.soc_bat_range);
        put_num(f.fp, r->soc_sc_min);
        cb_fit fit = fuel_fit_of(z);
        put_num(f.fp, fit.intercept);
        put_num(f.fp, fit.slope);
        put_num(f.fp, fit.r2);
        fprintf(f.fp, ",%zu\n", z->cb_ok ? z->cb.n : 0);
    }
    if ((st = pmo_atomic_commit(&f, err)) != PMO_OK) {
        return st;
    }
    snprintf(path, sizeof path, "%s/sweep_charge_balance.csv", sc->out_dir);
    if ((st = pmo_atomic_open(&f, path, err)) != PMO_OK) {
        return st;
    }
    fprintf(f.fp, "sc_parallel,n_fc,soc_bat_init,soc_sc_init,de_store_kJ,fuel_kJ,h2_g,"
                  "j_fc_kJ\n");
    for (size_t i = 0; i < sc->n_sizes; ++i) {
        const sweep_size *z = &sc->sizes[i];
        for (size_t p = 0; z->cb_ok && p < z->cb.n; ++p) {
            const cb_point *pt = &z->cb.pts[p];
            fprintf(f.fp, "%zu,%zu,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n", z->sc, z->fc,
                    pt->soc_bat_init, pt->soc_sc_init, pt->de_store_kJ, pt->y[CB_FUEL_KJ],
                    pt->y[CB_H2_G], pt->y[CB_J_FC_KJ]);
        }
    }
    return pmo_atomic_commit(&f, err);
}

/* ---- plots ---- */

/* Whether size z has bar j of fig 25's panel p: the non-optimal set's
 * always, the picked set's with a pick, the DP's and ECMS's when they ran. */
static bool energy_bar_of(const sweep_size *z, size_t p, size_t j)
{
    if (p == 0) {
        return j % 2 == 0 || z->picked;
    }
    switch (j) {
    case 0: return true;
    case 1: return z->picked;
    case 2: return z->have_dp;
    default: return z->have_ecms;
    }
}

void sweep_plots(sweep_result *sc, pmo_err *note)
{
    char *body = malloc(SWEEP_SCRIPT_LEN);
    if (body == NULL) {
        return;
    }
    size_t len = 0;
    /* fig 21: the convergence of both objectives (and the hypervolume) */
    static const char *const conv_panels[3][2] = {
        {"best %s [f1]", "best_%s"}, {"best f2_penalty", "best_f2_penalty"},
        {"hypervolume", "hypervolume"}};
    pmo_appendf(body, SWEEP_SCRIPT_LEN, &len,
                  "set datafile columnheaders\nset grid\nset key outside right\n"
                  "set multiplot layout 3,1 title 'Objective convergence per supercap size "
                  "(paper fig 21)'\n");
    for (size_t p = 0; p < 3; ++p) {
        char ylabel[96], col[96];
        snprintf(ylabel, sizeof ylabel, conv_panels[p][0], sc->f1);
        snprintf(col, sizeof col, conv_panels[p][1], sc->f1);
        pmo_appendf(body, SWEEP_SCRIPT_LEN, &len, "set ylabel '%s' noenhanced\n%s", ylabel,
                      p == 2 ? "set xlabel 'generation'\n" : "unset xlabel\n");
        for (size_t i = 0; i < sc->n_sizes; ++i) {
            pmo_appendf(body, SWEEP_SCRIPT_LEN, &len,
                          "%s '%s/convergence.csv' using 'generation':'%s' with linespoints "
                          "lw 2 title '%s'%s",
                          i == 0 ? "plot" : "    ", sc->sizes[i].name, col, sc->sizes[i].label,
                          i + 1 < sc->n_sizes ? ", \\\n" : "\n");
        }
    }
    pmo_appendf(body, SWEEP_SCRIPT_LEN, &len, "unset multiplot\n");
    bool a = pmopt_gnuplot_png_svg(sc->out_dir, "convergence", 1000, 1000, body, note);

    /* fig 23: SoCs and fuel-cell power of every picked set (solid) and of
     * the non-optimal set (dashed), one colour per size */
    static const char *const trace_panels[3][2] = {
        {"SoC_b [-]", "soc_bat"}, {"SoC_{sc} [-]", "soc_sc"}, {"P_{FC} [kW]", "p_fc_kW"}};
    len = 0;
    pmo_appendf(body, SWEEP_SCRIPT_LEN, &len,
                  "set datafile columnheaders\nset grid\nset key outside right\n"
                  "set multiplot layout 3,1 title 'Picked (solid) and non-optimal (dashed) "
                  "sets at every supercap size (paper fig 23)'\n");
    for (size_t p = 0; p < 3; ++p) {
        pmo_appendf(body, SWEEP_SCRIPT_LEN, &len, "set ylabel '%s'\n%s", trace_panels[p][0],
                      p == 2 ? "set xlabel 'time [s]'\n" : "unset xlabel\n");
        size_t k = 0;
        for (size_t i = 0; i < sc->n_sizes; ++i) {
            const sweep_size *z = &sc->sizes[i];
            for (int no = 0; no < 2; ++no) {
                if (!no && !z->picked) {
                    continue;
                }
                pmo_appendf(body, SWEEP_SCRIPT_LEN, &len,
                            "%s 'trace_%s%s.csv' using 't_s':'%s' with lines lc %zu lw %s dt %d "
                            "title '%s%s'",
                            k == 0 ? "plot" : ", \\\n    ", no ? "nonopt_" : "", z->name,
                            trace_panels[p][1], i + 1, no ? "1" : "1.5", no ? 2 : 1, z->label,
                            no ? ", non-optimal" : "");
                ++k;
            }
        }
        pmo_appendf(body, SWEEP_SCRIPT_LEN, &len, "\n");
    }
    pmo_appendf(body, SWEEP_SCRIPT_LEN, &len, "unset multiplot\n");
    bool b = pmopt_gnuplot_png_svg(sc->out_dir, "soc_fc", 1100, 1000, body, note);

    /* fig 25 on the honest account: (a) the energy the sources gave, with
     * the paper's terminal measure beside it; (b) the fuel at zero
     * stored-energy change */
    static const struct {
        const char *ylabel;
        size_t n;
        const char *col[4];
        const char *title[4];
    } panels[2] = {
        {"energy [kJ]",
         4,
         {"nonopt_e_total_kJ", "e_total_kJ", "nonopt_e_terminal_kJ", "e_terminal_kJ"},
         {"non-optimal: E_{total} = J_{FC} - dE_{store}", "picked: E_{total}",
          "non-optimal: fig 25 terminal measure", "picked: fig 25 terminal measure"}},
        {"fuel at dE_{store} = 0 [kJ]",
         4,
         {"nonopt_intercept_fuel_kJ", "fuel_sustain_kJ", "dp_fuel_sustain_kJ",
          "ecms_fuel_sustain_kJ"},
         {"non-optimal (J1711 intercept)", "picked (charge-corrected)", "DP optimum",
          "ECMS"}}};
    size_t n_has[2][4] = {{0}};
    for (size_t i = 0; i < sc->n_sizes; ++i) {
        for (size_t p = 0; p < 2; ++p) {
            for (size_t j = 0; j < 4; ++j) {
                n_has[p][j] += energy_bar_of(&sc->sizes[i], p, j);
            }
        }
    }
    len = 0;
    pmo_appendf(body, SWEEP_SCRIPT_LEN, &len,
                  "set datafile columnheaders\nset grid ytics\nset key outside right\n"
                  "set style data histograms\nset style histogram clustered gap 1\n"
                  "set style fill solid 0.7 border -1\nset boxwidth 0.9\n"
                  "set multiplot layout 2,1 title 'Energy per supercap size (paper fig 25), "
                  "rule %s'\n",
                  sc->pick.text);
    for (size_t p = 0; p < 2; ++p) {
        double lo = INFINITY, hi = -INFINITY;
        for (size_t i = 0; i < sc->n_sizes; ++i) {
            const sweep_size *z = &sc->sizes[i];
            cb_fit fit = fuel_fit_of(z);
            double v[4] = {z->e_nonopt[STUDY_E_E_TOTAL_KJ], z->e_opt[STUDY_E_E_TOTAL_KJ],
                           z->e_nonopt[STUDY_E_E_TERMINAL_KJ], z->e_opt[STUDY_E_E_TERMINAL_KJ]};
            if (p == 1) {
                v[0] = fit.intercept;
                v[1] = z->e_opt[STUDY_E_FUEL_SUSTAIN_KJ];
            }
            if (p == 1) {
                v[2] = z->have_dp ? sweep_bl_fuel_sustain_kJ(z, &z->dp_fast) : NAN;
                v[3] = sweep_ecms_fuel_sustain_kJ(z);
            }
            for (size_t j = 0; j < panels[p].n; ++j) {
                if (energy_bar_of(z, p, j) && isfinite(v[j])) {
                    lo = fmin(lo, v[j]);
                    hi = fmax(hi, v[j]);
                }
            }
        }
        pmo_appendf(body, SWEEP_SCRIPT_LEN, &len, "set ylabel '%s'\n%s", panels[p].ylabel,
                    p == 1 ? (sc->fc_given ? "set xlabel 'supercap strings / fuel-cell "
                                             "modules'\n"
                                           : "set xlabel 'supercap strings in parallel'\n")
                           : "unset xlabel\n");
        if (isfinite(lo)) {
            double pad = fmax(0.05 * (hi - lo), 0.01 * fabs(hi));
            pmo_appendf(body, SWEEP_SCRIPT_LEN, &len, "set yrange [%.6g:%.6g]\n",
                        lo - 2.0 * pad, hi + pad);
        } else {
            pmo_appendf(body, SWEEP_SCRIPT_LEN, &len, "set autoscale y\n");
        }
        for (size_t j = 0; j < panels[p].n; ++j) {
            if (n_has[p][j] == 0) {
                continue; /* an all-nan histogram column is an error to gnuplot */
            }
            if (j == 0) {
                pmo_appendf(body, SWEEP_SCRIPT_LEN, &len, "plot 'sweep.csv' using '%s':xtic(%s)",
                            panels[p].col[j],
                            sc->fc_given ? "stringcolumn(1).'/'.stringcolumn(2)" : "1");
            } else {
                pmo_appendf(body, SWEEP_SCRIPT_LEN, &len, ", \\\n     '' using '%s'",
                            panels[p].col[j]);
            }
            pmo_appendf(body, SWEEP_SCRIPT_LEN, &len, " title '%s'", panels[p].title[j]);
        }
        pmo_appendf(body, SWEEP_SCRIPT_LEN, &len, "\n");
    }
    pmo_appendf(body, SWEEP_SCRIPT_LEN, &len, "unset multiplot\n");
    bool c = pmopt_gnuplot_png_svg(sc->out_dir, "energy", 1100, 900, body, note);
    sc->plots = a && b && c;
    free(body);
}
