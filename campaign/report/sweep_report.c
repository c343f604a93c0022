/*
 * sweep_report.c -- DIR/report.md of a sizing sweep (sweep_report.h):
 * what was run, the tables, the plots, and the paper's findings as our
 * model gives them, with the reason where they differ.
 */
#include <inttypes.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "pmo_io.h"
#include "pmo_version.h"
#include "sweep_report.h"
#include "units.h"

/* The figures a finding lists per size: an energy-account item
 * (study_energy_item) or one of these. */
enum {
    FIG_SOC_SC_STD = STUDY_E_N,
    FIG_SOC_BAT_RANGE,
    FIG_DSOC_BAT,
    FIG_SOC_SC_MIN,
    FIG_INTERCEPT, /* the non-optimal set's J1711 intercept (either run) */
    FIG_DP         /* the DP optimum at dE_store = 0 (either run) */
};

static double fig_value(const sweep_size *z, bool nonopt, int which)
{
    const study_run *r = nonopt ? &z->nonopt : &z->opt;
    if (!nonopt && !z->picked && which != FIG_INTERCEPT && which != FIG_DP) {
        return NAN;
    }
    if (which >= 0 && which < (int)STUDY_E_N) {
        return nonopt ? z->e_nonopt[which] : z->e_opt[which];
    }
    switch (which) {
    case FIG_SOC_SC_STD: return r->soc_sc_std;
    case FIG_SOC_BAT_RANGE: return r->soc_bat_range;
    case FIG_DSOC_BAT: return r->res.dsoc_bat;
    case FIG_SOC_SC_MIN: return r->res.soc_sc_min;
    case FIG_INTERCEPT: return z->cb_ok ? z->cb.fit[CB_FUEL_KJ].intercept : NAN;
    case FIG_DP: return z->have_dp ? sweep_bl_fuel_sustain_kJ(z, &z->dp_fast) : NAN;
    default: return NAN;
    }
}

static void list_values(FILE *fp, const sweep_result *sc, const size_t *idx, size_t n, bool nonopt,
                        int which, const char *fmt)
{
    for (size_t j = 0; j < n; ++j) {
        fprintf(fp, "%s", j ? ", " : "");
        double v = fig_value(&sc->sizes[idx[j]], nonopt, which);
        if (isnan(v)) {
            fprintf(fp, "nan");
        } else {
            fprintf(fp, fmt, v);
        }
    }
}

static void put_pct(FILE *fp, double pct)
{
    if (isnan(pct)) {
        fprintf(fp, "nan");
    } else {
        fprintf(fp, "%+.2f %%", pct);
    }
}

/* The DP optimum and ECMS per size beside the picked and the non-optimal
 * set, all at zero stored-energy change (nothing without --benchmarks). */
