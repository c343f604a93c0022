/*
 * optimize_report.c -- RUN/report.md and the two plots of a campaign
 * (optimize_report.h): what was run, the knee and the extremes in both
 * fidelities, the findings; the front (paper fig 22) and the convergence
 * (fig 21) as PNG and SVG with their gnuplot scripts.
 */
#include <inttypes.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "optimize_report.h"
#include "pick.h"
#include "battery.h"
#include "pm_meta.h"
#include "plot.h"
#include "pmo_io.h"
#include "pmo_version.h"
#include "rundir.h"
#include "units.h"

/* ---- plots ---- */

/* Each plot's script draws it twice, as PNG and as SVG: the plot body is
 * written once per terminal. */
bool optimize_plots(const char *dir, const campaign *c, pmo_err *note)
{
    static const char *const terminals[2][2] = {{"pngcairo", "png"}, {"svg", "svg"}};
    char body[2400], script[5200];
    size_t used = 0;
    const char *f1n = campaign_obj_name(c, 0), *f2n = campaign_obj_name(c, 1);
    const char *f1s = front_extra_name(c, FX_F1_SUSTAIN);
    snprintf(body, sizeof body,
             "set datafile separator ','\nset datafile columnheaders\nset grid\n"
             "set title 'Pareto front (fast fidelity; dynamic re-simulation where done)'\n"
             "set xlabel '%s, and at zero stored-energy change (SAE J1711)' noenhanced\n"
             "set ylabel '%s' noenhanced\n"
             "plot 'front.csv' using '%s':'%s' with points pt 7 title 'search', "
             "'' using 'dyn_%s':'dyn_%s' with points pt 6 ps 2 title 'dynamic', "
             "'' using '%s':'%s' with points pt 2 title 'charge-corrected'\n",
             f1n, f2n, f1n, f2n, f1n, f2n, f1s, f2n);
    for (size_t t = 0; t < 2; ++t) {
        used += (size_t)snprintf(script + used, sizeof script - used,
                                 "set terminal %s size 900,650\nset output 'front.%s'\n%s",
                                 terminals[t][0], terminals[t][1], body);
    }
    bool made = pmopt_gnuplot(dir, "front", script, note);
    snprintf(body, sizeof body,
             "set datafile separator ','\nset datafile columnheaders\nset grid\n"
             "set multiplot layout 3,1\nset ylabel 'best %s' noenhanced\nunset xlabel\n"
             "plot 'convergence.csv' using 'generation':'best_%s' with linespoints notitle\n"
             "set ylabel 'best %s' noenhanced\n"
             "plot 'convergence.csv' using 'generation':'best_%s' with linespoints "
             "notitle\n"
             "set ylabel 'hypervolume'\nset xlabel 'generation'\n"
             "plot 'convergence.csv' using 'generation':'hypervolume' with linespoints notitle\n"
             "unset multiplot\n",
             f1n, f1n, f2n, f2n);
    used = 0;
    for (size_t t = 0; t < 2; ++t) {
        used += (size_t)snprintf(script + used, sizeof script - used,
                                 "set terminal %s size 900,900\nset output 'convergence.%s'\n%s",
                                 terminals[t][0], terminals[t][1], body);
    }
    return pmopt_gnuplot(dir, "convergence", script, note) && made;
}

/* ---- report.md ---- */

/* The modes a run visits, with their share of the samples. */
static void report_modes(FILE *fp, const char *what, const size_t *mode_samples)
{
    size_t n = 0;
    for (size_t m = 0; m < PM_N_MODES; ++m) {
        n += mode_samples[m];
    }
    fprintf(fp, "- %s:", what);
    size_t unvisited = 0;
    for (size_t m = 0; m < PM_N_MODES; ++m) {
        if (mode_samples[m] == 0) {
            ++unvisited;
            continue;
        }
        const pm_mode_info *mi = pm_mode_describe((pm_mode)(m + 1));
        fprintf(fp, " %s %.1f %%,", mi != NULL ? mi->name : "?",
                n > 0 ? 100.0 * (double)mode_samples[m] / (double)n : 0.0);
    }
    fprintf(fp, " %zu of %d modes never entered\n", unvisited, PM_N_MODES);
}

