/*
 * sweep.c -- the sizing sweep (sweep.h): one campaign per size, the pick
 * and both simulations per size, the CSVs and the plots.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "dp.h"
#include "manifest.h"
#include "overrides.h"
#include "params_io.h"
#include "pmo_io.h"
#include "pmo_util.h"
#include "sweep.h"
#include "units.h"

static int cmp_size(const void *a, const void *b)
{
    size_t x = *(const size_t *)a, y = *(const size_t *)b;
    return (x > y) - (x < y);
}

pmo_status sweep_parse_list(const char *option, const char *text, size_t *out, size_t *n,
                            pmo_err *err)
{
    *n = 0;
    const char *p = text;
    if (*p == '\0') {
        return pmo_fail(err, PMO_ERR_ARG, "%s '' is empty (expected a list like 1,2,4,8)",
                        option);
    }
    for (;;) {
        size_t len = strcspn(p, ",");
        size_t v = 0;
        bool ok = len > 0 && len <= 4;
        for (size_t i = 0; ok && i < len; ++i) {
            ok = p[i] >= '0' && p[i] <= '9';
            v = 10 * v + (size_t)(p[i] - '0');
        }
        if (!ok || v < 1 || v > OVERRIDES_MAX_UNITS) {
            return pmo_fail(err, PMO_ERR_ARG,
                            "%s '%s': item '%.*s' is not an integer in 1..%d (expected a list "
                            "like 1,2,4,8)",
                            option, text, (int)(len > 20 ? 20 : len), p, OVERRIDES_MAX_UNITS);
        }
        for (size_t i = 0; i < *n; ++i) {
            if (out[i] == v) {
                return pmo_fail(err, PMO_ERR_ARG, "%s '%s': %zu appears twice (expected "
                                                  "distinct sizes)",
                                option, text, v);
            }
        }
        if (*n == SWEEP_MAX_LIST) {
            return pmo_fail(err, PMO_ERR_ARG, "%s '%s': more than %d items", option, text,
                            SWEEP_MAX_LIST);
        }
        out[(*n)++] = v;
        p += len;
        if (*p == '\0') {
            break;
        }
        ++p; /* the comma: an empty item after it fails above */
    }
    qsort(out, *n, sizeof *out, cmp_size);
    return PMO_OK;
}


/* ---- one size ---- */

static bool path_exists(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0;
}

/* The DP optimum charge-sustaining from the picked set's own initial SoCs
 * on the size's plant and load (its default grid, the sweep's threads),
 * replayed on the fast plant: the like-with-like bound of a set whose
 * initial SoCs the search chose (a bank held at a lower voltage leaks less
 * through R_2, so the DP from [sim]'s SoCs is no bound for it).  A failure
 * is kept as a message, not the sweep's failure. */
static void sweep_dp_of_pick(const study_env *env, const design *d, size_t threads,
                             sweep_size *z)
{
    bl_problem p = {.plant = &env->cfg.plant,
                    .load = &env->load,
                    .soc_bat_init = d->soc_bat_init,
                    .soc_sc_init = d->soc_sc_init,
                    .objective = BL_OBJECTIVE_H2,
                    .de_store_target_J = 0.0};
    dp_options o;
    dp_options_default(&o);
    o.threads = threads;
    dp_result dr;
    pmo_err e;
    pmo_err_clear(&e);
    if (dp_solve(&p, &o, &dr, &e) == PMO_OK) {
        z->dp_pick_fuel_kJ = dr.fuel_J / PMO_J_PER_KJ;
        z->have_dp_pick = dp_replay(&dr, BL_PLANT_FAST, NULL, NULL, &z->dp_pick, &e) == PMO_OK;
        dp_result_free(&dr);
    }
    if (!z->have_dp_pick) {
        snprintf(z->dp_pick_msg, sizeof z->dp_pick_msg, "%s", e.msg);
    }
}

/* The campaign of size 'z', its pick and both simulations.  PMO_OK also
 * when the front is empty or the rule selects nothing (the size's row is
 * nan then; z->pick_msg says why), and when the campaign was stopped
 * ('*stopped' true). */
