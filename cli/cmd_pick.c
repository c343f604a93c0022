/*
 * cmd_pick.c -- 'pmopt pick RUN --by RULE [--out PARAMS.ini]': chooses one
 * row of a campaign's front (RUN/front.csv) by a rule of cli/pick.h and
 * writes it as a controller parameter file (cli/params_io.h) with the run's
 * fixed settings (RUN/manifest.ini [settings]) and its provenance.  Nothing
 * is re-optimised: the same pick gives the same bytes.  Every check runs
 * before the file is written (atomically); bad input prints one line on
 * stderr ("FILE:LINE: ..." for a file, "pmopt pick: ..." otherwise), exits 2
 * and writes nothing.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli_options.h"
#include "cli_util.h"
#include "cmds.h"
#include "params_io.h"
#include "pick.h"

#define PICK_CMD "pick"

/* One line on stderr: file messages as they are, the others prefixed. */
static int pick_error(const pmo_err *err)
{
    if (err->code == PMO_ERR_ARG || err->code == PMO_ERR_RANGE || err->code == PMO_ERR_NOMEM) {
        pmopt_cli_print_message(stderr, "pmopt " PICK_CMD ": ", err->msg);
        return PMOPT_EXIT_INPUT;
    }
    return pmopt_cli_input_error(err);
}

static bool same_path(const char *a, const char *run, const char *file)
{
    char b[PMOPT_PICK_PATH_LEN + 32];
    snprintf(b, sizeof b, "%s/%s", run, file);
    return strcmp(a, b) == 0;
}

typedef struct pick_args {
    const char *run_dir, *by, *out_path;
} pick_args;

static const pmopt_cli_option pick_table[] = {
    {.name = "RUN", .type = PMOPT_OPT_PATH, .flags = PMOPT_OPT_REQUIRED,
     .offset = offsetof(pick_args, run_dir),
     .help = "the run directory of a campaign ('pmopt optimize')"},
    {.name = "--by", .arg = "RULE", .type = PMOPT_OPT_STRING,
     .flags = PMOPT_OPT_REQUIRED | PMOPT_OPT_ONCE, .offset = offsetof(pick_args, by),
     .help = "the rule that chooses the row (RULE above)"},
    {.name = "--out", .arg = "PARAMS.ini", .type = PMOPT_OPT_PATH,
     .offset = offsetof(pick_args, out_path), .default_text = "RUN/picked.ini",
     .help = "the file to write (atomically)"},
};

static int pick_run(void *p)
{
    const pick_args *a = p;
    const char *run_dir = a->run_dir, *by = a->by, *out_path = a->out_path;
    pmo_err err;
    pmo_err_clear(&err);
    pmopt_pick_expr ex;
    if (pmopt_pick_parse(by, &ex, &err) != PMO_OK) {
        return pick_error(&err);
    }
    char default_out[PMOPT_PICK_PATH_LEN + 16];
    if (out_path == NULL) {
        int n = snprintf(default_out, sizeof default_out, "%s/picked.ini", run_dir);
        if (n < 0 || (size_t)n >= sizeof default_out) {
            return pmopt_cli_usage_error(PICK_CMD, "run directory name too long");
        }
        out_path = default_out;
    }
    if (same_path(out_path, run_dir, "front.csv") || same_path(out_path, run_dir, "manifest.ini")) {
        return pmopt_cli_usage_error(PICK_CMD, "--out '%s' would overwrite the run's own file",
                                     out_path);
    }

    pmopt_params_file *pf = malloc(sizeof *pf);
    pmopt_pick_result *res = malloc(sizeof *res);
    int rc = PMOPT_EXIT_OK;
    if (pf == NULL || res == NULL) {
        pmo_fail(&err, PMO_ERR_NOMEM, "out of memory");
        rc = pick_error(&err);
        goto done;
    }
    double straight_r2 = NAN;
    if (pmopt_pick_from_run_ex(run_dir, &ex, pf, res, &straight_r2, &err) != PMO_OK) {
        rc = pick_error(&err);
        goto done;
    }
    if (ex.rule == PMOPT_PICK_KNEE && isfinite(straight_r2) &&
        straight_r2 > PMOPT_PICK_STRAIGHT_R2) {
        fprintf(stderr, "pmopt %s: warning: the front is close to a straight line (R^2 %.4f of a "
                        "linear fit of f2 on f1, above %.2f): its knee is ill-defined; consider "
                        "--by sustaining\n",
                PICK_CMD, straight_r2, PMOPT_PICK_STRAIGHT_R2);
    }
    pmo_status st = pmopt_params_write(out_path, pf, &err);
    if (st != PMO_OK) {
        rc = pmopt_cli_fail(PICK_CMD, st, &err);
        goto done;
    }
    printf("row=%zu\n", res->row);
    printf("by=%s\n", res->by);
    char num[40];
    for (size_t i = 0; i < res->n_obj; ++i) {
        pmopt_pick_format_double(res->f[i], num, sizeof num);
        printf("%s=%s\n", res->name[i], num);
    }
    for (size_t i = 0; i < res->n_obj; ++i) {
        if (isfinite(res->dyn[i])) {
            pmopt_pick_format_double(res->dyn[i], num, sizeof num);
            printf("%s=%s\n", res->dyn_name[i], num);
        }
    }
    const struct {
        const char *key;
        double v;
    } acc[] = {{"fuel_kJ", res->fuel_kJ},       {"h2_g", res->h2_g},
               {"j_fc_kJ", res->j_fc_kJ},       {"de_store_kJ", res->de_store_kJ},
               {"e_total_kJ", res->e_total_kJ}, {"fuel_sustain_kJ", res->fuel_sustain_kJ}};
    for (size_t k = 0; k < sizeof acc / sizeof acc[0]; ++k) {
        if (isfinite(acc[k].v)) {
            pmopt_pick_format_double(acc[k].v, num, sizeof num);
            printf("%s=%s\n", acc[k].key, num);
        }
    }
    if (res->sustain_name[0] != '\0') {
        pmopt_pick_format_double(res->f1_sustain, num, sizeof num);
        printf("%s=%s\n", res->sustain_name, num);
    }
    printf("straight_r2=%.6f\n", straight_r2);
    printf("out=%s\n", out_path);
done:
    free(res);
    free(pf);
    return rc;
}