static const char *unit_of(const campaign *c)
{
    return c->f1 == CAMPAIGN_F1_H2 ? "g" : "kJ";
}

/* One row of the answer's table.  The row is compared with the DP like with
 * like: its value with every storage balanced when it keeps both within the
 * tolerance, else at zero total change, else (ECMS, the DP) as it is. */
static void answer_row(FILE *fp, const campaign *c, const char *what, double f1, double de_kJ,
                       double de_bat_kJ, double de_sc_kJ, double corr, double corr_each,
                       double dp)
{
    double tol = c->sustain_tol_kJ;
    bool balanced = fabs(de_bat_kJ) <= tol && fabs(de_sc_kJ) <= tol;
    double v = isfinite(corr_each) && balanced ? corr_each : isfinite(corr) ? corr : f1;
    /* grams of hydrogen: the fuel's energy over its heating value (120 kJ/g) */
    double h2_g = c->f1 == CAMPAIGN_F1_FUEL ? f1 / (PMO_H2_LHV_JPKG / 1e6)
                  : c->f1 == CAMPAIGN_F1_H2 ? f1
                                            : NAN;
    const double cells[7] = {f1, h2_g, de_kJ, de_bat_kJ, de_sc_kJ, corr, corr_each};
    fprintf(fp, "| %s |", what);
    for (size_t k = 0; k < 7; ++k) {
        if (isfinite(cells[k])) {
            fprintf(fp, k == 1 ? " %.5g |" : " %.6g |", cells[k]);
        } else {
            fprintf(fp, " — |");
        }
    }
    if (isfinite(dp) && isfinite(v)) {
        fprintf(fp, " %+.2f %% |\n", 100.0 * (v - dp) / dp);
    } else {
        fprintf(fp, " — |\n");
    }
}