static pmo_status sweep_run_size(sweep_result *sc, const sweep_request *srq,
                                 const sweep_hooks *h, sweep_size *z, bool *stopped,
                                 pmo_err *err)
{
    double t0 = pmo_now_s();
    *stopped = false;
    pmopt_config *cfg = malloc(sizeof *cfg);
    study_env *env = malloc(sizeof *env);
    pmo_status st = PMO_OK;
    bool have_env = false;
    if (cfg == NULL || env == NULL) {
        st = pmo_fail(err, PMO_ERR_NOMEM, "sweep: out of memory");
        goto done;
    }
    *cfg = *sc->base;
    if ((st = overrides_apply(cfg, z->overrides, "--sc-parallel/--n-fc", err)) != PMO_OK) {
        goto done;
    }
    if (h != NULL && h->on_size != NULL) {
        h->on_size(z->name, z->overrides, z->dir, h->user);
    }
    optimize_request rq;
    memset(&rq, 0, sizeof rq);
    rq.config_path = sc->config_path;
    rq.config = cfg;
    rq.overrides = z->overrides;
    rq.out_dir = z->dir;
    rq.cycle_path = sc->cycle_path;
    rq.has_pop = srq->has_pop;
    rq.pop = srq->pop;
    rq.has_generations = srq->has_generations;
    rq.generations = srq->generations;
    rq.has_seed = srq->has_seed;
    rq.seed = srq->seed;
    rq.has_threads = srq->has_threads;
    rq.threads = srq->threads;
    rq.benchmarks = srq->benchmarks;
    optimize_summary sum;
    if ((st = campaign_optimize(&rq, h != NULL ? &h->campaign : NULL, &sum, err)) != PMO_OK) {
        goto done;
    }
    if (h != NULL && h->on_campaign != NULL) {
        h->on_campaign(&rq, &sum, h->user);
    }
    if (!sum.complete) {
        *stopped = true;
        goto done;
    }
    z->hv = sum.hv;
    z->evaluations = sum.evaluations;
    z->front_size = sum.front_size;
    z->have_dp = sum.have_dp;
    z->have_ecms = sum.have_ecms;
    z->dp_fuel_kJ = sum.dp_fuel_kJ;
    z->dp_fast = sum.dp_fast;
    z->ecms = sum.ecms;
    z->ecms_s = sum.ecms_s;
    z->ecms_converged = sum.ecms_converged;
    if ((st = study_env_init(env, cfg, sc->cycle_path, err)) != PMO_OK) {
        goto done;
    }
    have_env = true;
    design nonopt;
    study_nonoptimal(env, &nonopt);
    char path[SWEEP_PATH_LEN + 64];
    snprintf(path, sizeof path, "%s/trace_nonopt_%s.csv", sc->out_dir, z->name);
    if ((st = study_simulate(env, &nonopt, path, &z->nonopt, err)) != PMO_OK) {
        char why[PMO_ERR_MSG_LEN];
        snprintf(why, sizeof why, "%s", err->msg); /* not err->msg into itself */
        pmo_fail(err, st, "%s: the non-optimal set failed: %.400s", z->name, why);
        goto done;
    }
    /* the size's charge balance: what converts every fuel figure of this
     * size to zero stored-energy change */
    pmo_err cerr;
    pmo_err_clear(&cerr);
    z->cb_ok = study_charge_balance(env, &nonopt, &z->cb, &cerr) == PMO_OK;
    if (!z->cb_ok) {
        snprintf(z->cb_msg, sizeof z->cb_msg, "%s", cerr.msg);
        if (h != NULL && h->campaign.on_warning != NULL) {
            char text[PMO_ERR_MSG_LEN + 64];
            snprintf(text, sizeof text, "%s: no charge balance: %.400s", z->name, cerr.msg);
            h->campaign.on_warning(text, h->campaign.user);
        }
    }
    const cb_fit *fit = z->cb_ok ? &z->cb.fit[CB_FUEL_KJ] : NULL;
    study_energy_of(&z->nonopt.res, fit, z->e_nonopt);
    pmopt_params_file pf;
    pmopt_pick_result pres;
    pmo_err perr;
    if (pmopt_pick_from_run(z->dir, &sc->pick, &pf, &pres, &perr) != PMO_OK) {
        /* an empty front or a rule that selects nothing: the row stays NaN */
        snprintf(z->pick_msg, sizeof z->pick_msg, "%s", perr.msg);
        if (h != NULL && h->campaign.on_warning != NULL) {
            char text[PMO_ERR_MSG_LEN + 64];
            snprintf(text, sizeof text, "%s: no pick: %.400s", z->name, perr.msg);
            h->campaign.on_warning(text, h->campaign.user);
        }
        goto done;
    }
    z->pick_row = pres.row;
    snprintf(z->pick_by, sizeof z->pick_by, "%s", pres.by);
    snprintf(path, sizeof path, "%s/picked.ini", z->dir);
    if ((st = pmopt_params_write(path, &pf, err)) != PMO_OK) {
        goto done;
    }
    snprintf(path, sizeof path, "%s/trace_%s.csv", sc->out_dir, z->name);
    if ((st = study_simulate(env, &pf.design, path, &z->opt, err)) != PMO_OK) {
        snprintf(z->pick_msg, sizeof z->pick_msg, "simulation failed: %.200s", err->msg);
        pmo_fail(err, st, "%s: the picked set failed: %.400s", z->name, z->pick_msg);
        goto done;
    }
    study_energy_of(&z->opt.res, fit, z->e_opt);
    z->picked = true;
    if (srq->benchmarks) {
        sweep_dp_of_pick(env, &pf.design, srq->has_threads ? srq->threads : 0, z);
        if (!z->have_dp_pick && h != NULL && h->campaign.on_warning != NULL) {
            char text[PMO_ERR_MSG_LEN + 64];
            snprintf(text, sizeof text, "%s: no DP from the picked set's SoCs: %.400s", z->name,
                     z->dp_pick_msg);
            h->campaign.on_warning(text, h->campaign.user);
        }
    }
done:
    z->wall_s = pmo_now_s() - t0;
    if (have_env) {
        study_env_destroy(env);
    }
    free(env);
    free(cfg);
    return st;
}

