/*
 * study_report.c -- the files of the priority study (study_report.h):
 * priority.csv, the fig 24 plot and report.md.
 */
#include "study_report.h"

#include <inttypes.h>
#include <math.h>
#include <stdio.h>

#include "plot.h"
#include "pmo_io.h"
#include "pmo_util.h"
#include "pmo_version.h"

static const char *const case_rules[STUDY_N_CASES] = {"knee", "weights=0.8,0.2", "weights=1,0"};
static const char *const case_names[STUDY_N_CASES] = {
    "Case 1: balance NSGA-II ends with (knee)", "Case 2: high priority on fuel",
    "Case 3: highest priority on fuel, least on dSoC"};

const char *study_case_rule(size_t k)
{
    return k < STUDY_N_CASES ? case_rules[k] : "?";
}

pmo_status study_priority_csv(const char *dir, const study_case *cs, pmo_err *err)
{
    char path[STUDY_PATH_LEN + 64];
    snprintf(path, sizeof path, "%s/priority.csv", dir);
    pmo_atomic_file f;
    pmo_status st = pmo_atomic_open(&f, path, err);
    if (st != PMO_OK) {
        return st;
    }
    fprintf(f.fp, "case,rule,front_row");
    for (size_t k = 0; k < STUDY_E_N; ++k) {
        fprintf(f.fp, ",%s", study_energy_name((study_energy_item)k));
    }
    fprintf(f.fp, ",dsoc_bat,dsoc_sc,penalty,soc_bat_min,soc_sc_std,soc_bat_range\n");
    for (size_t k = 0; k < STUDY_N_CASES; ++k) {
        const sim_result *r = &cs[k].run.res;
        /* the rule is quoted: weights=W1,W2 holds a comma (RFC 4180) */
        fprintf(f.fp, "%zu,\"%s\",%zu", k + 1, case_rules[k], cs[k].pick.row);
        for (size_t j = 0; j < STUDY_E_N; ++j) {
            if (isnan(cs[k].e[j])) {
                fputs(",nan", f.fp);
            } else {
                fprintf(f.fp, ",%.9g", cs[k].e[j]);
            }
        }
        fprintf(f.fp, ",%.9g,%.9g,%.9g,%.9g,%.9g,%.9g\n", r->dsoc_bat, r->dsoc_sc, r->penalty,
                r->soc_bat_min, cs[k].run.soc_sc_std, cs[k].run.soc_bat_range);
    }
    return pmo_atomic_commit(&f, err);
}

bool study_priority_plot(const char *dir, pmo_err *note)
{
    static const char *const panels[3][2] = {
        {"SoC_b [-]", "soc_bat"}, {"SoC_{sc} [-]", "soc_sc"}, {"P_{FC} [kW]", "p_fc_kW"}};
    char body[4096];
    size_t len = 0;
    pmo_appendf(body, sizeof body, &len,
                  "set datafile columnheaders\nset grid\nset key outside right\n"
                  "set multiplot layout 3,1 title 'Priority between the objectives (paper fig "
                  "24)'\n");
    for (size_t p = 0; p < 3; ++p) {
        pmo_appendf(body, sizeof body, &len, "set ylabel '%s'\n%s", panels[p][0],
                      p == 2 ? "set xlabel 'time [s]'\n" : "unset xlabel\n");
        for (size_t k = 0; k < STUDY_N_CASES; ++k) {
            pmo_appendf(body, sizeof body, &len,
                          "%s 'trace_case%zu.csv' using 't_s':'%s' with lines lw %s lc rgb "
                          "'%s' title 'Case %zu (%s)'%s",
                          k == 0 ? "plot" : "    ", k + 1, panels[p][1],
                          k == 1 ? "4" : "1.5", /* Case 2 wide: visible under Case 3 */
                          k == 0 ? "#1a9850" : (k == 1 ? "#2166ac" : "#d73027"), k + 1,
                          case_rules[k], k + 1 < STUDY_N_CASES ? ", \\\n" : "\n");
        }
    }
    pmo_appendf(body, sizeof body, &len, "unset multiplot\n");
    return pmopt_gnuplot_png_svg(dir, "priority", 1100, 1000, body, note);
}