/* The charge-corrected answer: the non-optimal set against the picked one. */
static void report_answer(FILE *fp, const campaign *c, const run_manifest *ri,
                          const optimize_front *fr, const optimize_refs *refs)
{
    const char *u = unit_of(c);
    const char *f1n = campaign_obj_name(c, 0);
    const cb_fit *fit = &refs->cb.fit[refs->f1_quantity];
    const cb_fit_each *fe = &refs->cb.fit_each[refs->f1_quantity];
    const bool each = refs->cb.have_each;
    if (refs->cb.n == 0) {
        fprintf(fp, "## The answer: %s at the same stored energy\n\nThere is no charge balance of "
                    "the non-optimal set (%s): no value of this run is charge-corrected, and "
                    "there is no fair comparison with the non-optimal set.\n\n",
                f1n, refs->cb_note);
        return;
    }
    fprintf(fp,
            "## The answer: %s at the same stored energy\n\n"
            "Every f1 below is also given at zero stored-energy change (SAE J1711 style): "
            "the non-optimal set was run from %zu initial SoCs and its %s regressed on the "
            "change of the storages' energy dE_store: slope %.6g %s per kJ, intercept %.6g %s, "
            "R^2 %.4f (column `%s`: f1 - slope x dE_store).",
            f1n, refs->cb.n, cb_quantity_name(refs->f1_quantity), fit->slope, u, fit->intercept,
            u, fit->r2, front_extra_name(c, FX_F1_SUSTAIN));
    if (each) {
        fprintf(fp,
                " The fuel does not price the two storages alike, so the same runs are also "
                "regressed on both parts: %.6g %s per kJ of the battery's change, %.6g per kJ of "
                "the supercap's, intercept %.6g %s with every storage back where it started, "
                "R^2 %.4f (column `%s`).",
                fe->slope_bat, u, fe->slope_sc, fe->intercept, u, fe->r2,
                front_extra_name(c, FX_F1_SUSTAIN_EACH));
    }
    const double dp = refs->have_dp ? campaign_bl_f1(c, &refs->dp_fast) : NAN;
    fprintf(fp, "\n\n| set | %s | H2 [g] | dE_store [kJ] | dE_bat [kJ] | dE_sc [kJ] | at dE_store "
                "= 0 | every storage at 0 | above the DP |\n|---|---|---|---|---|---|---|---|---|\n",
            f1n);
    answer_row(fp, c, "non-optimal (its own initial SoCs; corrected: the intercepts)",
               ri->nonopt_f1, ri->nonopt_de_store_kJ, c->nonopt.de_bat_J / 1e3,
               c->nonopt.de_sc_J / 1e3, fit->intercept, each ? fe->intercept : NAN, dp);
    const front_row *rows = fr->rows;
    if (fr->sustain != SIZE_MAX) {
        const front_row *r = &rows[fr->sustain];
        char what[160];
        snprintf(what, sizeof what,
                 "charge-sustaining pick (row %zu, least f1 with abs(dE_store) <= %.4g kJ)",
                 fr->sustain, c->sustain_tol_kJ);
        answer_row(fp, c, what, r->f[0], r->extra[FX_DE_STORE_KJ], r->extra[FX_DE_BAT_KJ],
                   r->extra[FX_DE_SC_KJ], r->extra[FX_F1_SUSTAIN], r->extra[FX_F1_SUSTAIN_EACH],
                   dp);
    }
    const bl_run_result *bl[2] = {refs->have_ecms ? &refs->ecms : NULL,
                                  refs->have_dp ? &refs->dp_fast : NULL};
    for (size_t k = 0; k < 2; ++k) {
        if (bl[k] == NULL) {
            continue;
        }
        /* the battery's part from its SoCs; the supercap's is the rest */
        const bat_params *bp = &c->cfg->plant.bat;
        double de_bat_kJ = (bat_stored_energy_J(bp, bl[k]->soc_bat_end) -
                            bat_stored_energy_J(bp, c->cfg->sim.soc_bat_init_frac)) /
                           1e3;
        char what[160];
        if (k == 0) {
            snprintf(what, sizeof what, "ECMS, equivalence factor %.4g shot to dE_store = 0%s",
                     refs->ecms_s, refs->ecms_converged ? "" : " (not converged)");
        } else {
            snprintf(what, sizeof what, "DP optimum, charge-sustaining: its policy on the fast "
                                        "plant (its own model: %.6g)",
                     refs->dp_model_f1);
        }
        answer_row(fp, c, what, campaign_bl_f1(c, bl[k]), bl[k]->de_store_J / 1e3, de_bat_kJ,
                   bl[k]->de_store_J / 1e3 - de_bat_kJ, NAN, NAN, dp);
    }
    fprintf(fp, "\n");
    if (fr->sustain != SIZE_MAX) {
        const front_row *r = &rows[fr->sustain];
        /* like with like: a pick that keeps every storage within the
         * tolerance against the non-optimal set with every storage
         * balanced; one that moves energy between them against the total */
        bool balanced = fabs(r->extra[FX_DE_BAT_KJ]) <= c->sustain_tol_kJ &&
                        fabs(r->extra[FX_DE_SC_KJ]) <= c->sustain_tol_kJ;
        bool use_each = each && balanced;
        double ref = use_each ? fe->intercept : fit->intercept;
        double v = use_each ? r->extra[FX_F1_SUSTAIN_EACH] : r->extra[FX_F1_SUSTAIN];
        double d = 100.0 * (v - ref) / ref;
        fprintf(fp,
                "The charge-sustaining pick %s; compared %s, it needs %.4g %s %s than the "
                "non-optimal set (%+.2f %%)%s.\n\n",
                balanced ? "keeps every storage within the tolerance"
                         : "sustains the total while energy moves between the storages",
                use_each ? "with every storage balanced" : "at the same total stored energy",
                fabs(v - ref), u, v <= ref ? "less" : "more", d,
                v <= ref ? "" : ": this campaign did not beat the hand-set controller; give it "
                                "more generations, formulation = sustaining or fix_unvisited");
        if (!balanced) {
            fprintf(fp, "It moves %.4g kJ from one storage to the other (battery %+.4g kJ, "
                        "supercap %+.4g kJ): the next cycle would start elsewhere. "
                        "`[objective] sustain = each` holds every storage to the tolerance.\n\n",
                    fmin(fabs(r->extra[FX_DE_BAT_KJ]), fabs(r->extra[FX_DE_SC_KJ])),
                    r->extra[FX_DE_BAT_KJ], r->extra[FX_DE_SC_KJ]);
        }
    } else {
        fprintf(fp, "No front row is charge-sustaining within %.4g kJ: there is no fair comparison "
                    "with the non-optimal set. Use formulation = sustaining, or a larger budget.\n\n",
                c->sustain_tol_kJ);
    }
    if (refs->have_dp) {
        fprintf(fp, "Against the best possible, the DP optimum's policy on the same plant (from "
                    "[sim]'s initial SoCs, %.6g %s): the non-optimal set is %+.2f %% above it "
                    "(total) / %+.2f %% (every storage)",
                dp, u, 100.0 * (fit->intercept - dp) / dp,
                each ? 100.0 * (fe->intercept - dp) / dp : NAN);
        if (fr->sustain != SIZE_MAX) {
            const front_row *r = &rows[fr->sustain];
            fprintf(fp, ", the charge-sustaining pick %+.2f %% (its own, at %+.4g kJ)",
                    100.0 * (r->f[0] - dp) / dp, r->extra[FX_DE_STORE_KJ]);
        }
        if (refs->have_ecms) {
            double ec = campaign_bl_f1(c, &refs->ecms);
            fprintf(fp, ", ECMS %+.2f %%", 100.0 * (ec - dp) / dp);
        }
        fprintf(fp, ".\n\n");
    }
    if (fr->n_rows > 1) {
        double lo = INFINITY, hi = -INFINITY, slo = INFINITY, shi = -INFINITY;
        size_t kind = each ? FX_F1_SUSTAIN_EACH : FX_F1_SUSTAIN;
        for (size_t k = 0; k < fr->n_rows; ++k) {
            lo = fmin(lo, rows[k].f[0]);
            hi = fmax(hi, rows[k].f[0]);
            if (isfinite(rows[k].extra[kind])) {
                slo = fmin(slo, rows[k].extra[kind]);
                shi = fmax(shi, rows[k].extra[kind]);
            }
        }
        fprintf(fp, "Along the front %s runs from %.6g to %.6g %s (%.1f %% of its least value); "
                    "charge-corrected (`%s`) it runs from %.6g to %.6g %s (%.2f %%)%s.\n\n",
                f1n, lo, hi, u, 100.0 * (hi - lo) / fabs(lo), front_extra_name(c, kind), slo,
                shi, u, 100.0 * (shi - slo) / fabs(slo),
                !c->sustaining && (shi - slo) < 0.25 * (hi - lo)
                    ? ": most of the front's spread is stored energy spent, not fuel saved"
                    : "");
    }
    if (isfinite(fr->straight_r2) && fr->straight_r2 > PMOPT_PICK_STRAIGHT_R2) {
        fprintf(fp, "The front is close to a straight line (R^2 %.4f of a linear fit of f2 on "
                    "f1, above %.2f): its knee is ill-defined, every point trades f1 for f2 at "
                    "the same rate. The knee is listed below, not recommended.\n\n",
                fr->straight_r2, PMOPT_PICK_STRAIGHT_R2);
    }
}