/* ---- the sweep ---- */

/* Every size checked before anything is written. */
static pmo_status sweep_prepare(sweep_result *sc, const sweep_request *rq, pmo_err *err)
{
    sc->n_sizes = 0;
    /* the sizes set these per size, after the --set overrides */
    pmo_status sst = overrides_refuse_set(sc->base, "supercap.sc_parallel",
                                      "the sweep sets the supercap strings per size",
                                      "--sc-parallel LIST", err);
    if (sst == PMO_OK && sc->fc_given) {
        sst = overrides_refuse_set(sc->base, "fuelcell.n_fc",
                               "the sweep sets the fuel-cell modules per size", "--n-fc LIST",
                               err);
    }
    if (sst != PMO_OK) {
        return sst;
    }
    pmopt_config *probe = malloc(sizeof *probe);
    if (probe == NULL) {
        return pmo_fail(err, PMO_ERR_NOMEM, "sweep: out of memory");
    }
    pmo_status st = PMO_OK;
    for (size_t f = 0; st == PMO_OK && f < (sc->fc_given ? rq->n_fc : 1); ++f) {
        for (size_t s = 0; st == PMO_OK && s < rq->n_sc; ++s) {
            sweep_size *z = &sc->sizes[sc->n_sizes++];
            memset(z, 0, sizeof *z);
            z->sc = rq->sc[s];
            z->fc = sc->fc_given ? rq->fc[f] : sc->base->plant.fc.n_fc;
            z->fc_given = sc->fc_given;
            z->hv = NAN;
            z->pick_row = SIZE_MAX;
            if (sc->fc_given) {
                snprintf(z->name, sizeof z->name, "sc_%zu_fc_%zu", z->sc, z->fc);
                snprintf(z->label, sizeof z->label, "%zu strings, %zu FC", z->sc, z->fc);
            } else {
                snprintf(z->name, sizeof z->name, "sc_%zu", z->sc);
                snprintf(z->label, sizeof z->label, "%zu strings", z->sc);
            }
            overrides_format(z->sc, sc->fc_given ? z->fc : 0, z->overrides,
                                   sizeof z->overrides);
            snprintf(z->dir, sizeof z->dir, "%s/%s", sc->out_dir, z->name);
            *probe = *sc->base;
            st = overrides_apply(probe, z->overrides, "--sc-parallel/--n-fc", err);
            if (st == PMO_OK && path_exists(z->dir)) {
                st = pmo_fail(err, PMO_ERR_ARG, "%s:0: exists already (expected a new --out DIR)",
                              z->dir);
            }
        }
    }
    free(probe);
    char path[SWEEP_PATH_LEN + 64];
    snprintf(path, sizeof path, "%s/sweep.csv", sc->out_dir);
    if (st == PMO_OK && path_exists(path)) {
        st = pmo_fail(err, PMO_ERR_ARG, "%s:0: exists already (expected a new --out DIR)", path);
    }
    if (st == PMO_OK) {
        /* the cycle once, so that a bad --cycle fails before any directory */
        study_env *env = malloc(sizeof *env);
        if (env == NULL) {
            return pmo_fail(err, PMO_ERR_NOMEM, "sweep: out of memory");
        }
        st = study_env_init(env, sc->base, sc->cycle_path, err);
        if (st == PMO_OK) {
            study_env_destroy(env);
        }
        free(env);
        st = pmo_as_input_error(st, err);
    }
    return st;
}

