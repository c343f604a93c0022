/*
 * cmd_verify.c -- 'pmopt verify [CONFIG] [--cycle FILE] [--out DIR] [--set
 * SECTION.KEY=VALUE]...': runs the component model checks of the paper's
 * section 4 (battery pulse test, supercap charge test, DC/DC step test, NEDC
 * demand calibration) on CONFIG with its overrides, prints one line per check
 * "NAME measured=... expected=... tol=... PASS|FAIL" and exits 0 only when
 * all pass (1 otherwise, 2 on bad input).  With --out, the checks
 * write CSV traces there and gnuplot turns them into PNG plots like the
 * paper's figs 9-13 (skipped, with a note, when gnuplot is missing).
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli_common.h"
#include "cli_util.h"
#include "cmds.h"
#include "verify_run.h"

#define VERIFY_MAX_CHECKS 64

static void print_check(const plant_check *c)
{
    if (c->relative) {
        printf("%s measured=%.6g expected=%.6g tol=%g%% %s%s%s\n", c->name, c->measured,
               c->expected, c->tol * 100.0, c->pass ? "PASS" : "FAIL", c->unit[0] ? " unit=" : "",
               c->unit);
    } else {
        printf("%s measured=%.6g expected=%.6g tol=%g %s%s%s\n", c->name, c->measured, c->expected,
               c->tol, c->pass ? "PASS" : "FAIL", c->unit[0] ? " unit=" : "", c->unit);
    }
}

typedef struct verify_args {
    verify_request rq;
    pmopt_cli_list sets;
} verify_args;

static void verify_init(void *p)
{
    verify_args *a = p;
    a->rq.config_path = "configs/reference.ini";
}

static const pmopt_cli_option verify_table[] = {
    {.name = "CONFIG", .type = PMOPT_OPT_PATH, .flags = PMOPT_OPT_DEFAULT,
     .offset = offsetof(verify_args, rq.config_path),
     .help = "the configuration whose components are checked"},
    PMOPT_CLI_CYCLE_OPTION(verify_args, rq.cycle_path),
    {.name = "--out", .arg = "DIR", .type = PMOPT_OPT_PATH,
     .offset = offsetof(verify_args, rq.out_dir),
     .help = "write CSV traces and PNG plots (gnuplot; figs 9-13) into DIR"},
    PMOPT_CLI_SET_OPTION(verify_args, sets),
};

static int verify_run(void *p)
{
    verify_args *a = p;
    verify_request rq = a->rq;
    rq.sets = a->sets.v;
    rq.n_sets = a->sets.n;
    pmo_err err, note;
    pmo_err_clear(&err);
    pmo_err_clear(&note);
    plant_check items[VERIFY_MAX_CHECKS];
    plant_check_list list = {items, 0, VERIFY_MAX_CHECKS};
    pmo_status st = campaign_verify(&rq, &list, &note, &err);
    if (st != PMO_OK) {
        return pmopt_cli_fail("verify", st, &err);
    }
    size_t failed = 0;
    for (size_t i = 0; i < list.n; ++i) {
        print_check(&list.items[i]);
        failed += !list.items[i].pass;
    }
    printf("verify: %zu checks, %zu passed, %zu failed\n", list.n, list.n - failed, failed);
    if (note.msg[0] != '\0') {
        pmopt_cli_print_message(stderr, "pmopt verify: ", note.msg);
    }
    return failed == 0 ? PMOPT_EXIT_OK : PMOPT_EXIT_FAIL;
}

const pmopt_cli_command pmopt_cmd_verify = {
    .name = "verify",
    .summary = "component model checks against the paper's section 4",
    PMOPT_CLI_TABLE(verify_table),
    .description = "Runs the section-4 model checks (battery pulse test, supercap charge test, "
                   "DC/DC step test, NEDC demand calibration) on the components of CONFIG.",
    .output = "Prints one line per check, 'NAME measured=... expected=... tol=... PASS|FAIL', "
              "then 'verify: N checks, P passed, F failed'.",
    .exit_status = "0 all checks pass, 1 a check failed, 2 bad input.",
    .args_size = sizeof(verify_args),
    .init = verify_init,
    .run = verify_run,
};