const pmopt_cli_command pmopt_cmd_pick = {
    .name = PICK_CMD,
    .summary = "choose a point of a campaign's front as a parameter file",
    PMOPT_CLI_TABLE(pick_table),
    .description =
        "Chooses one row of RUN/front.csv (the feasible non-dominated rows of 'pmopt optimize') "
        "and writes its controller parameters, with the fixed settings of RUN/manifest.ini and a "
        "provenance line, as PARAMS.ini for 'pmopt simulate --params' and 'pmopt codegen'. "
        "Never re-optimises: the same pick gives the same bytes.\n\n"
        "Objectives: f1_<what> (fuel energy, hydrogen or fuel-cell energy), f2_<what> (SoC "
        "penalty, or the sustaining formulation's degradation, wear or current) and an optional "
        "f3_<what>, each normalised over the front to fn = (f - min) / (max - min) in [0, 1] (0 "
        "for a constant objective).\n\n"
        "RULE:\n\n"
        "  knee               the row farthest below the line (plane) through the\n"
        "                     extreme points (the minimum of each objective) in\n"
        "                     normalised space; with fewer than 3 rows, a degenerate\n"
        "                     or a straight/concave front: the row nearest (0,0)\n"
        "  weights=W1,W2[,W3] minimum of sum w_i fn_i, weights >= 0 (not all 0),\n"
        "                     divided by their sum; one weight per objective\n"
        "  epsilon=F2MAX      minimum f1 among the rows with f2 <= F2MAX\n"
        "  index=K            the row whose 'row' column is K\n"
        "  sustaining[=TOL]   minimum f1 among the charge-sustaining rows,\n"
        "                     abs(de_store_kJ) <= TOL kJ (default: the run's\n"
        "                     sustain_tol_kJ, 0.5 % of the cycle's net demand energy):\n"
        "                     the fair comparison with the non-optimal set\n\n"
        "Ties go to the lower row number. The paper's priority cases (Moulik & Soeffker 2016, "
        "section 7, fig 24):\n\n"
        "  Case 1  the balance NSGA-II ends with                --by knee\n"
        "  Case 2  high priority on fuel, less on Delta SoC     --by weights=0.8,0.2\n"
        "  Case 3  highest priority on fuel, least on Delta SoC --by weights=1,0\n"
        "          (the row of minimum f1)\n\n"
        "With a third objective give three weights (0.8,0.2,0 and 1,0,0). On a front close to a "
        "straight line (R^2 of a linear fit of f2 on f1 above 0.99) every point trades at the "
        "same rate: --by knee then warns.",
    .output = "Prints row, by, the objectives (shortest exact decimals; dyn_* when the row was "
              "re-simulated with the dynamic fidelity), the row's fuel_kJ, h2_g, j_fc_kJ, "
              "de_store_kJ, e_total_kJ, fuel_sustain_kJ and f1_sustain_* (the charge-corrected "
              "f1), straight_r2 and out on stdout.",
    .exit_status = "0 written, 2 bad input (nothing written).",
    .args_size = sizeof(pick_args),
    .run = pick_run,
};
