/*
 * baseline_cli.c -- the command line shared by 'pmopt dp' and 'pmopt ecms'
 * (baseline_cli.h): one driver for both.
 */
#include "baseline_cli.h"
#include "cli_common.h"

#include <stdio.h>
#include <stdlib.h>

#include "cli_util.h"
#include "cmds.h"

const char *const bl_cli_objectives[] = {"fuel", "h2", "j_fc", NULL};

/* The outcome of either optimiser. */
typedef union bl_cli_outcome {
    benchmark_dp_outcome dp;
    benchmark_ecms_outcome ecms;
} bl_cli_outcome;

int bl_cli_run(benchmark_dp_request *dp, benchmark_ecms_request *ecms,
               const pmopt_cli_list *sets, const char *format)
{
    benchmark_inputs *in = dp != NULL ? &dp->in : &ecms->in;
    const char *cmd = dp != NULL ? "dp" : "ecms";
    in->sets = sets->v;
    in->n_sets = sets->n;
    in->mat = PMOPT_CLI_WANTS_MAT(format);
    bl_cli_outcome *out = malloc(sizeof *out);
    if (out == NULL) {
        fprintf(stderr, "pmopt %s: out of memory\n", cmd);
        return PMOPT_EXIT_FAIL;
    }
    pmo_err err;
    pmo_err_clear(&err);
    pmo_status st = dp != NULL ? campaign_dp(dp, &out->dp, &err)
                               : campaign_ecms(ecms, &out->ecms, &err);
    int rc = PMOPT_EXIT_OK;
    if (st != PMO_OK) {
        rc = pmopt_cli_fail(cmd, st, &err);
    } else {
        bool plot_made = dp != NULL ? out->dp.plot_made : out->ecms.plot_made;
        const char *note = dp != NULL ? out->dp.plot_note : out->ecms.plot_note;
        if (!plot_made && note[0] != '\0') {
            fprintf(stderr, "pmopt: %s\n", note);
        }
        fputs(dp != NULL ? out->dp.report : out->ecms.report, stdout);
        printf("out=%s\n", in->out_dir);
    }
    free(out);
    return rc;
}