pmo_status study_priority_report(const char *dir, const char *run_dir,
                                 const pmopt_config *cfg, const char *cycle_name,
                                 const run_manifest *man, const char *pop, const char *gens,
                                 const study_priority_result *res, pmo_err *err)
{
    char path[STUDY_PATH_LEN + 64];
    snprintf(path, sizeof path, "%s/report.md", dir);
    pmo_atomic_file f;
    pmo_status st = pmo_atomic_open(&f, path, err);
    if (st != PMO_OK) {
        return st;
    }
    FILE *fp = f.fp;
    const study_case *cs = res->cases;
    char hash[32], seed[32];
    if (man->has_config_hash) {
        snprintf(hash, sizeof hash, "%016" PRIx64, man->config_hash);
    } else {
        snprintf(hash, sizeof hash, "?");
    }
    if (man->has_seed) {
        snprintf(seed, sizeof seed, "%zu", man->seed);
    } else {
        snprintf(seed, sizeof seed, "?");
    }
    fprintf(fp, "# Priority study of `%s`\n\n", run_dir);
    fprintf(fp,
            "- run `%s`: config `%s` (hash %s), seed %s, population %s, %s generations; "
            "overrides `%s` (supercap %zu strings in parallel, %zu fuel-cell modules)\n"
            "- pmopt %s; plant: `%s/config.ini` with the --set overrides and the overrides "
            "applied, cycle %s, fast fidelity\n- --set: ",
            run_dir, man->config, hash, seed, pop, gens, res->overrides,
            cfg->plant.sc.n_parallel, cfg->plant.fc.n_fc, PMOPT_VERSION, run_dir, cycle_name);
    if (res->n_sets == 0) {
        fprintf(fp, "none");
    }
    for (size_t k = 0; k < res->n_sets; ++k) {
        fprintf(fp, "%s`%s` (%s)", k ? ", " : "", res->sets[k],
                k < res->n_run_sets ? "the run's" : "this study's");
    }
    fprintf(fp, "\n- the three cases of the paper's fig 24, each picked from `front.csv` and "
                "written as `caseN.ini`; the built-in non-optimal set on the same plant, with "
                "its charge balance (SAE J1711 style, %zu runs over the initial SoCs)\n\n",
            res->cb_ok ? res->cb.n : (size_t)0);
    fprintf(fp, "fuel = H2 x LHV; dE_store = stored energy at the end - at the start; E_total = "
                "J_FC - dE_store, the energy the sources gave; fuel at dE=0 = fuel - slope x "
                "dE_store, slope %.4f kJ/kJ of the non-optimal set's fit; E_terminal = J_FC + "
                "the storages' terminal energies (the paper's fig 25 measure, blind to the "
                "storages' losses); resistive = battery + supercap series path; "
                "self-discharge = the supercap's R_2 leak and R_3 bleed. All in kJ.\n\n",
            res->cb_ok ? res->cb.fit[CB_FUEL_KJ].slope : NAN);
    fprintf(fp, "## Results (`priority.csv`)\n\n| case | rule | front row | fuel | H2 [g] | J_FC "
                "| dE_store | E_total | fuel at dE=0 | E_terminal | resistive | self-discharge "
                "| dSoC_b | dSoC_sc | penalty | min SoC_b | SoC_sc std |\n"
                "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    for (size_t k = 0; k <= STUDY_N_CASES; ++k) {
        bool no = k == STUDY_N_CASES;
        const double *e = no ? res->e_nonopt : cs[k].e;
        const study_run *run = no ? &res->nonopt : &cs[k].run;
        const sim_result *r = &run->res;
        if (no) {
            fprintf(fp, "| non-optimal set | (built in) | - ");
        } else {
            fprintf(fp, "| %s | `%s` | %zu ", case_names[k], case_rules[k], cs[k].pick.row);
        }
        fprintf(fp, "| %.1f | %.3f | %.1f | %+.1f | %.1f | %.1f | %.1f | %.1f | %.1f | %+.4f | "
                    "%+.4f | %.4f | %.4f | %.4f |\n",
                e[STUDY_E_FUEL_KJ], e[STUDY_E_H2_G], e[STUDY_E_J_FC_KJ], e[STUDY_E_DE_STORE_KJ],
                e[STUDY_E_E_TOTAL_KJ], e[STUDY_E_FUEL_SUSTAIN_KJ], e[STUDY_E_E_TERMINAL_KJ],
                e[STUDY_E_E_LOSS_RESISTIVE_KJ], e[STUDY_E_E_LOSS_SELFDISCHARGE_KJ], r->dsoc_bat,
                r->dsoc_sc, r->penalty, r->soc_bat_min, run->soc_sc_std);
    }
    if (res->cb_ok) {
        double lo, hi;
        study_cb_range(&res->cb, &lo, &hi);
        fprintf(fp, "\nThe non-optimal set's charge-sustaining fuel (the fit's intercept): %.1f "
                    "kJ (R^2 %.4f). The fit's points span dE_store %.1f to %.1f kJ; a "
                    "correction from outside that range extrapolates the line.\n",
                res->cb.fit[CB_FUEL_KJ].intercept, res->cb.fit[CB_FUEL_KJ].r2, lo, hi);
    } else {
        fprintf(fp, "\nNo charge balance of the non-optimal set (%s): the fuel at dE=0 is "
                    "nan.\n",
                res->cb_msg);
    }
    fprintf(fp, "\n## Plot\n\n");
    if (res->plots_made) {
        fprintf(fp, "SoC_b, SoC_sc and fuel-cell power of the three cases on shared axes "
                    "(fig 24; script `priority.gp` next to the traces): "
                    "![priority](priority.png) ([SVG](priority.svg))\n\n");
    } else {
        fprintf(fp, "Plot skipped (gnuplot not found or failed): `priority.gp` is written next "
                    "to the traces `trace_caseN.csv`; run `gnuplot priority.gp` here to make "
                    "priority.png and priority.svg.\n\n");
    }
    const sim_result *r1 = &cs[0].run.res, *r2 = &cs[1].run.res, *r3 = &cs[2].run.res;
    const double *e1 = cs[0].e, *e2 = cs[1].e, *e3 = cs[2].e;
    bool fuel_order = e3[STUDY_E_FUEL_KJ] <= e2[STUDY_E_FUEL_KJ] &&
                      e2[STUDY_E_FUEL_KJ] <= e1[STUDY_E_FUEL_KJ];
    bool depleted = r3->dsoc_bat <= r2->dsoc_bat && r2->dsoc_bat <= r1->dsoc_bat;
    bool same12 = cs[0].pick.row == cs[1].pick.row, same23 = cs[1].pick.row == cs[2].pick.row;
    fprintf(fp, "## Findings\n\n");
    fprintf(fp,
            "- **Priority on fuel** (paper fig 24: *with more priority on fuel the battery ends "
            "more depleted*): Case 1 -> 2 -> 3 changes the fuel from %.1f to %.1f to %.1f kJ "
            "(%s; J_FC %.1f, %.1f, %.1f kJ) and the battery's dSoC from %+.4f to %+.4f to "
            "%+.4f, the supercap's from %+.4f to %+.4f to %+.4f: %s here. ",
            e1[STUDY_E_FUEL_KJ], e2[STUDY_E_FUEL_KJ], e3[STUDY_E_FUEL_KJ],
            fuel_order ? "falling, as the rules intend" : "not monotone", e1[STUDY_E_J_FC_KJ],
            e2[STUDY_E_J_FC_KJ], e3[STUDY_E_J_FC_KJ], r1->dsoc_bat, r2->dsoc_bat, r3->dsoc_bat,
            r1->dsoc_sc, r2->dsoc_sc, r3->dsoc_sc,
            depleted ? "**holds**" : "**does not hold**");
    if (same12 || same23) {
        fprintf(fp, "Cases %s pick the same front row (%zu), so they coincide. ",
                same12 && same23 ? "1, 2 and 3" : (same12 ? "1 and 2" : "2 and 3"),
                same12 ? cs[0].pick.row : cs[1].pick.row);
    }
    fprintf(fp, "The penalty (alpha|dSoC_b| + beta|dSoC_sc|) goes %.4f, %.4f, %.4f.\n",
            r1->penalty, r2->penalty, r3->penalty);
    /* the honest account: is the saving fuel, or stored energy spent? */
    double d_fuel = e3[STUDY_E_FUEL_KJ] - e1[STUDY_E_FUEL_KJ];
    double d_sust = e3[STUDY_E_FUEL_SUSTAIN_KJ] - e1[STUDY_E_FUEL_SUSTAIN_KJ];
    double d_total = e3[STUDY_E_E_TOTAL_KJ] - e1[STUDY_E_E_TOTAL_KJ];
    bool real = d_sust < 0.0;
    fprintf(fp, "- **Is the fuel saved real?** Case 3 - Case 1: fuel %+.1f kJ, dE_store %+.1f "
                "kJ, E_total %+.1f kJ; at zero stored-energy change (fuel at dE=0 %.1f, %.1f, "
                "%.1f kJ; the non-optimal set's J1711 intercept %.1f kJ) %+.1f kJ: %s. ",
            d_fuel, e3[STUDY_E_DE_STORE_KJ] - e1[STUDY_E_DE_STORE_KJ], d_total,
            e1[STUDY_E_FUEL_SUSTAIN_KJ], e2[STUDY_E_FUEL_SUSTAIN_KJ], e3[STUDY_E_FUEL_SUSTAIN_KJ],
            res->cb_ok ? res->cb.fit[CB_FUEL_KJ].intercept : NAN, d_sust,
            isnan(d_sust) ? "no charge balance, no verdict"
                          : (real ? "the priority on fuel **saves fuel** also charge-corrected"
                                  : "**no**: the fuel it saves is stored energy spent, which "
                                    "costs at least as much fuel to replace at the fit's "
                                    "slope"));
    fprintf(fp, "The storages' own losses (resistive, self-discharge) go %.1f/%.1f, %.1f/%.1f, "
                "%.1f/%.1f kJ; the paper's terminal measure E_terminal %.1f, %.1f, %.1f kJ does "
                "not see them.\n",
            e1[STUDY_E_E_LOSS_RESISTIVE_KJ], e1[STUDY_E_E_LOSS_SELFDISCHARGE_KJ],
            e2[STUDY_E_E_LOSS_RESISTIVE_KJ], e2[STUDY_E_E_LOSS_SELFDISCHARGE_KJ],
            e3[STUDY_E_E_LOSS_RESISTIVE_KJ], e3[STUDY_E_E_LOSS_SELFDISCHARGE_KJ],
            e1[STUDY_E_E_TERMINAL_KJ], e2[STUDY_E_E_TERMINAL_KJ], e3[STUDY_E_E_TERMINAL_KJ]);
    return pmo_atomic_commit(&f, err);
}
