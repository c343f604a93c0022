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

#include "cli_util.h"
#include "cmds.h"
#include "simulate.h"
#include "pm_meta.h"
#include "units.h"

static void simulate_usage(FILE *out)
{
    fprintf(out,
            "usage: pmopt simulate CONFIG [--params FILE.ini] [--fidelity fast|dynamic]\n"
            "                      [--cycle FILE.csv] [--out DIR [--controller-trace]]\n"
            "                      [--format csv|mat] [--charge-balance]\n"
            "                      [--set SECTION.KEY=VALUE]...\n\n"
            "Closed loop of the online controller on the plant and cycle of CONFIG.\n"
            "--params   controller parameter file (default: the built-in non-optimal set,\n"
            "           as in configs/nonoptimal.ini)\n"
            "--fidelity fast (quasi-static converters, default) or dynamic (CVODE, Cuk + PI)\n"
            "--out DIR  write DIR/trace.csv (at 10 Hz) and PNG plots\n"
            "--controller-trace  also DIR/controller.csv: the controller's inputs and requests\n"
            "           at every sample, exact (%%.17g); its first four columns are the inputs of\n"
            "           'pmopt fmu''s controller FMU under their variable names\n"
            "--format mat  also a MAT file beside each CSV (trace.mat, controller.mat)\n"
            "--charge-balance  run the set from 12 initial SoCs (battery 0.45, 0.55, 0.65,\n"
            "           0.75 x supercap 0.5, 0.65, 0.8) in the chosen fidelity, regress fuel on\n"
            "           the stored-energy change (SAE J1711 style) and on its battery and\n"
            "           supercap parts, and print both fits and the points\n"
            "--set      override one key of CONFIG (repeatable), checked as the file is\n\n"
            "Prints key=value lines: fuel_kJ (hydrogen x LHV), h2_g (eq 49), j_fc_kJ (eq 50),\n"
            "de_store_kJ (stored energy end - start; de_bat_kJ, de_sc_kJ its parts),\n"
            "e_total_kJ (J_FC - de_store: what the sources gave), fuel_sustain_kJ (fuel at\n"
            "de_store = 0, with the set's own fast charge balance unless --charge-balance;\n"
            "fuel_sustain_each_kJ: every storage at zero change, from the fit on both parts),\n"
            "e_terminal_kJ (fig 25), the losses\n"
            "(converters, battery, supercap; the supercap's split into its series path and\n"
            "its self-discharge on the fast plant), dsoc_bat, dsoc_sc, penalty, SoC ranges,\n"
            "aging (fc_degradation_pct, Pei et al. 2008; bat_wear_pct, Wang et al. 2011),\n"
            "mode_share.<mode> (share of samples), wall_ms.\n"
            "Exit status: 0 ok, 1 the simulation failed, 2 bad input.\n");
}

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

int pmopt_cmd_simulate(int argc, char **argv)
{
    if (pmopt_cli_wants_help(argc, argv)) {
        simulate_usage(stdout);
        return PMOPT_EXIT_OK;
    }
    const char *config_path = NULL;
    const char *cycle_path = NULL;
    const char *params_path = NULL;
    const char *out_dir = NULL;
    bool want_balance = false;
    bool want_ctrl_trace = false;
    bool want_mat = false;
    pmopt_cli_sets sets = {{NULL}, 0};
    plant_fidelity fidelity = PLANT_FIDELITY_FAST;
    for (int i = 1; i < argc; ++i) {
        const char *value = NULL;
        bool bad = false;
        if (pmopt_cli_set_option(argc, argv, &i, "simulate", &sets, &bad)) {
            if (bad) {
                return PMOPT_EXIT_INPUT;
            }
        } else if (pmopt_cli_option(argc, argv, &i, "--cycle", &value)) {
            if (value == NULL) {
                return pmopt_cli_usage_error("simulate", "--cycle needs a FILE.csv");
            }
            cycle_path = value;
        } else if (pmopt_cli_option(argc, argv, &i, "--params", &value)) {
            if (value == NULL) {
                return pmopt_cli_usage_error("simulate", "--params needs a FILE.ini");
            }
            params_path = value;
        } else if (pmopt_cli_option(argc, argv, &i, "--out", &value)) {
            if (value == NULL) {
                return pmopt_cli_usage_error("simulate", "--out needs a DIR");
            }
            out_dir = value;
        } else if (pmopt_cli_option(argc, argv, &i, "--fidelity", &value)) {
            if (value == NULL || !plant_fidelity_parse(value, &fidelity)) {
                return pmopt_cli_usage_error("simulate", "--fidelity needs fast or dynamic");
            }
        } else if (strcmp(argv[i], "--charge-balance") == 0) {
            want_balance = true;
        } else if (pmopt_cli_format_option(argc, argv, &i, "simulate", &want_mat, &bad)) {
            if (bad) {
                return PMOPT_EXIT_INPUT;
            }
        } else if (strcmp(argv[i], "--controller-trace") == 0) {
            want_ctrl_trace = true;
        } else if (argv[i][0] == '-' && argv[i][1] != '\0') {
            return pmopt_cli_usage_error("simulate", "unknown option '%s'", argv[i]);
        } else if (config_path == NULL) {
            config_path = argv[i];
        } else {
            return pmopt_cli_usage_error("simulate", "unexpected argument '%s'", argv[i]);
        }
    }
    if (config_path == NULL) {
        return pmopt_cli_usage_error("simulate", "missing CONFIG");
    }
    if (want_mat && out_dir == NULL) {
        return pmopt_cli_usage_error("simulate", "--format mat needs --out DIR");
    }
    if (want_ctrl_trace && out_dir == NULL) {
        return pmopt_cli_usage_error("simulate", "--controller-trace needs --out DIR");
    }

    simulate_request rq = {.config_path = config_path,
                           .params_path = params_path,
                           .cycle_path = cycle_path,
                           .out_dir = out_dir,
                           .fidelity = fidelity,
                           .charge_balance = want_balance,
                           .controller_trace = want_ctrl_trace,
                           .mat = want_mat,
                           .sets = sets.v,
                           .n_sets = sets.n};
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
        if (want_ctrl_trace) {
            printf("controller_trace=%s/controller.csv\n", out_dir);
        }
    }
    free(out);
    return PMOPT_EXIT_OK;
}
