/*
 * cmd_ecms.c -- 'pmopt ecms CONFIG --out DIR [options]': the option table of
 * campaign_ecms (campaign/workflows/benchmark.h: the factor shot until the fast
 * plant's run ends at the target, the same controller on the dynamic plant,
 * the files of DIR), run by the driver 'dp' and 'ecms' share
 * (baseline_cli.h).
 */
#include "baseline_cli.h"
#include "cli_common.h"
#include "cli_util.h"
#include "cmds.h"
#include "units.h"

typedef struct ecms_args {
    benchmark_ecms_request rq;
    pmopt_cli_list sets;
    const char *format;
} ecms_args;

static void ecms_init(void *p)
{
    ecms_args *a = p;
    benchmark_inputs_init(&a->rq.in);
    ecms_options_default(&a->rq.opt);
}

static const pmopt_cli_option ecms_table[] = {
    BL_CLI_COMMON_OPTIONS(ecms_args, rq.in, sets),
    {.name = "--decision-s", .arg = "S", .type = PMOPT_OPT_DOUBLE, .flags = PMOPT_OPT_DEFAULT,
     .offset = offsetof(ecms_args, rq.opt.decision_s), .lo = 1e-6, .hi = 1e6,
     .help = "decision period [s], a multiple of [sim] ts_s"},
    {.name = "--gain", .arg = "K", .type = PMOPT_OPT_DOUBLE, .flags = PMOPT_OPT_DEFAULT,
     .offset = offsetof(ecms_args, rq.opt.feedback_gain), .lo = 0.0, .hi = 100.0,
     .help = "stored-energy feedback gain of the factor"},
    {.name = "--tol-kJ", .arg = "T", .type = PMOPT_OPT_DOUBLE, .flags = PMOPT_OPT_DEFAULT,
     .offset = offsetof(ecms_args, rq.opt.de_store_tol_J), .lo = 1e-6, .hi = 1e6,
     .scale = PMO_J_PER_KJ, .help = "accepted |de_store - target| [kJ]"},
    BL_CLI_CONTROLS_OPTIONS(ecms_args, rq.opt.controls),
    PMOPT_CLI_FORMAT_OPTION(ecms_args, format),
};

static int ecms_run(void *p)
{
    ecms_args *a = p;
    return bl_cli_run(NULL, &a->rq, &a->sets, a->format);
}

const pmopt_cli_command pmopt_cmd_ecms = {
    .name = "ecms",
    .summary = "equivalent-consumption controller, factor shot to charge-sustaining",
    PMOPT_CLI_TABLE(ecms_table),
    .description =
        "Equivalent-consumption minimisation (causal): every decision period the fuel-cell and "
        "battery levels that minimise fuel + s x (stored energy drawn), the supercap taking the "
        "rest; s = s0 (1 + K y^3), y the stored-energy shortfall against a ramp to the target; "
        "s0 is shot until the run ends at the target.",
    .output = "Prints key=value lines: set (each override), s (the factor s0), iterations, "
              "converged, h2_g, fuel_kJ, j_fc_kJ, de_store_kJ, e_total_kJ of the fast plant's "
              "run; dyn_* the same controller on the dynamic plant; grid (none), controls, "
              "wall_s, memory_MB, out. Writes DIR/ecms.txt, trace.csv and ecms.png/.svg.",
    .exit_status = "0 ok, 1 the factor did not reach the target within the tolerance or a run "
                   "failed, 2 bad input.",
    .args_size = sizeof(ecms_args),
    .init = ecms_init,
    .run = ecms_run,
};