static void benchmark_table(FILE *fp, const sweep_result *sc)
{
    size_t n_dp = 0;
    for (size_t i = 0; i < sc->n_sizes; ++i) {
        n_dp += sc->sizes[i].have_dp || sc->sizes[i].have_ecms;
    }
    if (n_dp == 0) {
        return;
    }
    size_t below_dp = 0, not_conv = 0;
    fprintf(fp, "\n## What each size allows at best (`--benchmarks`)\n\n"
                "The DP optimum (two-state dynamic programming over SoC_b x SoC_sc on the fast "
                "plant's quasi-static model, charge-sustaining from [sim]'s initial SoCs, its "
                "policy replayed on the fast plant) and ECMS (equivalence factor shot to charge "
                "sustenance) at every size; every fuel figure at dE_store = 0 with that size's "
                "non-optimal slope, so the columns compare like with like. Each size's own "
                "`report.md` has the DP grid and the ECMS factor. The search chose the picked "
                "set's initial SoCs, so it is compared with a second DP from those SoCs: a bank "
                "held at another voltage leaks and loses otherwise, and the DP from [sim]'s "
                "SoCs is no bound for it.\n\n"
                "| size | DP model fuel | DP replay fuel (dE_store) | DP at dE=0 | ECMS fuel "
                "(dE_store) | ECMS at dE=0 | ECMS s | picked at dE=0 | DP from the picked set's "
                "SoCs, at dE=0 | picked above that DP | non-optimal (intercept) | non-optimal "
                "above DP |\n"
                "|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    for (size_t i = 0; i < sc->n_sizes; ++i) {
        const sweep_size *z = &sc->sizes[i];
        double icpt = z->cb_ok ? z->cb.fit[CB_FUEL_KJ].intercept : NAN;
        double pick = z->picked ? z->e_opt[STUDY_E_FUEL_SUSTAIN_KJ] : NAN;
        double nan = NAN;
        const bl_run_result *dp = z->have_dp ? &z->dp_fast : NULL;
        const bl_run_result *ec = z->have_ecms ? &z->ecms : NULL;
        double dp0 = dp ? sweep_bl_fuel_sustain_kJ(z, dp) : nan;
        double ec0 = sweep_ecms_fuel_sustain_kJ(z);
        below_dp += ec0 < dp0;
        not_conv += ec != NULL && !z->ecms_converged;
        fprintf(fp, "| `%s` | %.1f | %.1f (%+.1f) | %.1f | %.1f (%+.1f) | %.1f | %.3f | %.1f | ",
                z->name, z->have_dp ? z->dp_fuel_kJ : nan,
                dp ? dp->fuel_J / PMO_J_PER_KJ : nan, dp ? dp->de_store_J / PMO_J_PER_KJ : nan,
                dp0, ec ? ec->fuel_J / PMO_J_PER_KJ : nan, ec ? ec->de_store_J / PMO_J_PER_KJ : nan,
                ec0, z->have_ecms ? z->ecms_s : nan, pick);
        bool dpp = z->picked && z->have_dp_pick;
        fprintf(fp, "%.1f | ", dpp ? sweep_bl_fuel_sustain_kJ(z, &z->dp_pick) : nan);
        put_pct(fp, sweep_above_dp_pct(z, pick, true));
        fprintf(fp, " | %.1f | ", icpt);
        put_pct(fp, sweep_above_dp_pct(z, icpt, false));
        if (z->e_nonopt[STUDY_E_UNMET_KJ] > sc->unmet_tol_kJ) {
            fprintf(fp, " (%.1f kJ of the load unmet)", z->e_nonopt[STUDY_E_UNMET_KJ]);
        }
        fprintf(fp, " |\n");
    }
    fprintf(fp, "\nnan: not run or failed at that size (the size's campaign printed why).");
    if (not_conv > 0) {
        fprintf(fp, " At %zu size(s) ECMS did not reach charge sustenance (its dE_store column): "
                    "no equivalence factor within its range keeps the storages' charge there, "
                    "so its fuel at dE=0 is nan.",
                not_conv);
    }
    fprintf(fp, " A non-optimal set that leaves load unmet saves the fuel of that load: "
                "its gap to the DP, which meets the load at every stage, is then not like with "
                "like.");
    if (below_dp > 0) {
        fprintf(fp, " ECMS ends below the DP at %zu size(s): the DP is optimal on its grid "
                    "and its quasi-static model, not on the fast plant it is replayed on; its "
                    "grid error (each size's `report.md`, and `pmopt dp`'s convergence table) "
                    "is of that order on a short cycle.",
                below_dp);
    }
    fprintf(fp, "\n");
}

/* How a figure moves over the sizes idx[0..n) (ascending sc_parallel). */
typedef enum sweep_trend { TREND_NONE, TREND_FALLS, TREND_RISES, TREND_MIXED } sweep_trend;

static sweep_trend trend_of(const sweep_result *sc, const size_t *idx, size_t n, bool nonopt,
                            int which, size_t *at_min)
{
    *at_min = 0;
    if (n < 2) {
        return TREND_NONE;
    }
    bool falls = true, rises = true;
    for (size_t j = 0; j < n; ++j) {
        double v = fig_value(&sc->sizes[idx[j]], nonopt, which);
        if (!isfinite(v)) {
            return TREND_NONE;
        }
        if (v < fig_value(&sc->sizes[idx[*at_min]], nonopt, which)) {
            *at_min = j;
        }
        if (j > 0) {
            double u = fig_value(&sc->sizes[idx[j - 1]], nonopt, which);
            falls = falls && v < u;
            rises = rises && v > u;
        }
    }
    return falls ? TREND_FALLS : (rises ? TREND_RISES : TREND_MIXED);
}

/* "NAME a, b, c kJ: **holds** (falls throughout)" for the paper's "falls
 * as the supercap grows". */