pmo_status optimize_report_write(const char *dir, const campaign *c, const run_manifest *ri,
                                 const optimize_front *fr, const optimize_refs *refs,
                                 const conv_log *log, bool plots, pmo_err *err)
{
    const front_row *rows = fr->rows;
    const size_t n_rows = fr->n_rows;
    const size_t *which = fr->which;
    const size_t n_which = fr->n_which;
    const size_t knee = fr->knee;
    char path[RUNDIR_PATH_LEN];
    if (!rundir_path(path, sizeof path, dir, "report.md")) {
        return pmo_fail(err, PMO_ERR_ARG, "%.100s...: path too long", dir);
    }
    pmo_atomic_file f;
    pmo_status st = pmo_atomic_open(&f, path, err);
    if (st != PMO_OK) {
        return st;
    }
    const char *f1n = campaign_obj_name(c, 0);
    const char *f2n = campaign_obj_name(c, 1);
    fprintf(f.fp, "# Optimization run `%s`\n\n", dir);
    fprintf(f.fp,
            "- config: `%s` (hash %016" PRIx64 "), copied as `config.ini`\n"
            "- pmopt %s, seed %zu, population %zu, %zu of %zu generations (%s)\n"
            "- %zu evaluations, %zu failed simulations, %zu threads, %.1f s\n"
            "- %zu dynamic re-simulations of front rows, %zu failed%s\n"
            "- formulation `%s`: objectives `%s`, `%s`%s%s\n"
            "- %zu decision variables searched, %zu fixed; %zu seeds in the initial population "
            "(`seeds.csv`)%s",
            ri->config, ri->config_hash, PMOPT_VERSION, ri->seed, ri->pop,
            ri->generation, ri->generations, ri->status, ri->evaluations, ri->failures,
            ri->threads, ri->wall_s, ri->dyn_runs, ri->dyn_failures,
            ri->dyn_failures > 0 ? " (their dyn values are nan)" : "",
            c->cfg->objective.formulation, f1n, f2n, c->n_obj > 2 ? ", `f3_i_bat_rms_A`" : "",
            c->sustaining ? "; constraint abs(dE_store) <= sustain_tol_kJ" : "",
            c->vars.n_free, (size_t)DESIGN_N_VEC - c->vars.n_free, refs->n_seeds,
            ri->seed_nonoptimal ? ", the non-optimal set among them" : "");
    if (ri->fix_unvisited) {
        fprintf(f.fp, "; fix_unvisited: the rows of %zu modes the seed never enters are fixed "
                      "(modes %s)",
                refs->n_fixed_modes, ri->fixed_modes);
    }
    fprintf(f.fp, "\n- hypervolume reference point: %.6g, %.6g\n", c->hv_ref[0], c->hv_ref[1]);
    for (size_t k = 0; k < ri->n_sets; ++k) {
        fprintf(f.fp, "- `--set %s`\n", ri->sets[k]);
    }
    fprintf(f.fp, "\n");
    if (n_rows > 0) {
        report_answer(f.fp, c, ri, fr, refs);
    }
    fprintf(f.fp, "## Front (%zu feasible non-dominated rows, `front.csv`)\n\n", n_rows);
    if (n_rows > 0) {
        fprintf(f.fp, "| row | role | %s | %s | dE_store [kJ] | %s | %s | dyn %s | dyn %s |\n"
                      "|---|---|---|---|---|---|---|---|---|\n",
                f1n, f2n, front_extra_name(c, FX_F1_SUSTAIN),
                front_extra_name(c, FX_F1_SUSTAIN_EACH), f1n, f2n);
        for (size_t j = 0; j < n_which; ++j) {
            const front_row *r = &rows[which[j]];
            const char *role = which[j] == knee             ? "knee"
                               : which[j] == fr->sustain    ? "charge-sustaining"
                               : which[j] == 0              ? "least f1"
                                                            : "least f2";
            if (which[j] == knee && which[j] == fr->sustain) {
                role = "knee, charge-sustaining";
            }
            fprintf(f.fp, "| %zu | %s | %.6g | %.6g | %.6g | %.6g | %.6g | %.6g | %.6g |\n",
                    which[j], role, r->f[0], r->f[1], r->extra[FX_DE_STORE_KJ],
                    r->extra[FX_F1_SUSTAIN], r->extra[FX_F1_SUSTAIN_EACH], r->dyn[0], r->dyn[1]);
        }
        fprintf(f.fp, "\nMode occupancy (share of the cycle's samples):\n\n");
        report_modes(f.fp, "non-optimal set", c->nonopt.mode_samples);
        if (fr->sustain != SIZE_MAX) {
            report_modes(f.fp, "charge-sustaining pick", rows[fr->sustain].mode_samples);
        }
        if (knee != SIZE_MAX) {
            report_modes(f.fp, "knee", rows[knee].mode_samples);
        }
    }
    if (plots) {
        fprintf(f.fp, "\n![front](front.png)\n\n![convergence](convergence.png)\n\n"
                      "(also `front.svg`, `convergence.svg`; scripts `front.gp`, "
                      "`convergence.gp`)\n\n## Findings\n\n");
    } else {
        fprintf(f.fp, "\nPlots were skipped: gnuplot was not found%s. The scripts `front.gp` and "
                      "`convergence.gp` are next to their data; run them with gnuplot in this "
                      "directory.\n\n## Findings\n\n",
                pmopt_gnuplot_available() ? " or failed" : "");
    }
    if (n_rows == 0) {
        fprintf(f.fp, "No feasible solution was found: widen the bounds or raise the budget.\n");
    } else {
        double f1_lo = rows[0].f[0], f1_hi = rows[n_rows - 1].f[0];
        double f2_lo = rows[0].f[1], f2_hi = rows[0].f[1];
        for (size_t r = 0; r < n_rows; ++r) {
            f2_lo = fmin(f2_lo, rows[r].f[1]);
            f2_hi = fmax(f2_hi, rows[r].f[1]);
        }
        double dev = 0.0;
        size_t n_dyn = 0;
        for (size_t j = 0; j < n_which; ++j) {
            const front_row *r = &rows[which[j]];
            if (isfinite(r->dyn[0])) {
                dev = fmax(dev, fabs(r->dyn[0] - r->f[0]) / fabs(r->f[0]));
                ++n_dyn;
            }
        }
        double hv0 = log->n > 0 ? log->rows[0].hv : NAN;
        double hv1 = log->n > 0 ? log->rows[log->n - 1].hv : NAN;
        fprintf(f.fp,
                "The front trades %s from %.6g to %.6g against %s from %.4g to %.4g%s. The "
                "hypervolume grew from %.6g (generation 0) to %.6g. ",
                f1n, f1_lo, f1_hi, f2n, f2_lo, f2_hi,
                c->sustaining ? " at the same stored energy (every row is charge-sustaining)"
                              : " (the paper's fig 22; read it with the charge correction above)",
                hv0, hv1);
        if (n_dyn > 0) {
            fprintf(f.fp, "Re-simulated with the dynamic fidelity, the chosen rows' %s differ "
                          "from the search model by at most %.3g %%.\n",
                    f1n, 100.0 * dev);
        } else if (ri->dyn_runs > 0) {
            fprintf(f.fp, "Every dynamic re-simulation failed (%zu of %zu): the dyn columns are "
                          "nan.\n",
                    ri->dyn_failures, ri->dyn_runs);
        } else {
            fprintf(f.fp, "No row was re-simulated with the dynamic fidelity (the run is %s).\n",
                    ri->status);
        }
    }
    return pmo_atomic_commit(&f, err);
}