/* What the runs recorded (the budget after the command-line overrides),
 * for the report; "?" where the first size's manifest does not say. */
static void sweep_budget_text(sweep_result *sc)
{
    char man_path[SWEEP_PATH_LEN + 64];
    snprintf(man_path, sizeof man_path, "%s/manifest.ini", sc->sizes[0].dir);
    run_manifest m;
    pmo_err err;
    bool ok = run_manifest_read(man_path, &m, &err) == PMO_OK;
    struct {
        char *dst;
        size_t cap;
        bool has;
        size_t v;
    } nums[4] = {{sc->seed, sizeof sc->seed, ok && m.has_seed, ok ? m.seed : 0},
                 {sc->pop, sizeof sc->pop, ok && m.has_pop, ok ? m.pop : 0},
                 {sc->gens, sizeof sc->gens, ok && m.has_generations, ok ? m.generations : 0},
                 {sc->threads, sizeof sc->threads, ok && m.has_threads, ok ? m.threads : 0}};
    for (size_t k = 0; k < 4; ++k) {
        if (nums[k].has) {
            snprintf(nums[k].dst, nums[k].cap, "%zu", nums[k].v);
        } else {
            snprintf(nums[k].dst, nums[k].cap, "?");
        }
    }
    snprintf(sc->f1, sizeof sc->f1, "%.63s", ok && m.f1[0] != 0 ? m.f1 : "?");
}

pmo_status campaign_sweep(const sweep_request *rq, const sweep_hooks *hooks,
                          sweep_summary *sum, pmo_err *err)
{
    memset(sum, 0, sizeof *sum);
    sweep_result sc;
    memset(&sc, 0, sizeof sc);
    sc.config_path = rq->config_path;
    sc.out_dir = rq->out_dir;
    sc.cycle_path = rq->cycle_path;
    sc.pick = rq->pick;
    sc.base = rq->config;
    sc.fc_given = rq->fc_given;
    sc.unmet_tol_kJ = rq->config->optimize.unmet_tol_kJ;
    sc.sizes = calloc(SWEEP_MAX_SIZES, sizeof *sc.sizes);
    if (sc.sizes == NULL) {
        return pmo_fail(err, PMO_ERR_NOMEM, "sweep: out of memory");
    }
    pmo_status st = sweep_prepare(&sc, rq, err);
    if (st == PMO_OK) {
        st = pmo_mkdir(sc.out_dir, err);
    }
    sum->complete = true;
    for (size_t i = 0; st == PMO_OK && i < sc.n_sizes; ++i) {
        bool stopped = false;
        st = sweep_run_size(&sc, rq, hooks, &sc.sizes[i], &stopped, err);
        if (st == PMO_OK && stopped) {
            sum->complete = false;
            snprintf(sum->stopped_size, sizeof sum->stopped_size, "%s", sc.sizes[i].name);
            break;
        }
    }
    if (st == PMO_OK && sum->complete) {
        sweep_budget_text(&sc);
        if ((st = sweep_csv_write(&sc, err)) == PMO_OK &&
            (st = sweep_nonopt_csv_write(&sc, err)) == PMO_OK) {
            pmo_err note;
            pmo_err_clear(&note);
            sweep_plots(&sc, &note);
            if (!sc.plots && hooks != NULL && hooks->campaign.on_warning != NULL) {
                hooks->campaign.on_warning("plots skipped or incomplete (gnuplot missing or "
                                           "failed); every CSV and script is written",
                                           hooks->campaign.user);
            }
            st = sweep_report(&sc, err);
        }
    }
    sum->n_sizes = sc.n_sizes;
    for (size_t i = 0; i < sc.n_sizes; ++i) {
        sum->picked += sc.sizes[i].picked;
    }
    sum->plots_made = sc.plots;
    free(sc.sizes);
    return st;
}