static void falls_finding(FILE *fp, const sweep_result *sc, const size_t *idx, size_t n,
                          bool nonopt, int which, const char *name)
{
    size_t at_min = 0;
    sweep_trend t = trend_of(sc, idx, n, nonopt, which, &at_min);
    fprintf(fp, "%s ", name);
    list_values(fp, sc, idx, n, nonopt, which, "%.1f");
    switch (t) {
    case TREND_NONE: fprintf(fp, " kJ (no trend: fewer than two sizes, or a nan)"); break;
    case TREND_FALLS: fprintf(fp, " kJ: **holds** (falls throughout)"); break;
    case TREND_RISES: fprintf(fp, " kJ: **does not hold** (rises throughout)"); break;
    case TREND_MIXED:
        fprintf(fp, " kJ: **does not hold** (not monotone; lowest at sc_parallel %zu)",
                sc->sizes[idx[at_min]].sc);
        break;
    }
}

/* Indices of the sizes with n_fc == fc, ascending sc (the list is sorted);
 * 'picked_only' keeps those with a picked set, 'met_only' those whose
 * non-optimal set met the load (unmet within the campaign's tolerance). */
static size_t group_sel(const sweep_result *sc, size_t fc, bool picked_only, bool met_only,
                        size_t *idx)
{
    size_t n = 0;
    for (size_t i = 0; i < sc->n_sizes; ++i) {
        const sweep_size *z = &sc->sizes[i];
        bool met = z->e_nonopt[STUDY_E_UNMET_KJ] <= sc->unmet_tol_kJ;
        if (z->fc == fc && (!picked_only || z->picked) && (!met_only || met)) {
            idx[n++] = i;
        }
    }
    return n;
}

/* Position (in idx) of the largest soc_sc_std / smallest soc_bat_range. */
static size_t arg_extreme(const sweep_result *sc, const size_t *idx, size_t n, bool nonopt,
                          bool bat_range)
{
    size_t best = 0;
    for (size_t j = 1; j < n; ++j) {
        const sweep_size *r = &sc->sizes[idx[j]], *b = &sc->sizes[idx[best]];
        if (bat_range ? fig_value(r, nonopt, FIG_SOC_BAT_RANGE) <
                            fig_value(b, nonopt, FIG_SOC_BAT_RANGE)
                      : fig_value(r, nonopt, FIG_SOC_SC_STD) >
                            fig_value(b, nonopt, FIG_SOC_SC_STD)) {
            best = j;
        }
    }
    return best;
}

/* The largest self-discharge of the non-optimal set over idx[0..n). */
static double sd_max_kJ(const sweep_result *sc, const size_t *idx, size_t n)
{
    double m = 0.0;
    for (size_t j = 0; j < n; ++j) {
        m = fmax(m, fabs(fig_value(&sc->sizes[idx[j]], true, STUDY_E_E_LOSS_SELFDISCHARGE_KJ)));
    }
    return m;
}

static void no_pick_finding(FILE *fp, const sweep_result *sc, const sweep_size *z)
{
    fprintf(fp, "- **No picked set at sc_parallel %zu**: ", z->sc);
    if (z->front_size == 0) {
        fprintf(fp, "the campaign found no feasible parameter set in %zu evaluations (%s).",
                z->evaluations, z->pick_msg);
    } else {
        fprintf(fp, "the rule `%s` selects none of the %zu front rows: %s. The charge-"
                    "sustaining end of a front is the last to converge: a longer search, a "
                    "larger tolerance (`--pick sustaining=TOL`) or `--set "
                    "objective.formulation=sustaining` finds one.",
                sc->pick.text, z->front_size, z->pick_msg);
    }
    double unmet = z->e_nonopt[STUDY_E_UNMET_KJ];
    if (unmet > sc->unmet_tol_kJ) {
        fprintf(fp, " The non-optimal set at this size leaves %.1f kJ of the load unmet (least "
                    "SoC_sc %.3f, window from %.2f).",
                unmet, z->nonopt.res.soc_sc_min, sc->base->plant.sc.soc_min_frac);
    }
    if (4 * z->sc <= sc->base->plant.sc.n_parallel) {
        fprintf(fp, " The paper also reports that minimisation is not possible with the "
                    "quarter size within its iterations.");
    }
    fprintf(fp, "\n");
}

