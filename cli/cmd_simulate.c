/*
 * cmd_simulate.c -- 'pmopt simulate CONFIG [--params FILE] [--fidelity
 * fast|dynamic] [--cycle FILE.csv] [--out DIR]': the closed loop of the
 * controller (default: the built-in non-optimal parameter set, or FILE) on
 * the configured plant and cycle.  Prints the summary as key=value lines;
 * with --out also a per-sample trace CSV and plots like the paper's figs 20a,
 * 23 and 24.
 */
#include <inttypes.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli_common.h"
#include "cli_util.h"
#include "cmds.h"
#include "simulate.h"
#include "pm_meta.h"
#include "units.h"

static void print_fit(const char *suffix, const char *unit, const cb_fit *f,
                      const cb_fit_each *fe)
{
    printf("slope%s=%.9g\nintercept_%s=%.6f\nr2%s=%.6f\n", suffix, f->slope, unit, f->intercept,
           suffix, f->r2);
    printf("slope_bat%s=%.9g\nslope_sc%s=%.9g\nintercept_each_%s=%.6f\nr2_each%s=%.6f\n", suffix,
           fe->slope_bat, suffix, fe->slope_sc, unit, fe->intercept, suffix, fe->r2);
}

static void print_result(const simulate_result *out, plant_fidelity fidelity, bool cb_points)
{
    const sim_result *r = &out->res;
    const double kJ = PMO_J_PER_KJ;
    printf("config=%s\nconfig_hash=%016" PRIx64 "\nparams=%s\nfidelity=%s\n", out->cfg.meta.name,
           out->cfg.content_hash, out->pf.provenance, plant_fidelity_name(fidelity));
    for (size_t k = 0; k < out->cfg.n_sets; ++k) {
        printf("set=%s\n", out->cfg.sets[k]);
    }
    printf("fuel_kJ=%.6f\nh2_g=%.6f\nj_fc_kJ=%.6f\n", r->fuel_J / kJ, r->h2_kg * 1e3,
           r->j_fc_J / kJ);
    printf("de_store_kJ=%.6f\nde_bat_kJ=%.6f\nde_sc_kJ=%.6f\n", r->de_store_J / kJ,
           r->de_bat_J / kJ, r->de_sc_J / kJ);
    printf("e_total_kJ=%.6f\nfuel_sustain_kJ=%.6f\nfuel_sustain_each_kJ=%.6f\n",
           r->e_total_J / kJ, out->fuel_sustain_kJ, out->fuel_sustain_each_kJ);
    printf("e_terminal_kJ=%.6f\ne_bat_kJ=%.6f\ne_sc_kJ=%.6f\n", r->e_terminal_J / kJ,
           r->e_bat_J / kJ, r->e_sc_J / kJ);
    printf("e_demand_kJ=%.6f\ne_load_kJ=%.6f\nunmet_kJ=%.6f\n", r->e_demand_J / kJ,
           r->e_load_J / kJ, r->e_unmet_J / kJ);
    printf("e_loss_dcdc_kJ=%.6f\ne_loss_bat_kJ=%.6f\ne_loss_sc_kJ=%.6f\n", r->e_loss_dcdc_J / kJ,
           r->e_loss_bat_J / kJ, r->e_loss_sc_J / kJ);
    if (fidelity == PLANT_FIDELITY_FAST) {
        printf("e_loss_sc_series_kJ=%.6f\ne_loss_sc_leak_kJ=%.6f\n", r->e_loss_sc_series_J / kJ,
               r->e_loss_sc_leak_J / kJ);
    }
    printf("dsoc_bat=%.9f\ndsoc_sc=%.9f\npenalty=%.9f\n", r->dsoc_bat, r->dsoc_sc, r->penalty);
    printf("soc_bat_min=%.6f\nsoc_bat_max=%.6f\nsoc_sc_min=%.6f\nsoc_sc_max=%.6f\n",
           r->soc_bat_min, r->soc_bat_max, r->soc_sc_min, r->soc_sc_max);
    if (fidelity == PLANT_FIDELITY_DYNAMIC) {
        printf("bus_dev_max_frac=%.6g\ncvode_steps=%ld\ncvode_rhs=%ld\n", r->bus_dev_max_frac,
               r->cvode_steps, r->cvode_rhs);
    }
    printf("i_bat_rms_A=%.4f\ni_bat_max_A=%.4f\ndi_fc_max_Aps=%.4f\nfc_time_at_max_s=%.2f\n",
           r->i_bat_rms_A, r->i_bat_max_A, r->di_fc_max_Aps, r->fc_time_at_max_s);
    printf("fc_degradation_pct=%.9g\nfc_load_cycles=%.6f\nfc_starts=%.0f\nfc_t_idle_s=%.2f\n"
           "fc_t_high_s=%.2f\n",
           r->fc_degradation_pct, r->fc_load_cycles, r->fc_starts, r->fc_t_idle_s,
           r->fc_t_high_s);
    printf("bat_wear_pct=%.9g\nbat_throughput_Ah=%.6f\nbat_c_rate=%.6f\n", r->bat_wear_pct,
           r->bat_throughput_Ah, r->bat_c_rate);
    for (size_t m = 0; m < PM_N_MODES; ++m) {
        const pm_mode_info *mi = pm_mode_describe((pm_mode)(m + 1));
        printf("mode_share.%s=%.6f\n", mi != NULL ? mi->name : "?",
               r->samples > 0 ? (double)r->mode_samples[m] / (double)r->samples : 0.0);
    }
    printf("mode_switches=%zu\nsamples=%zu\nwall_ms=%.1f\n", r->mode_switches, r->samples,
           r->wall_ms);
    const charge_balance *cb = &out->cb;
    printf("charge_balance_fidelity=%s\n", plant_fidelity_name(out->cb_fidelity));
    if (cb_points) {
        print_fit("", "fuel_kJ", &cb->fit[CB_FUEL_KJ], &cb->fit_each[CB_FUEL_KJ]);
        print_fit("_h2", "h2_g", &cb->fit[CB_H2_G], &cb->fit_each[CB_H2_G]);
        print_fit("_j_fc", "j_fc_kJ", &cb->fit[CB_J_FC_KJ], &cb->fit_each[CB_J_FC_KJ]);
        printf("points=%zu\npoint_columns=soc_bat_init soc_sc_init de_store_kJ fuel_kJ h2_g "
               "j_fc_kJ de_bat_kJ de_sc_kJ\n",
               cb->n);
        for (size_t i = 0; i < cb->n; ++i) {
            const cb_point *p = &cb->pts[i];
            printf("point_%zu=%.2f %.2f %.6f %.6f %.6f %.6f %.6f %.6f\n", i + 1, p->soc_bat_init,
                   p->soc_sc_init, p->de_store_kJ, p->y[CB_FUEL_KJ], p->y[CB_H2_G],
                   p->y[CB_J_FC_KJ], p->de_bat_kJ, p->de_sc_kJ);
        }
    } else {
        printf("sustain_slope=%.9g\nsustain_r2=%.6f\n", cb->fit[CB_FUEL_KJ].slope,
               cb->fit[CB_FUEL_KJ].r2);
    }
}

