/*
 * cmd_evaluate.c -- 'pmopt evaluate CONFIG --params FILE [--params FILE]...
 * --cycles CYCLE.csv... --out DIR [options]': each controller (a parameter
 * file or a multi-set file) and the DP optimum per drive cycle, charge-
 * corrected (campaign/workflows/evaluate.h).  Parses argv, prints key=value lines,
 * maps the status to the exit code.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli_util.h"
#include "cmds.h"
#include "evaluate.h"

#define EVALUATE_CMD "evaluate"

static void evaluate_usage(FILE *out)
{
    fprintf(out,
            "usage: pmopt evaluate CONFIG --params FILE [--params FILE]... --cycles CYCLE.csv...\n"
            "                      --out DIR [--no-dp] [--dp-grid-bat N] [--dp-grid-sc M]\n"
            "                      [--dp-stage-s S] [--threads T] [--set SECTION.KEY=VALUE]...\n\n"
            "Runs every controller on every cycle from CONFIG's [sim] initial SoCs on the fast\n"
            "plant: a --params FILE is a controller parameter file (e.g. the set tuned on the\n"
            "NEDC) or a multi-set file ('pmopt patterns', its sets tuned per class).  Per cycle\n"
            "and controller: fuel, the stored-energy change, the fuel charge-corrected to zero\n"
            "change with the controller's own charge balance on that cycle (SAE J1711 style),\n"
            "constraint violations, set switches; and the DP optimum of the same plant (fuel\n"
            "objective; default grid 161 x 193, 3 s stages; coarser grids for long cycles with\n"
            "--dp-grid-bat/--dp-grid-sc) solved twice: charge-sustaining, and ending at each\n"
            "run's own stored-energy change.  gap = the run's fuel / the DP's at its change - 1\n"
            "(like with like); gap_sustain = the corrected fuel / the sustaining DP's - 1.\n"
            "A cycle is 'train' when it is a training cycle of a given multi-set file.\n\n"
            "Writes DIR/evaluate.csv, summary.md (the table), gap.csv and gap.png/.svg.\n"
            "Prints key=value lines: per cycle 'cycle=NAME role=... dp_fuel_kJ=...\n"
            "LABEL_fuel_kJ=... LABEL_gap_pct=... LABEL_gap_sustain_pct=...', then per role and\n"
            "controller the mean gap, the comparison with the first controller (on the gap and\n"
            "on the corrected fuel), violations and switches; failures, wall_s, out.\n"
            "Exit status: 0 ok, 1 a controller run failed or a file could not be written,\n"
            "2 bad input (nothing written).\n");
}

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

int pmopt_cmd_evaluate(int argc, char **argv)
{
    if (pmopt_cli_wants_help(argc, argv)) {
        evaluate_usage(stdout);
        return PMOPT_EXIT_OK;
    }
    evaluate_request rq;
    evaluate_request_defaults(&rq);
    const char **params = calloc((size_t)argc, sizeof *params);
    const char **cycles = calloc((size_t)argc, sizeof *cycles);
    pmopt_cli_sets sets;
    memset(&sets, 0, sizeof sets);
    if (params == NULL || cycles == NULL) {
        free(params);
        free(cycles);
        fprintf(stderr, "pmopt evaluate: out of memory\n");
        return PMOPT_EXIT_FAIL;
    }
    pmo_err err;
    pmo_err_clear(&err);
    int rc = PMOPT_EXIT_OK;
    bool in_cycles = false, cycles_given = false;
    for (int i = 1; i < argc && rc == PMOPT_EXIT_OK; ++i) {
        const char *v = NULL;
        bool bad = false;
        if (pmopt_cli_set_option(argc, argv, &i, EVALUATE_CMD, &sets, &bad)) {
            rc = bad ? PMOPT_EXIT_INPUT : rc;
            in_cycles = false;
        } else if (strcmp(argv[i], "--cycles") == 0) {
            in_cycles = true;
            cycles_given = true;
        } else if (pmopt_cli_option(argc, argv, &i, "--params", &v)) {
            in_cycles = false;
            if (v == NULL || v[0] == '\0') {
                rc = pmopt_cli_usage_error(EVALUATE_CMD, "--params needs a FILE");
            } else if (rq.n_params >= EVAL_MAX_CONTROLLERS) {
                rc = pmopt_cli_usage_error(EVALUATE_CMD, "more than %d --params (expected at "
                                                         "most %d controllers)",
                                           EVAL_MAX_CONTROLLERS, EVAL_MAX_CONTROLLERS);
            } else {
                params[rq.n_params++] = v;
            }
        } else if (pmopt_cli_option(argc, argv, &i, "--out", &v)) {
            in_cycles = false;
            if (v == NULL || v[0] == '\0') {
                rc = pmopt_cli_usage_error(EVALUATE_CMD, "--out needs a DIR");
            }
            rq.out_dir = v;
        } else if (strcmp(argv[i], "--no-dp") == 0) {
            in_cycles = false;
            rq.dp = false;
        } else if (pmopt_cli_option(argc, argv, &i, "--dp-grid-bat", &v)) {
            in_cycles = false;
            if (pmopt_cli_parse_size("--dp-grid-bat", v != NULL ? v : "", 3, 2001,
                                     &rq.dp_grid_bat, &err) != PMO_OK) {
                rc = pmopt_cli_input_error(&err);
            }
        } else if (pmopt_cli_option(argc, argv, &i, "--dp-grid-sc", &v)) {
            in_cycles = false;
            if (pmopt_cli_parse_size("--dp-grid-sc", v != NULL ? v : "", 3, 2001, &rq.dp_grid_sc,
                                     &err) != PMO_OK) {
                rc = pmopt_cli_input_error(&err);
            }
        } else if (pmopt_cli_option(argc, argv, &i, "--dp-stage-s", &v)) {
            in_cycles = false;
            if (pmopt_cli_parse_double("--dp-stage-s", v != NULL ? v : "", 1e-3, 1e4,
                                       &rq.dp_stage_s, &err) != PMO_OK) {
                rc = pmopt_cli_input_error(&err);
            }
        } else if (pmopt_cli_option(argc, argv, &i, "--threads", &v)) {
            in_cycles = false;
            if (pmopt_cli_parse_size("--threads", v != NULL ? v : "", 0, 256, &rq.threads,
                                     &err) != PMO_OK) {
                rc = pmopt_cli_input_error(&err);
            }
        } else if (argv[i][0] == '-' && argv[i][1] != '\0') {
            rc = pmopt_cli_usage_error(EVALUATE_CMD, "unknown option '%s'", argv[i]);
        } else if (in_cycles) {
            cycles[rq.n_cycles++] = argv[i];
        } else if (rq.config_path == NULL) {
            rq.config_path = argv[i];
        } else {
            rc = pmopt_cli_usage_error(EVALUATE_CMD, "unexpected argument '%s' (cycles follow "
                                                     "--cycles)",
                                       argv[i]);
        }
    }
    if (rc == PMOPT_EXIT_OK && rq.config_path == NULL) {
        rc = pmopt_cli_usage_error(EVALUATE_CMD, "missing CONFIG");
    }
    if (rc == PMOPT_EXIT_OK && rq.n_params == 0) {
        rc = pmopt_cli_usage_error(EVALUATE_CMD, "no controller given (expected --params FILE)");
    }
    if (rc == PMOPT_EXIT_OK && rq.n_cycles == 0) {
        rc = pmopt_cli_usage_error(EVALUATE_CMD, "%s", cycles_given
                                                           ? "--cycles lists no cycle (expected "
                                                             "one or more CYCLE.csv)"
                                                           : "no cycle given (expected --cycles "
                                                             "CYCLE.csv...)");
    }
    if (rc == PMOPT_EXIT_OK && rq.out_dir == NULL) {
        rc = pmopt_cli_usage_error(EVALUATE_CMD, "--out DIR is required");
    }
    if (rc == PMOPT_EXIT_OK) {
        rq.params = params;
        rq.cycles = cycles;
        rq.sets = sets.v;
        rq.n_sets = sets.n;
        evaluate_result *res = calloc(1, sizeof *res);
        if (res == NULL) {
            fprintf(stderr, "pmopt evaluate: out of memory\n");
            rc = PMOPT_EXIT_FAIL;
        } else {
            pmo_status st = campaign_evaluate(&rq, res, &err);
            if (st == PMO_OK) {
                evaluate_print(res, rq.out_dir);
                rc = res->failures > 0 ? PMOPT_EXIT_FAIL : PMOPT_EXIT_OK;
            } else if (st == PMO_ERR_ARG) {
                fprintf(stderr, "pmopt evaluate: %s\n", err.msg);
                rc = PMOPT_EXIT_INPUT;
            } else {
                rc = pmopt_cli_fail(EVALUATE_CMD, st, &err);
            }
            evaluate_result_free(res);
            free(res);
        }
    }
    free(params);
    free(cycles);
    return rc;
}