static void findings_group(FILE *fp, const sweep_result *sc, size_t fc)
{
    const sweep_size *zs = sc->sizes;
    size_t all[SWEEP_MAX_SIZES], pk[SWEEP_MAX_SIZES], met[SWEEP_MAX_SIZES];
    size_t n_all = group_sel(sc, fc, false, false, all);
    size_t n = group_sel(sc, fc, true, false, pk);
    size_t n_met = group_sel(sc, fc, false, true, met);
    size_t ref = sc->base->plant.sc.n_parallel;
    fprintf(fp, "With n_fc %zu, over sc_parallel %zu to %zu (the file's size: %zu strings; "
                "the smallest size is %.3g x, the largest %.3g x of it):\n\n",
            fc, zs[all[0]].sc, zs[all[n_all - 1]].sc, ref,
            (double)zs[all[0]].sc / (double)ref, (double)zs[all[n_all - 1]].sc / (double)ref);
    for (size_t j = 0; j < n_all; ++j) {
        if (!zs[all[j]].picked) {
            no_pick_finding(fp, sc, &zs[all[j]]);
        }
        if (!zs[all[j]].cb_ok) {
            fprintf(fp, "- **No charge balance at sc_parallel %zu** (its fuel at zero "
                        "stored-energy change is nan): %s\n",
                    zs[all[j]].sc, zs[all[j]].cb_msg);
        }
    }
    /* 1: total energy falls as the supercap grows (fig 25) */
    fprintf(fp, "- **Total energy vs size** (paper fig 25: falls as the supercap grows), on "
                "the energy the sources gave and the charge-corrected fuel. The non-optimal "
                "set");
    if (n_met < n_all) {
        fprintf(fp, " (sizes that meet the load; left out:");
        for (size_t j = 0; j < n_all; ++j) {
            const sweep_size *z = &zs[all[j]];
            if (z->e_nonopt[STUDY_E_UNMET_KJ] > sc->unmet_tol_kJ) {
                fprintf(fp, " sc_parallel %zu, %.1f kJ unmet,", z->sc,
                        z->e_nonopt[STUDY_E_UNMET_KJ]);
            }
        }
        fprintf(fp, " which lowers every energy figure)");
    }
    fprintf(fp, ": ");
    falls_finding(fp, sc, met, n_met, true, STUDY_E_E_TOTAL_KJ, "E_total = J_FC - dE_store");
    fprintf(fp, "; ");
    falls_finding(fp, sc, met, n_met, true, FIG_INTERCEPT,
                  "charge-sustaining fuel (J1711 intercept)");
    if (n > 0) {
        fprintf(fp, ". The picked sets: ");
        falls_finding(fp, sc, pk, n, false, STUDY_E_FUEL_SUSTAIN_KJ, "fuel at dE_store = 0");
        fprintf(fp, "; ");
        falls_finding(fp, sc, pk, n, false, STUDY_E_E_TOTAL_KJ, "E_total");
    } else {
        fprintf(fp, ". No size has a picked set");
    }
    fprintf(fp, ". The paper's own measure (J_FC + the storages' terminal energies), for the "
                "record: non-optimal ");
    list_values(fp, sc, all, n_all, true, STUDY_E_E_TERMINAL_KJ, "%.1f");
    if (n > 0) {
        fprintf(fp, " kJ, picked ");
        list_values(fp, sc, pk, n, false, STUDY_E_E_TERMINAL_KJ, "%.1f");
    }
    fprintf(fp, " kJ; it does not see the storages' own losses. Those of the non-optimal set: "
                "self-discharge (R_2 leak, R_3 bleed) ");
    list_values(fp, sc, all, n_all, true, STUDY_E_E_LOSS_SELFDISCHARGE_KJ, "%.1f");
    fprintf(fp, " kJ, resistive (battery, R_1, R_p) ");
    list_values(fp, sc, all, n_all, true, STUDY_E_E_LOSS_RESISTIVE_KJ, "%.1f");
    fprintf(fp, " kJ, converters ");
    list_values(fp, sc, all, n_all, true, STUDY_E_E_LOSS_DCDC_KJ, "%.1f");
    fprintf(fp, " kJ.");
    bool any_dp = false;
    for (size_t j = 0; j < n_all; ++j) {
        any_dp = any_dp || zs[all[j]].have_dp;
    }
    if (any_dp) {
        fprintf(fp, " What each size allows at best: ");
        falls_finding(fp, sc, all, n_all, true, FIG_DP, "the DP optimum at dE_store = 0 "
                                                        "(its model meets the load at every stage)");
        fprintf(fp, ".");
    }
    if (sd_max_kJ(sc, all, n_all) >= SWEEP_SD_NEGLIGIBLE_KJ) {
        fprintf(fp, " Every string adds %zu modules, each leaking u^2/R_2 whatever the load, "
                    "while the series losses fall as the current spreads over more strings.",
                sc->base->plant.sc.n_series);
    }
    fprintf(fp, "\n");
    /* 2: optimized below non-optimal at every size */
    if (n >= 1) {
        size_t below = 0;
        for (size_t j = 0; j < n; ++j) {
            below += fig_value(&zs[pk[j]], false, STUDY_E_FUEL_SUSTAIN_KJ) <
                     fig_value(&zs[pk[j]], true, FIG_INTERCEPT);
        }
        fprintf(fp, "- **Optimized vs non-optimal** (paper: less energy at every size), on the "
                    "fuel at zero stored-energy change: %s, at %zu of %zu sizes with a picked "
                    "set; picked - non-optimal (J1711 intercept):",
                below == n ? "**holds**" : "**does not hold at every size**", below, n);
        for (size_t j = 0; j < n; ++j) {
            const sweep_size *z = &zs[pk[j]];
            double d = fig_value(z, false, STUDY_E_FUEL_SUSTAIN_KJ) -
                       fig_value(z, true, FIG_INTERCEPT);
            fprintf(fp, "%s %+.1f kJ (%+.2f %%) at sc_parallel %zu", j ? "," : "", d,
                    100.0 * d / fig_value(z, true, FIG_INTERCEPT), z->sc);
        }
        fprintf(fp, ". E_total, picked - non-optimal:");
        for (size_t j = 0; j < n; ++j) {
            const sweep_size *z = &zs[pk[j]];
            fprintf(fp, "%s %+.1f kJ", j ? "," : "",
                    z->e_opt[STUDY_E_E_TOTAL_KJ] - z->e_nonopt[STUDY_E_E_TOTAL_KJ]);
        }
        fprintf(fp, " (the picked sets' dE_store ");
        list_values(fp, sc, pk, n, false, STUDY_E_DE_STORE_KJ, "%+.1f");
        fprintf(fp, " kJ, the non-optimal set's ");
        list_values(fp, sc, pk, n, true, STUDY_E_DE_STORE_KJ, "%+.1f");
        fprintf(fp, " kJ: E_total counts stored energy one for one, the fuel figure at the "
                    "fuel cell's cost of replacing it).\n");
    } else {
        fprintf(fp, "- **Optimized vs non-optimal**: no size has a picked set.\n");
    }
    /* 3: the smallest size fluctuates most */
    size_t m_no = arg_extreme(sc, all, n_all, true, false);
    fprintf(fp, "- **Supercap SoC fluctuation** (paper: the smallest, quarter size fluctuates "
                "most): non-optimal set %s, std-dev of SoC_sc ",
            m_no == 0 ? "**holds**" : "**does not hold**");
    list_values(fp, sc, all, n_all, true, FIG_SOC_SC_STD, "%.4f");
    fprintf(fp, " (largest at sc_parallel %zu)", zs[all[m_no]].sc);
    if (n >= 2) {
        size_t m = arg_extreme(sc, pk, n, false, false);
        fprintf(fp, "; picked sets: %s for the smallest size with a picked set (sc_parallel "
                    "%zu), std-dev ",
                m == 0 ? "**holds**" : "**does not hold**", zs[pk[0]].sc);
        list_values(fp, sc, pk, n, false, FIG_SOC_SC_STD, "%.4f");
        fprintf(fp, " (largest at sc_parallel %zu)", zs[pk[m]].sc);
        if (m != 0) {
            fprintf(fp, ". Why: a set is feasible only if SoC_sc stays in its window at every "
                        "sample, so at a small bank the search keeps the sets that use the bank "
                        "little (least SoC_sc of the picked sets ");
            list_values(fp, sc, pk, n, false, FIG_SOC_SC_MIN, "%.3f");
            fprintf(fp, "); the non-optimal set, which does not adapt to the size, shows the "
                        "size effect itself");
        }
    }
    fprintf(fp, ".\n");
    /* 4: the largest size keeps the battery nearly constant */
    if (n >= 1) {
        size_t f = n >= 2 ? arg_extreme(sc, pk, n, false, true) : 0;
        const sweep_size *large = &zs[pk[n - 1]];
        bool smallest = f == n - 1;
        bool flat = large->opt.soc_bat_range < SWEEP_BAT_FLAT_RANGE;
        fprintf(fp, "- **Battery SoC at the largest size** (paper: constant when the supercap "
                    "is doubled; here: a SoC_b range below %.2f over the cycle): %s; the "
                    "largest picked size (sc_parallel %zu) has %s SoC_b range of the sweep. "
                    "SoC_b range of the picked sets ",
                SWEEP_BAT_FLAT_RANGE, flat ? "**holds**" : "**does not hold**", large->sc,
                smallest ? "the smallest" : "not the smallest");
        list_values(fp, sc, pk, n, false, FIG_SOC_BAT_RANGE, "%.4f");
        fprintf(fp, ", dSoC_b ");
        list_values(fp, sc, pk, n, false, FIG_DSOC_BAT, "%+.4f");
        fprintf(fp, "; non-optimal set ");
        list_values(fp, sc, all, n_all, true, FIG_SOC_BAT_RANGE, "%.4f");
        fprintf(fp, ".");
        if (!flat) {
            fprintf(fp, " Why: the controller's battery rows always take a share of I_diff "
                        "(Powersplit and the current limits are searched, not set to zero), "
                        "and neither objective weighs the swing within the cycle, so a picked "
                        "set need not leave the battery idle even when the bank is large.");
        }
        fprintf(fp, "\n");
    }
    /* 5: our model's own: the self-discharge grows with the bank */
    size_t at_min = 0;
    sweep_trend t = trend_of(sc, all, n_all, true, STUDY_E_E_LOSS_SELFDISCHARGE_KJ, &at_min);
    fprintf(fp, "- **Self-discharge vs size** (the model's; the paper does not discuss it): "
                "the non-optimal set's self-discharge ");
    list_values(fp, sc, all, n_all, true, STUDY_E_E_LOSS_SELFDISCHARGE_KJ, "%.1f");
    if (sd_max_kJ(sc, all, n_all) < SWEEP_SD_NEGLIGIBLE_KJ) {
        fprintf(fp, " kJ: the self-discharge is negligible (below %.1f kJ at every size) with "
                    "R_2 = %.6g Ohm per module.\n",
                SWEEP_SD_NEGLIGIBLE_KJ, sc->base->plant.sc.r2_module_Ohm);
    } else {
        fprintf(fp, " kJ %s with sc_parallel, with R_2 = %.6g Ohm per module (`--set "
                    "supercap.r2_module_Ohm=1e9` gives the sizing without it).\n",
                t == TREND_RISES ? "**rises**" : "**does not rise throughout**",
                sc->base->plant.sc.r2_module_Ohm);
    }
    fprintf(fp, "\n");
}