typedef struct simulate_args {
    simulate_request rq;
    const char *fidelity;
    const char *format;
    pmopt_cli_list sets;
} simulate_args;

static const char *fidelity_at(size_t i)
{
    return i <= PLANT_FIDELITY_DYNAMIC ? plant_fidelity_name((plant_fidelity)i) : NULL;
}

static const pmopt_cli_option simulate_table[] = {
    PMOPT_CLI_CONFIG_ARG(simulate_args, rq.config_path),
    {.name = "--params", .arg = "FILE.ini", .type = PMOPT_OPT_PATH,
     .offset = offsetof(simulate_args, rq.params_path),
     .default_text = "the built-in non-optimal set, as in configs/nonoptimal.ini",
     .help = "the controller parameter file"},
    {.name = "--fidelity", .type = PMOPT_OPT_ENUM,
     .offset = offsetof(simulate_args, fidelity), .choice_at = fidelity_at,
     .default_text = "fast",
     .help = "fast (quasi-static converters) or dynamic (CVODE, Cuk + PI)"},
    PMOPT_CLI_CYCLE_OPTION(simulate_args, rq.cycle_path),
    {.name = "--out", .arg = "DIR", .type = PMOPT_OPT_PATH,
     .offset = offsetof(simulate_args, rq.out_dir),
     .help = "write DIR/trace.csv (at 10 Hz) and PNG plots"},
    {.name = "--controller-trace", .type = PMOPT_OPT_FLAG,
     .offset = offsetof(simulate_args, rq.controller_trace),
     .help = "with --out: also DIR/controller.csv, the controller's inputs and requests at every "
             "sample, exact (%.17g); its first four columns are the inputs of 'pmopt fmu''s "
             "controller FMU under their variable names, the last the cycle's speed"},
    PMOPT_CLI_FORMAT_OPTION(simulate_args, format),
    {.name = "--charge-balance", .type = PMOPT_OPT_FLAG,
     .offset = offsetof(simulate_args, rq.charge_balance),
     .help = "run the set from 12 initial SoCs (battery 0.45, 0.55, 0.65, 0.75 x supercap 0.5, "
             "0.65, 0.8) in the chosen fidelity, regress fuel on the stored-energy change (SAE "
             "J1711 style) and on its battery and supercap parts, and print both fits and the "
             "points"},
    PMOPT_CLI_SET_OPTION(simulate_args, sets),
};

