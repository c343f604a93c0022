/*
 * cmd_evaluate.c -- 'pmopt evaluate CONFIG --params FILE [--params FILE]...
 * --cycles CYCLE.csv... --out DIR [options]': each controller (a parameter
 * file or a multi-set file) and the DP optimum per drive cycle, charge-
 * corrected (campaign/workflows/evaluate.h): the option table, the key=value lines,
 * the status as the exit code.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli_common.h"
#include "cli_util.h"
#include "cmds.h"
#include "dp.h"
#include "evaluate.h"

#define EVALUATE_CMD "evaluate"

static void evaluate_print(const evaluate_result *r, const char *out_dir)
{
    printf("controllers=%zu\ncycles=%zu\ndp_grid=%s\ndp_stage_s=%g\n", r->n_controllers,
           r->n_cycles, r->grid, r->stage_s);
    for (size_t i = 0; i < r->n_cycles; ++i) {
        const eval_cycle *ec = &r->cycles[i];
        printf("cycle=%s role=%s duration_s=%.0f dp_fuel_kJ=%.3f dp_de_store_kJ=%.3f", ec->name,
               ec->training ? "train" : "held-out", ec->duration_s, ec->dp_fuel_sustain_kJ,
               ec->dp_de_store_kJ);
        for (size_t c = 0; c < r->n_controllers; ++c) {
            const eval_run *run = &ec->run[c];
            printf(" %s_fuel_kJ=%.3f %s_fuel_sustain_kJ=%.3f %s_de_store_kJ=%.3f %s_gap_pct=%.3f "
                   "%s_gap_sustain_pct=%.3f %s_violations=%zu",
                   r->label[c], run->fuel_kJ, r->label[c], run->fuel_sustain_kJ, r->label[c],
                   run->de_store_kJ, r->label[c], run->gap_frac * 100.0, r->label[c],
                   run->gap_sustain_frac * 100.0, r->label[c], run->violations);
            if (r->multi[c]) {
                printf(" %s_set_switches=%zu", r->label[c], run->set_switches);
            }
        }
        putchar('\n');
    }
    static const char *const roles[2] = {"train", "heldout"};
    for (size_t role = 0; role < 2; ++role) {
        for (size_t c = 0; c < r->n_controllers; ++c) {
            const eval_summary *s = &r->summary[role][c];
            printf("%s_%s_cycles=%zu\n%s_%s_gap_mean_pct=%.3f\n%s_%s_gap_max_pct=%.3f\n",
                   roles[role], r->label[c], s->cycles, roles[role], r->label[c],
                   s->gap_mean_frac * 100.0, roles[role], r->label[c], s->gap_max_frac * 100.0);
            if (c > 0) {
                printf("%s_%s_vs_%s_mean_pct=%.3f\n%s_%s_worse_than_%s=%zu/%zu\n", roles[role],
                       r->label[c], r->label[0], s->vs_first_mean_frac * 100.0, roles[role],
                       r->label[c], r->label[0], s->worse_than_first, s->compared);
                printf("%s_%s_vs_%s_sustain_mean_pct=%.3f\n", roles[role], r->label[c],
                       r->label[0], s->vs_first_sustain_mean_frac * 100.0);
            }
            printf("%s_%s_violations=%zu\n", roles[role], r->label[c], s->violations);
            if (r->multi[c]) {
                printf("%s_%s_set_switches=%zu\n", roles[role], r->label[c], s->set_switches);
            }
        }
    }
    printf("failures=%zu\nwall_s=%.1f\nout=%s\n", r->failures, r->wall_s, out_dir);
    for (size_t i = 0; i < r->n_cycles; ++i) {
        const eval_cycle *ec = &r->cycles[i];
        if (!ec->dp_ok && ec->dp_note[0] != '\0' && strcmp(ec->dp_note, "not run") != 0) {
            fprintf(stderr, "pmopt evaluate: %s: DP: %s\n", ec->name, ec->dp_note);
        }
        for (size_t c = 0; c < r->n_controllers; ++c) {
            if (!ec->run[c].ok) {
                fprintf(stderr, "pmopt evaluate: %s: %s: %s\n", ec->name, r->label[c],
                        ec->run[c].note);
            }
        }
    }
    if (!r->plot_made && r->plot_note[0] != '\0') {
        fprintf(stderr, "pmopt evaluate: %s\n", r->plot_note);
    }
}

typedef struct evaluate_args {
    evaluate_request rq;
    pmopt_cli_list params, cycles, sets;
    const char *format;
} evaluate_args;

static void evaluate_init(void *p)
{
    evaluate_args *a = p;
    evaluate_request_defaults(&a->rq);
    dp_options dp;
    dp_options_default(&dp);
    a->rq.dp_grid_bat = dp.n_soc_bat;
    a->rq.dp_grid_sc = dp.n_soc_sc;
    a->rq.dp_stage_s = dp.stage_s;
}

static const pmopt_cli_option evaluate_table[] = {
    PMOPT_CLI_CONFIG_ARG(evaluate_args, rq.config_path),
    {.name = "--params", .arg = "FILE", .type = PMOPT_OPT_PATH,
     .flags = PMOPT_OPT_REQUIRED | PMOPT_OPT_REPEAT, .offset = offsetof(evaluate_args, params),
     .max = EVAL_MAX_CONTROLLERS,
     .help = "a controller: a parameter file (e.g. the set tuned on the NEDC) or a multi-set "
             "file ('pmopt patterns', its sets tuned per class)"},
    {.name = "--cycles", .arg = "CYCLE.csv", .type = PMOPT_OPT_LIST,
     .flags = PMOPT_OPT_REQUIRED, .offset = offsetof(evaluate_args, cycles),
     .max = EVAL_MAX_CYCLES,
     .help = "the drive cycles: the words that follow, up to the next option"},
    {.name = "--out", .arg = "DIR", .type = PMOPT_OPT_PATH, .flags = PMOPT_OPT_REQUIRED,
     .offset = offsetof(evaluate_args, rq.out_dir), .help = "the output directory"},
    {.name = "--no-dp", .type = PMOPT_OPT_FLAG_OFF, .offset = offsetof(evaluate_args, rq.dp),
     .help = "no DP optimum (and no gaps)"},
    {.name = "--dp-grid-bat", .arg = "N", .type = PMOPT_OPT_SIZE, .flags = PMOPT_OPT_DEFAULT,
     .offset = offsetof(evaluate_args, rq.dp_grid_bat), .min = DP_GRID_MIN, .max = DP_GRID_MAX,
     .help = "the DP's battery grid points (coarser for long cycles)"},
    {.name = "--dp-grid-sc", .arg = "M", .type = PMOPT_OPT_SIZE, .flags = PMOPT_OPT_DEFAULT,
     .offset = offsetof(evaluate_args, rq.dp_grid_sc), .min = DP_GRID_MIN, .max = DP_GRID_MAX,
     .help = "the DP's supercap grid points"},
    {.name = "--dp-stage-s", .arg = "S", .type = PMOPT_OPT_DOUBLE, .flags = PMOPT_OPT_DEFAULT,
     .offset = offsetof(evaluate_args, rq.dp_stage_s), .lo = 1e-3, .hi = 1e4,
     .help = "the DP's stage length [s]"},
    {.name = "--threads", .arg = "T", .type = PMOPT_OPT_SIZE, .flags = PMOPT_OPT_DEFAULT,
     .offset = offsetof(evaluate_args, rq.threads), .max = DP_THREADS_MAX,
     .help = "the DP's threads, 0 = all"},
    PMOPT_CLI_SET_OPTION(evaluate_args, sets),
    PMOPT_CLI_FORMAT_OPTION(evaluate_args, format),
};

static int evaluate_run(void *p)
{
    evaluate_args *a = p;
    evaluate_request *rq = &a->rq;
    rq->params = a->params.v;
    rq->n_params = a->params.n;
    rq->cycles = a->cycles.v;
    rq->n_cycles = a->cycles.n;
    rq->sets = a->sets.v;
    rq->n_sets = a->sets.n;
    rq->mat = PMOPT_CLI_WANTS_MAT(a->format);
    evaluate_result *res = calloc(1, sizeof *res);
    if (res == NULL) {
        fprintf(stderr, "pmopt evaluate: out of memory\n");
        return PMOPT_EXIT_FAIL;
    }
    pmo_err err;
    pmo_err_clear(&err);
    int rc;
    pmo_status st = campaign_evaluate(rq, res, &err);
    if (st == PMO_OK) {
        evaluate_print(res, rq->out_dir);
        rc = res->failures > 0 ? PMOPT_EXIT_FAIL : PMOPT_EXIT_OK;
    } else if (st == PMO_ERR_ARG) {
        fprintf(stderr, "pmopt evaluate: %s\n", err.msg);
        rc = PMOPT_EXIT_INPUT;
    } else {
        rc = pmopt_cli_fail(EVALUATE_CMD, st, &err);
    }
    evaluate_result_free(res);
    free(res);
    return rc;
}

const pmopt_cli_command pmopt_cmd_evaluate = {
    .name = EVALUATE_CMD,
    .summary = "controllers and the DP optimum per drive cycle, charge-corrected",
    PMOPT_CLI_TABLE(evaluate_table),
    .description =
        "Runs every controller on every cycle from CONFIG's [sim] initial SoCs on the fast "
        "plant. Per cycle and controller: fuel, the stored-energy change, the fuel "
        "charge-corrected to zero change with the controller's own charge balance on that cycle "
        "(SAE J1711 style), constraint violations, set switches; and the DP optimum of the same "
        "plant (fuel objective) solved twice: charge-sustaining, and ending at each run's own "
        "stored-energy change. gap = the run's fuel / the DP's at its change - 1 (like with "
        "like); gap_sustain = the corrected fuel / the sustaining DP's - 1. A cycle is 'train' "
        "when it is a training cycle of a given multi-set file.",
    .output = "Writes DIR/evaluate.csv, summary.md (the table), gap.csv and gap.png/.svg. "
              "Prints key=value lines: per cycle 'cycle=NAME role=... dp_fuel_kJ=... "
              "LABEL_fuel_kJ=... LABEL_gap_pct=... LABEL_gap_sustain_pct=...', then per role and "
              "controller the mean gap, the comparison with the first controller (on the gap and "
              "on the corrected fuel), violations and switches; failures, wall_s, out.",
    .exit_status = "0 ok, 1 a controller run failed or a file could not be written, 2 bad input "
                   "(nothing written).",
    .args_size = sizeof(evaluate_args),
    .init = evaluate_init,
    .run = evaluate_run,
};
