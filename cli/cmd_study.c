/*
 * cmd_study.c -- 'pmopt study priority RUN [--out DIR]': the option table and printing
 * around campaign_study_priority (campaign/workflows/study.h documents the cases and
 * the files).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli_options.h"
#include "cli_util.h"
#include "cmds.h"
#include "study.h"
#include "units.h"

typedef struct study_args {
    const char *kind, *run_dir, *out_dir;
    pmopt_cli_list sets;
} study_args;

static const char *const study_kinds[] = {"priority", NULL};

static const pmopt_cli_option study_table[] = {
    {.name = "STUDY", .type = PMOPT_OPT_ENUM, .flags = PMOPT_OPT_REQUIRED,
     .offset = offsetof(study_args, kind), .choices = study_kinds,
     .help = "the study (priority: the paper's priority cases)"},
    {.name = "RUN", .type = PMOPT_OPT_PATH, .flags = PMOPT_OPT_REQUIRED,
     .offset = offsetof(study_args, run_dir),
     .help = "the run directory of a campaign ('pmopt optimize')"},
    {.name = "--out", .arg = "DIR", .type = PMOPT_OPT_PATH, .offset = offsetof(study_args, out_dir),
     .default_text = "RUN/study_priority", .help = "the output directory"},
    {.name = "--set", .arg = "SECTION.KEY=VALUE", .type = PMOPT_OPT_STRING,
     .flags = PMOPT_OPT_REPEAT, .offset = offsetof(study_args, sets), .max = PMOPT_MAX_SETS,
     .help = "overrides one key of the run's config, checked as the file is (replaces a recorded "
             "override of the same key)"},
};

static int study_cmd_run(void *p)
{
    const study_args *a = p;
    const char *run_dir = a->run_dir, *out_dir = a->out_dir;
    if (strlen(run_dir) > STUDY_PATH_LEN - 100 ||
        (out_dir != NULL && strlen(out_dir) > STUDY_PATH_LEN - 100)) {
        return pmopt_cli_usage_error("study", "RUN or --out DIR is longer than %d characters",
                                     STUDY_PATH_LEN - 100);
    }
    study_priority_result *res = malloc(sizeof *res);
    if (res == NULL) {
        fprintf(stderr, "pmopt study: out of memory\n");
        return PMOPT_EXIT_FAIL;
    }
    pmo_err err;
    pmo_err_clear(&err);
    pmo_status st = campaign_study_priority(run_dir, out_dir, a->sets.v, a->sets.n, res, &err);
    if (st != PMO_OK) {
        free(res);
        return pmopt_cli_fail("study", st, &err);
    }
    if (!res->plots_made) {
        if (res->plot_note[0] != '\0') {
            fprintf(stderr, "pmopt study: %s\n", res->plot_note);
        }
        fprintf(stderr, "pmopt study: plot skipped (gnuplot missing or failed); every CSV and "
                        "the script are written\n");
    }
    for (size_t k = 0; k < STUDY_N_CASES; ++k) {
        const study_case *c = &res->cases[k];
        const sim_result *r = &c->run.res;
        printf("case%zu_rule=%s\ncase%zu_row=%zu\n", k + 1, c->rule, k + 1, c->pick.row);
        static const study_energy_item shown[] = {STUDY_E_FUEL_KJ, STUDY_E_H2_G,
                                                  STUDY_E_J_FC_KJ, STUDY_E_DE_STORE_KJ,
                                                  STUDY_E_E_TOTAL_KJ, STUDY_E_FUEL_SUSTAIN_KJ,
                                                  STUDY_E_E_TERMINAL_KJ};
        for (size_t j = 0; j < sizeof shown / sizeof shown[0]; ++j) {
            printf("case%zu_%s=%.6f\n", k + 1, study_energy_name(shown[j]), c->e[shown[j]]);
        }
        printf("case%zu_dsoc_bat=%.9f\ncase%zu_dsoc_sc=%.9f\n", k + 1, r->dsoc_bat, k + 1,
               r->dsoc_sc);
    }
    const cb_fit *fit = &res->cb.fit[CB_FUEL_KJ];
    printf("nonopt_fuel_kJ=%.6f\nnonopt_de_store_kJ=%.6f\nnonopt_e_total_kJ=%.6f\n"
           "nonopt_fuel_sustain_kJ=%.6f\nnonopt_intercept_fuel_kJ=%.6f\nsustain_slope=%.9g\n"
           "sustain_r2=%.6f\n",
           res->e_nonopt[STUDY_E_FUEL_KJ], res->e_nonopt[STUDY_E_DE_STORE_KJ],
           res->e_nonopt[STUDY_E_E_TOTAL_KJ], res->e_nonopt[STUDY_E_FUEL_SUSTAIN_KJ],
           res->cb_ok ? fit->intercept : NAN, res->cb_ok ? fit->slope : NAN,
           res->cb_ok ? fit->r2 : NAN);
    if (!res->cb_ok) {
        fprintf(stderr, "pmopt study: no charge balance of the non-optimal set: %s\n",
                res->cb_msg);
    }
    printf("sets=%zu\n", res->n_sets);
    for (size_t k = 0; k < res->n_sets; ++k) {
        printf("set_%zu=%s\n", k + 1, res->sets[k]);
    }
    printf("overrides=%s\npriority_csv=%s/priority.csv\nreport=%s/report.md\nplots=%s\n",
           res->overrides, res->out_dir, res->out_dir, res->plots_made ? "made" : "skipped");
    free(res);
    return PMOPT_EXIT_OK;
}

const pmopt_cli_command pmopt_cmd_study = {
    .name = "study",
    .summary = "priority cases of one run's front (fig 24)",
    PMOPT_CLI_TABLE(study_table),
    .description =
        "The paper's priority cases (section 7, fig 24) from the front of campaign RUN:\n\n"
        "  Case 1 --by knee, Case 2 --by weights=0.8,0.2, Case 3 --by weights=1,0\n\n"
        "each simulated (fast fidelity) on the run's plant (RUN/config.ini with the --set "
        "overrides and the overrides recorded in RUN/manifest.ini), beside the built-in "
        "non-optimal set and its charge balance (SAE J1711 style).",
    .output = "Writes DIR/priority.csv (case, rule, front_row, fuel_kJ, h2_g, j_fc_kJ, "
              "de_store_kJ, e_total_kJ = J_FC - dE_store, fuel_sustain_kJ, e_terminal_kJ (fig "
              "25), e_load_kJ, unmet_kJ, the losses with their resistive / self-discharge split, "
              "dsoc_bat, dsoc_sc, penalty, soc_bat_min, soc_sc_std, soc_bat_range), case<N>.ini, "
              "trace_case<N>.csv, priority.png/.svg (SoC_b, SoC_sc, P_FC) and report.md; prints "
              "each case's key=value lines.",
    .exit_status = "0 done, 1 a simulation failed, 2 bad input.",
    .args_size = sizeof(study_args),
    .run = study_cmd_run,
};