static int simulate_run(void *p)
{
    simulate_args *a = p;
    simulate_request rq = a->rq;
    rq.sets = a->sets.v;
    rq.n_sets = a->sets.n;
    rq.fidelity = PLANT_FIDELITY_FAST;
    if (a->fidelity != NULL && !plant_fidelity_parse(a->fidelity, &rq.fidelity)) {
        return pmopt_cli_usage_error("simulate", "--fidelity '%s' (expected fast or dynamic)",
                                     a->fidelity);
    }
    rq.mat = PMOPT_CLI_WANTS_MAT(a->format);
    if ((rq.mat || rq.controller_trace) && rq.out_dir == NULL) {
        return pmopt_cli_usage_error("simulate", "%s needs --out DIR",
                                     rq.mat ? "--format mat" : "--controller-trace");
    }
    plant_fidelity fidelity = rq.fidelity;
    bool want_balance = rq.charge_balance;
    const char *out_dir = rq.out_dir;
    simulate_result *out = malloc(sizeof *out);
    if (out == NULL) {
        fprintf(stderr, "pmopt simulate: out of memory\n");
        return PMOPT_EXIT_FAIL;
    }
    pmo_err err;
    pmo_err_clear(&err);
    pmo_status st = campaign_simulate(&rq, out, &err);
    if (st != PMO_OK) {
        free(out);
        return pmopt_cli_fail("simulate", st, &err);
    }
    print_result(out, fidelity, want_balance);
    if (out_dir != NULL) {
        if (!out->plot_made) {
            fprintf(stderr, "pmopt simulate: %s\n", out->plot_note);
        }
        printf("trace=%s/trace.csv\n", out_dir);
        if (rq.controller_trace) {
            printf("controller_trace=%s/controller.csv\n", out_dir);
        }
    }
    free(out);
    return PMOPT_EXIT_OK;
}

const pmopt_cli_command pmopt_cmd_simulate = {
    .name = "simulate",
    .summary = "closed loop of the online controller on plant and cycle",
    PMOPT_CLI_TABLE(simulate_table),
    .description = "The closed loop of the online controller on the plant and cycle of CONFIG.",
    .output =
        "Prints key=value lines: fuel_kJ (hydrogen x LHV), h2_g (eq 49), j_fc_kJ (eq 50), "
        "de_store_kJ (stored energy end - start; de_bat_kJ, de_sc_kJ its parts), e_total_kJ "
        "(J_FC - de_store: what the sources gave), fuel_sustain_kJ (fuel at de_store = 0, with "
        "the set's own fast charge balance unless --charge-balance; fuel_sustain_each_kJ: every "
        "storage at zero change, from the fit on both parts), e_terminal_kJ (fig 25), the losses "
        "(converters, battery, supercap; the supercap's split into its series path and its "
        "self-discharge on the fast plant), dsoc_bat, dsoc_sc, penalty, SoC ranges, aging "
        "(fc_degradation_pct, Pei et al. 2008; bat_wear_pct, Wang et al. 2011), "
        "mode_share.<mode> (share of samples), wall_ms.",
    .exit_status = "0 ok, 1 the simulation failed, 2 bad input.",
    .args_size = sizeof(simulate_args),
    .run = simulate_run,
};