pmo_status sweep_report(const sweep_result *sc, pmo_err *err)
{
    char path[SWEEP_PATH_LEN + 64];
    snprintf(path, sizeof path, "%s/report.md", sc->out_dir);
    pmo_atomic_file f;
    pmo_status st = pmo_atomic_open(&f, path, err);
    if (st != PMO_OK) {
        return st;
    }
    FILE *fp = f.fp;
    const pmopt_config *cfg = sc->base;
    double total_s = 0.0;
    for (size_t i = 0; i < sc->n_sizes; ++i) {
        total_s += sc->sizes[i].wall_s;
    }
    static const double soc_b[CB_N_SOC_BAT] = CB_SOC_BAT_FRAC;
    static const double soc_s[CB_N_SOC_SC] = CB_SOC_SC_FRAC;
    fprintf(fp, "# Sizing sweep `%s`\n\n", sc->out_dir);
    fprintf(fp,
            "- config: `%s` (`%s`, hash %016" PRIx64 "), cycle %s\n"
            "- pmopt %s; every size: seed %s, population %s, %s generations, %s threads, "
            "the same budget; sizes run one after another\n"
            "- pick rule per size: `%s`; the built-in non-optimal set (pm.h, its own initial "
            "SoCs) simulated at every size, and its charge balance (SAE J1711 style: %d runs "
            "from initial SoCs %.2f-%.2f x %.2f-%.2f, fuel regressed on dE_store) at every "
            "size\n"
            "- --set: ",
            cfg->meta.name, sc->config_path, cfg->content_hash,
            sc->cycle_path != NULL ? sc->cycle_path : cfg->cycle.source, PMOPT_VERSION, sc->seed,
            sc->pop, sc->gens, sc->threads, sc->pick.text, CB_MAX_POINTS, soc_b[0],
            soc_b[CB_N_SOC_BAT - 1], soc_s[0], soc_s[CB_N_SOC_SC - 1]);
    if (cfg->n_sets == 0) {
        fprintf(fp, "none");
    }
    for (size_t k = 0; k < cfg->n_sets; ++k) {
        fprintf(fp, "%s`%s`", k ? ", " : "", cfg->sets[k]);
    }
    fprintf(fp, "%s\n- sizes: ", cfg->n_sets > 0 ? " (applied to every size before its "
                                                    "sizing; each manifest records them)"
                                                  : "");
    for (size_t i = 0; i < sc->n_sizes; ++i) {
        fprintf(fp, "%s`%s` (%s)", i ? ", " : "", sc->sizes[i].name, sc->sizes[i].overrides);
    }
    fprintf(fp, "; the file's size is %zu strings x %zu in series, %zu fuel-cell modules%s\n"
                "- total wall time %.1f s\n\n",
            cfg->plant.sc.n_parallel, cfg->plant.sc.n_series, cfg->plant.fc.n_fc,
            sc->fc_given ? " (n_fc=N also scales [dcdc_fc] p_rated_kW by N / the file's n_fc)"
                         : "",
            total_s);
    fprintf(fp, "## Accounting\n\n"
                "fuel = H2 x LHV; dE_store = stored energy at the end - at the start (battery: "
                "capacity x integral of OCV over SoC; supercap: 1/2 C U^2 of C_SC and C_p); "
                "E_total = J_FC - dE_store, the energy the sources gave (= load + converter "
                "losses + the storages' own losses); fuel at dE_store = 0 = fuel - slope x "
                "dE_store with the slope of that size's non-optimal charge balance; "
                "E_terminal = J_FC + the battery and supercap terminal energies, the paper's "
                "fig 25 measure, which does not see the storages' losses; resistive = the "
                "battery's losses + the supercap's series path (R_1, R_p); self-discharge = "
                "the supercap's R_2 leak and R_3 bleed. All in kJ, fast fidelity. A correction "
                "from a dE_store outside the fit's points (the range column below) "
                "extrapolates the fitted line.\n\n");
    fprintf(fp, "## Picked sets (`sweep.csv`)\n\n"
                "| size | row | rule | fuel | H2 [g] | J_FC | dE_store | E_total | fuel at dE=0 "
                "| E_terminal (fig 25) | resistive | self-discharge | dSoC_b | dSoC_sc | SoC_sc "
                "std | SoC_b range | front rows | HV | evaluations | wall [s] |\n"
                "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
                "---|\n");
    for (size_t i = 0; i < sc->n_sizes; ++i) {
        const sweep_size *z = &sc->sizes[i];
        if (z->picked) {
            const double *e = z->e_opt;
            fprintf(fp, "| `%s` | %zu | `%s` | %.1f | %.3f | %.1f | %+.1f | %.1f | %.1f | %.1f | "
                        "%.1f | %.1f | %+.4f | %+.4f | %.4f | %.4f | %zu | %.6g | %zu | %.1f |\n",
                    z->name, z->pick_row, z->pick_by, e[STUDY_E_FUEL_KJ], e[STUDY_E_H2_G],
                    e[STUDY_E_J_FC_KJ], e[STUDY_E_DE_STORE_KJ], e[STUDY_E_E_TOTAL_KJ],
                    e[STUDY_E_FUEL_SUSTAIN_KJ], e[STUDY_E_E_TERMINAL_KJ],
                    e[STUDY_E_E_LOSS_RESISTIVE_KJ], e[STUDY_E_E_LOSS_SELFDISCHARGE_KJ],
                    z->opt.res.dsoc_bat, z->opt.res.dsoc_sc, z->opt.soc_sc_std,
                    z->opt.soc_bat_range, z->front_size, z->hv, z->evaluations, z->wall_s);
        } else {
            fprintf(fp, "| `%s` | - | `%s` | no pick (see findings) | | | | | | | | | | | | | "
                        "%zu | %.6g | %zu | %.1f |\n",
                    z->name, sc->pick.text, z->front_size, z->hv, z->evaluations, z->wall_s);
        }
    }
    fprintf(fp, "\nThe built-in non-optimal set at every size (`sweep_nonopt.csv`; its charge "
                "balance's points in `sweep_charge_balance.csv`):\n\n"
                "| size | fuel | H2 [g] | J_FC | dE_store | E_total | fuel at dE=0 | J1711 "
                "intercept (R^2) | slope [kJ/kJ] | fit's dE_store range | E_terminal (fig 25) "
                "| converters | resistive | self-discharge | unmet | SoC_sc std | SoC_b range | "
                "min SoC_sc |\n"
                "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    for (size_t i = 0; i < sc->n_sizes; ++i) {
        const sweep_size *z = &sc->sizes[i];
        const double *e = z->e_nonopt;
        double icpt = z->cb_ok ? z->cb.fit[CB_FUEL_KJ].intercept : NAN;
        double r2 = z->cb_ok ? z->cb.fit[CB_FUEL_KJ].r2 : NAN;
        double slope = z->cb_ok ? z->cb.fit[CB_FUEL_KJ].slope : NAN;
        double lo = NAN, hi = NAN;
        if (z->cb_ok) {
            study_cb_range(&z->cb, &lo, &hi);
        }
        fprintf(fp, "| `%s` | %.1f | %.3f | %.1f | %+.1f | %.1f | %.1f | %.1f (%.4f) | %.4f | "
                    "%.1f .. %.1f | %.1f | %.1f | %.1f | %.1f | %.1f | %.4f | %.4f | %.4f |\n",
                z->name, e[STUDY_E_FUEL_KJ], e[STUDY_E_H2_G], e[STUDY_E_J_FC_KJ],
                e[STUDY_E_DE_STORE_KJ], e[STUDY_E_E_TOTAL_KJ], e[STUDY_E_FUEL_SUSTAIN_KJ], icpt,
                r2, slope, lo, hi, e[STUDY_E_E_TERMINAL_KJ], e[STUDY_E_E_LOSS_DCDC_KJ],
                e[STUDY_E_E_LOSS_RESISTIVE_KJ], e[STUDY_E_E_LOSS_SELFDISCHARGE_KJ],
                e[STUDY_E_UNMET_KJ], z->nonopt.soc_sc_std, z->nonopt.soc_bat_range,
                z->nonopt.res.soc_sc_min);
    }
    benchmark_table(fp, sc);
    fprintf(fp, "\n## Plots\n\n");
    if (sc->plots) {
        fprintf(fp, "Each plot's gnuplot script (`NAME.gp`) is next to its data.\n\n"
                    "- objective convergence per size (fig 21): ![convergence](convergence.png) "
                    "([SVG](convergence.svg))\n"
                    "- SoC_b, SoC_sc and fuel-cell power per size (fig 23): "
                    "![soc_fc](soc_fc.png) ([SVG](soc_fc.svg))\n"
                    "- energy per size, non-optimal vs picked (fig 25; the energy the sources "
                    "gave beside the paper's terminal measure, and the fuel at zero "
                    "stored-energy change, with the DP optimum and ECMS after --benchmarks): "
                    "![energy](energy.png) ([SVG](energy.svg))\n\n");
    } else {
        fprintf(fp, "Plots skipped or incomplete (gnuplot not found or failed): the scripts "
                    "`convergence.gp`, `soc_fc.gp` and `energy.gp` are written next to their "
                    "CSV data; run `gnuplot NAME.gp` in this directory to make NAME.png and "
                    "NAME.svg.\n\n");
    }
    fprintf(fp, "## Findings\n\n");
    size_t fcs[SWEEP_MAX_LIST], n_fc = 0;
    for (size_t i = 0; i < sc->n_sizes; ++i) {
        bool seen = false;
        for (size_t j = 0; j < n_fc; ++j) {
            seen = seen || fcs[j] == sc->sizes[i].fc;
        }
        if (!seen && n_fc < SWEEP_MAX_LIST) {
            fcs[n_fc++] = sc->sizes[i].fc;
        }
    }
    for (size_t g = 0; g < n_fc; ++g) {
        findings_group(fp, sc, fcs[g]);
    }
    fprintf(fp, "The budget decides how converged each front is (see the hypervolume column "
                "and each size's own `report.md`); with a small budget the picked sets differ "
                "between sizes by more than the sizing itself, so read trends with that in "
                "mind.\n");
    return pmo_atomic_commit(&f, err);
}

