/*
 * optimize.c -- one campaign with its run directory (optimize.h).
 */
#define _POSIX_C_SOURCE 200809L
#include "optimize.h"
#include "mat_io.h"

#include <inttypes.h>
#include <stdarg.h>
#include <math.h>
#include <omp.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "campaign.h"
#include "cfg.h"
#include "convergence.h"
#include "dp.h"
#include "ecms.h"
#include "front_io.h"
#include "manifest.h"
#include "front.h"
#include "optimize_report.h"
#include "pick.h"
#include "seeds.h"
#include "pmo_io.h"
#include "pmo_util.h"
#include "pmo_version.h"
#include "units.h"

#define OPTIMIZE_VERSION_TEXT PMOPT_VERSION

#if defined(__GNUC__)
__attribute__((format(printf, 3, 4)))
#endif
static void tell(const optimize_hooks *h, bool warning, const char *fmt, ...)
{
    void (*fn)(const char *, void *) = NULL;
    if (h != NULL) {
        fn = warning ? h->on_warning : h->on_note;
    }
    if (fn == NULL) {
        return;
    }
    char text[PMO_ERR_MSG_LEN + 64];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(text, sizeof text, fmt, ap);
    va_end(ap);
    fn(text, h->user);
}

static bool stop_requested(const optimize_hooks *h)
{
    return h != NULL && h->stop != NULL && *h->stop != 0;
}

/* ---- the manifest of this run ---- */

static void manifest_of(const pmopt_config *cfg, const campaign *c, const char *overrides,
                        const char *cycle_path, const pmopt_optimize *o, size_t n_threads,
                        run_manifest *m)
{
    run_manifest_init(m);
    snprintf(m->config, sizeof m->config, "%s", cfg->meta.name);
    snprintf(m->config_file, sizeof m->config_file, "%s", "config.ini");
    m->has_config_hash = true;
    m->config_hash = cfg->content_hash;
    snprintf(m->pmopt_version, sizeof m->pmopt_version, "%s", OPTIMIZE_VERSION_TEXT);
    m->has_seed = m->has_pop = m->has_generations = m->has_generation = m->has_threads = true;
    m->seed = o->seed;
    m->pop = o->pop;
    m->generations = o->generations;
    m->threads = n_threads;
    m->has_evaluations = m->has_failures = m->has_dyn = m->has_wall_s = true;
    snprintf(m->status, sizeof m->status, "%s", "running");
    snprintf(m->f1, sizeof m->f1, "%s", campaign_obj_name(c, 0));
    m->has_n_obj = m->has_n_free_vars = true;
    m->n_obj = c->n_obj;
    m->n_free_vars = c->vars.n_free;
    snprintf(m->overrides, sizeof m->overrides, "%s",
             overrides != NULL && overrides[0] != '\0' ? overrides : "none");
    snprintf(m->cycle, sizeof m->cycle, "%s", cycle_path != NULL ? cycle_path : "config");
    m->n_hv_ref = c->n_obj;
    for (size_t k = 0; k < c->n_obj; ++k) {
        m->hv_ref[k] = c->hv_ref[k];
    }
    m->settings = c->base.ctrl;
    m->n_sets = cfg->n_sets;
    for (size_t k = 0; k < cfg->n_sets && k < RUN_MANIFEST_MAX_SETS; ++k) {
        snprintf(m->sets[k], sizeof m->sets[k], "%s", cfg->sets[k]);
    }
    snprintf(m->formulation, sizeof m->formulation, "%s", cfg->objective.formulation);
    snprintf(m->sustain, sizeof m->sustain, "%s", cfg->objective.sustain);
    snprintf(m->f2, sizeof m->f2, "%s", campaign_obj_name(c, 1));
    m->has_sustain_tol = true;
    m->sustain_tol_kJ = c->sustain_tol_kJ;
    m->demand_kJ = c->demand_kJ;
}

/* The charge balance and seeds into the manifest. */
static void manifest_refs(const campaign *c, const optimize_refs *refs, run_manifest *m)
{
    const cb_fit *fit = &refs->cb.fit[refs->f1_quantity];
    m->has_charge_balance = refs->cb.n > 0;
    snprintf(m->sustain_quantity, sizeof m->sustain_quantity, "%s",
             cb_quantity_name(refs->f1_quantity));
    m->sustain_slope = fit->slope;
    m->sustain_intercept = fit->intercept;
    m->sustain_r2 = fit->r2;
    m->sustain_points = refs->cb.n;
    m->nonopt_f1 = cb_quantity_of(&c->nonopt, refs->f1_quantity);
    m->nonopt_de_store_kJ = c->nonopt.de_store_J / PMO_J_PER_KJ;
    m->nonopt_f1_sustain = fit->intercept;
    const cb_fit_each *fe = &refs->cb.fit_each[refs->f1_quantity];
    m->has_charge_balance_each = refs->cb.have_each;
    m->sustain_slope_bat = fe->slope_bat;
    m->sustain_slope_sc = fe->slope_sc;
    m->sustain_intercept_each = fe->intercept;
    m->sustain_r2_each = fe->r2;
    m->has_seeds = true;
    m->seed_nonoptimal = c->cfg->optimize.seed_nonoptimal;
    m->seeds = refs->n_seeds;
    m->fix_unvisited = c->cfg->optimize.fix_unvisited;
    size_t w = 0;
    m->fixed_modes[0] = '\0';
    for (size_t k = 0; k < PM_N_MODES; ++k) {
        if (refs->fixed_modes[k]) {
            pmo_appendf(m->fixed_modes, sizeof m->fixed_modes, &w, "%s%zu", w > 0 ? ", " : "",
                        k + 1);
        }
    }
    if (w == 0) {
        snprintf(m->fixed_modes, sizeof m->fixed_modes, "none");
    }
}

/* A resume must continue the same campaign: the config the run was started
 * with, the same overrides and the same seed and population. */
static pmo_status check_resume(const char *man_path, const run_manifest *mc,
                               const pmopt_config *cfg, const char *config_path,
                               const char *out_dir, const char *overrides,
                               const optimize_request *rq, pmopt_optimize *o, pmo_err *err)
{
    if (!mc->has_config_hash || !mc->has_seed || !mc->has_pop || !mc->has_generations) {
        return pmo_fail(err, PMO_ERR_PARSE,
                        "%s:1: no config_hash, seed, pop or generations in [run] (expected a "
                        "manifest written by pmopt optimize)",
                        man_path);
    }
    if (mc->config_hash != cfg->content_hash) {
        return pmo_fail(err, PMO_ERR_PARSE,
                        "%s:%zu: config_hash %016" PRIx64 " differs from %s's %016" PRIx64
                        " (expected the config the run was started with, e.g. %s/config.ini)",
                        man_path, cfg_find_line_in_file(man_path, "run", "config_hash"),
                        mc->config_hash, config_path, cfg->content_hash, out_dir);
    }
    const char *ov = overrides != NULL && overrides[0] != '\0' ? overrides : "none";
    if (mc->overrides[0] != '\0' && strcmp(ov, mc->overrides) != 0) {
        return pmo_fail(err, PMO_ERR_PARSE,
                        "%s:%zu: overrides %s differ from this run's %s (expected the same "
                        "campaign)",
                        man_path, cfg_find_line_in_file(man_path, "run", "overrides"),
                        mc->overrides, ov);
    }
    bool same_sets = mc->n_sets == cfg->n_sets;
    for (size_t k = 0; same_sets && k < cfg->n_sets; ++k) {
        same_sets = strcmp(mc->sets[k], cfg->sets[k]) == 0;
    }
    if (!same_sets) {
        return pmo_fail(err, PMO_ERR_ARG,
                        "--set: %zu overrides%s%s differ from the run's %zu%s%s in %s (expected "
                        "the same --set options in the same order)",
                        cfg->n_sets, cfg->n_sets > 0 ? ", first " : "",
                        cfg->n_sets > 0 ? cfg->sets[0] : "", mc->n_sets,
                        mc->n_sets > 0 ? ", first " : "", mc->n_sets > 0 ? mc->sets[0] : "",
                        man_path);
    }
    if (rq->n_seed_params > 0) {
        return pmo_fail(err, PMO_ERR_ARG,
                        "--seed-params: not with --resume (the run's seeds are in its "
                        "seeds.csv)");
    }
    if (rq->has_seed && rq->seed != mc->seed) {
        return pmo_fail(err, PMO_ERR_ARG,
                        "--seed: %zu differs from the run's seed %zu in %s (expected the same "
                        "seed, or no --seed with --resume)",
                        rq->seed, mc->seed, man_path);
    }
    if (rq->has_pop && rq->pop != mc->pop) {
        return pmo_fail(err, PMO_ERR_ARG,
                        "--pop: %zu differs from the run's pop %zu in %s (expected the same "
                        "population, or no --pop with --resume)",
                        rq->pop, mc->pop, man_path);
    }
    /* the run's own budget, unless the command line extends it */
    o->seed = mc->seed;
    o->pop = mc->pop;
    if (!rq->has_generations) {
        o->generations = mc->generations;
    }
    return PMO_OK;
}

/* ---- benchmarks ---- */

/* The DP optimum and ECMS of the campaign's plant and cycle, charge-
 * sustaining from [sim]'s SoCs.  A failure is told as a warning. */
static void run_benchmarks(const campaign *c, size_t n_threads, const optimize_hooks *hooks,
                           optimize_refs *refs)
{
    const pmopt_config *cfg = c->cfg;
    bl_problem p = {.plant = &cfg->plant,
                    .load = &c->load,
                    .soc_bat_init = cfg->sim.soc_bat_init_frac,
                    .soc_sc_init = cfg->sim.soc_sc_init_frac,
                    .objective = c->f1 == CAMPAIGN_F1_J_FC ? BL_OBJECTIVE_J_FC : BL_OBJECTIVE_H2,
                    .de_store_target_J = 0.0};
    dp_options o;
    dp_options_default(&o);
    o.threads = n_threads;
    dp_result dr;
    pmo_err e;
    pmo_err_clear(&e);
    tell(hooks, false, "benchmarks: the DP optimum (%zu x %zu grid) and ECMS", o.n_soc_bat,
         o.n_soc_sc);
    if (dp_solve(&p, &o, &dr, &e) == PMO_OK) {
        bl_run_result model = {0};
        model.h2_kg = dr.h2_kg;
        model.fuel_J = dr.fuel_J;
        model.j_fc_J = dr.j_fc_J;
        refs->dp_model_f1 = campaign_bl_f1(c, &model);
        refs->dp_model_fuel_J = dr.fuel_J;
        refs->dp_wall_s = dr.wall_s;
        refs->have_dp = dp_replay(&dr, BL_PLANT_FAST, NULL, NULL, &refs->dp_fast, &e) == PMO_OK;
        dp_result_free(&dr);
    }
    if (!refs->have_dp) {
        tell(hooks, true, "the DP benchmark failed: %s", e.msg);
    }
    ecms_options eo;
    ecms_options_default(&eo);
    ecms_result er;
    pmo_err_clear(&e);
    if (ecms_solve(&p, &eo, &er, &e) == PMO_OK) {
        refs->have_ecms = true;
        refs->ecms = er.run;
        refs->ecms_s = er.s;
        refs->ecms_converged = er.converged;
    } else {
        tell(hooks, true, "the ECMS benchmark failed: %s", e.msg);
    }
}

/* ---- seeds ---- */

/* The seeds of a new run: the non-optimal set unless seed_nonoptimal is
 * off, then every --seed-params file (its settings those of 'base'). */
static pmo_status seeds_collect(const optimize_request *rq, const campaign *c, design **out,
                                size_t *n, pmo_err *err)
{
    size_t cap = 1 + rq->n_seed_params;
    design *d = calloc(cap, sizeof *d);
    if (d == NULL) {
        return pmo_fail(err, PMO_ERR_NOMEM, "seeds: out of memory");
    }
    size_t k = 0;
    if (c->cfg->optimize.seed_nonoptimal) {
        d[k++] = c->base;
    }
    for (size_t i = 0; i < rq->n_seed_params; ++i) {
        pmopt_params_file pf;
        pmo_status st = pmopt_params_load_for(rq->seed_params[i], c->base.ctrl.ts_s, &pf, err);
        if (st != PMO_OK) {
            free(d);
            return st;
        }
        d[k++] = pf.design;
    }
    *out = d;
    *n = k;
    return PMO_OK;
}

/* ---- per generation ---- */

typedef struct progress_ctx {
    const nsga2_run *run;
    const campaign *c;
    conv_log *log;
    const char *conv_path;
    const char *ckpt_path;
    const char *const *obj_names;
    size_t generations;
    double t0_s;
    const optimize_hooks *hooks;
    pmo_status status;
    pmo_err err;
} progress_ctx;

static int on_generation(const nsga2_progress *p, void *user)
{
    progress_ctx *pc = user;
    conv_row row;
    if (pc->status == PMO_OK) {
        pc->status = conv_compute(pc->run, pc->c->n_obj, pc->c->hv_ref, &row, &pc->err);
    }
    if (pc->status == PMO_OK) {
        pc->status = conv_push(pc->log, &row, &pc->err);
    }
    if (pc->status == PMO_OK) {
        pc->status = conv_write(pc->conv_path, pc->log, pc->c->n_obj, pc->obj_names, &pc->err);
    }
    /* the checkpoint after the log: a run killed between the two resumes from
     * the previous generation and recomputes this row identically */
    if (pc->status == PMO_OK) {
        pc->status = nsga2_checkpoint_save(pc->run, pc->ckpt_path, &pc->err);
    }
    if (pc->status == PMO_OK && pc->hooks != NULL && pc->hooks->on_generation != NULL) {
        optimize_progress op = {row.generation, pc->generations, row.evaluations, row.feasible,
                                row.front_size, row.hv, p->evals_per_s,
                                pmo_now_s() - pc->t0_s};
        pc->hooks->on_generation(&op, pc->hooks->user);
    }
    return pc->status != PMO_OK || stop_requested(pc->hooks);
}

/* ---- the campaign ---- */

typedef struct optimize_state {
    pmopt_config *cfg;
    campaign c;
    bool have_campaign;
    cycle cyc;
    bool have_cycle;
    nsga2_run *run;
    conv_log log;
    optimize_front front;
    optimize_refs refs;
    design *seeds;
    size_t n_seeds;
    double *seed_x;
    double *table_values;
    pmopt_front *table;
    int lock_fd;
    const optimize_evaluator *evaluator; /* begun: 'end' is due */
    char manifest_path[RUNDIR_PATH_LEN], ckpt_path[RUNDIR_PATH_LEN];
    char front_path[RUNDIR_PATH_LEN], config_copy[RUNDIR_PATH_LEN];
    char conv_path[RUNDIR_PATH_LEN], report_path[RUNDIR_PATH_LEN];
    char seeds_path[RUNDIR_PATH_LEN];
} optimize_state;

static void state_free(optimize_state *s)
{
    if (s->evaluator != NULL && s->evaluator->end != NULL) {
        s->evaluator->end(s->evaluator->user);
    }
    rundir_unlock(s->lock_fd);
    nsga2_destroy(s->run);
    free(s->front.rows);
    free(s->seeds);
    free(s->seed_x);
    free(s->table_values);
    free(s->table);
    conv_free(&s->log);
    if (s->have_campaign) {
        campaign_destroy(&s->c);
    }
    if (s->have_cycle) {
        cycle_free(&s->cyc);
    }
    free(s->cfg);
}

static pmo_status paths_of(optimize_state *s, const char *out_dir, pmo_err *err)
{
    bool ok = rundir_path(s->manifest_path, sizeof s->manifest_path, out_dir, "manifest.ini") &&
              rundir_path(s->ckpt_path, sizeof s->ckpt_path, out_dir, "checkpoint") &&
              rundir_path(s->front_path, sizeof s->front_path, out_dir, "front.csv") &&
              rundir_path(s->config_copy, sizeof s->config_copy, out_dir, "config.ini") &&
              rundir_path(s->conv_path, sizeof s->conv_path, out_dir, "convergence.csv") &&
              rundir_path(s->report_path, sizeof s->report_path, out_dir, "report.md") &&
              rundir_path(s->seeds_path, sizeof s->seeds_path, out_dir, "seeds.csv");
    return ok ? PMO_OK
              : pmo_fail(err, PMO_ERR_ARG, "--out: '%.100s...' is too long (expected a path of "
                                           "at most %d characters)",
                         out_dir, RUNDIR_PATH_LEN - 40);
}

pmo_status campaign_optimize(const optimize_request *rq, const optimize_hooks *hooks,
                             optimize_summary *sum, pmo_err *err)
{
    memset(sum, 0, sizeof *sum);
    sum->knee_row = SIZE_MAX;
    sum->sustain_row = SIZE_MAX;
    sum->dp_f1 = sum->dp_fast_f1 = sum->ecms_f1 = NAN;
    sum->best_f1 = sum->best_f2 = sum->hv = NAN;
    optimize_state s;
    memset(&s, 0, sizeof s);
    s.lock_fd = -1;
    const char *out_dir = rq->out_dir;
    pmo_status st = paths_of(&s, out_dir, err);
    s.cfg = malloc(sizeof *s.cfg);
    if (st == PMO_OK && s.cfg == NULL) {
        st = pmo_fail(err, PMO_ERR_NOMEM, "optimize: out of memory");
    }
    if (st != PMO_OK) {
        goto done;
    }
    if (rq->config != NULL) {
        *s.cfg = *rq->config;
    } else if ((st = pmopt_config_load_set(rq->config_path, rq->sets, rq->n_sets, s.cfg, err)) !=
               PMO_OK) {
        goto done;
    }
    pmopt_optimize *o = &s.cfg->optimize;
    if (rq->has_pop) {
        o->pop = rq->pop;
    }
    if (rq->has_generations) {
        o->generations = rq->generations;
    }
    if (rq->has_seed) {
        o->seed = rq->seed;
    }
    if (rq->has_threads) {
        o->threads = rq->threads;
    }
    if (o->pop < 4 || o->pop % 2 != 0) {
        st = pmo_fail(err, PMO_ERR_ARG, "--pop: %zu (expected an even number >= 4)", o->pop);
        goto done;
    }
    size_t n_threads = o->threads > 0 ? o->threads : (size_t)omp_get_max_threads();

    run_manifest mc;
    if (rq->resume) {
        if ((st = run_manifest_read(s.manifest_path, &mc, err)) != PMO_OK ||
            (st = check_resume(s.manifest_path, &mc, s.cfg, rq->config_path, out_dir,
                               rq->overrides, rq, o, err)) != PMO_OK) {
            goto done;
        }
    } else if (rundir_holds_run(out_dir)) {
        st = pmo_fail(err, PMO_ERR_ARG, "%s:0: holds a run already (expected a new directory, or "
                                        "--resume to continue it)",
                      out_dir);
        goto done;
    } else if ((st = rundir_check_new(out_dir, err)) != PMO_OK) {
        goto done;
    }
    if (rq->cycle_path != NULL && (strlen(rq->cycle_path) > RUN_MANIFEST_CYCLE_MAX ||
                                   rq->cycle_path[0] == ';' || rq->cycle_path[0] == '#')) {
        st = pmo_fail(err, PMO_ERR_ARG,
                      "--cycle: path of %zu characters or starting with a comment character "
                      "(expected at most %d characters, recorded in manifest.ini)",
                      strlen(rq->cycle_path), RUN_MANIFEST_CYCLE_MAX);
        goto done;
    }
    if ((st = pmopt_config_load_cycle(s.cfg, rq->cycle_path, &s.cyc, err)) != PMO_OK) {
        st = pmo_as_input_error(st, err);
        goto done;
    }
    s.have_cycle = true;
    if (rq->resume && mc.has_cycle_hash && mc.cycle_hash != cycle_content_hash(&s.cyc)) {
        st = pmo_fail(err, PMO_ERR_PARSE,
                      "%s:%zu: cycle_hash %016" PRIx64 " differs from this cycle's %016" PRIx64
                      " (expected the cycle the run was started with: cycle = %s)",
                      s.manifest_path, cfg_find_line_in_file(s.manifest_path, "run", "cycle_hash"),
                      mc.cycle_hash, cycle_content_hash(&s.cyc), mc.cycle);
        goto done;
    }
    if ((st = campaign_create(&s.c, s.cfg, &s.cyc, n_threads, err)) != PMO_OK) {
        goto done;
    }
    s.have_campaign = true;
    /* the seeds (a resume reads the run's own) and the rows they fix */
    if (rq->resume) {
        st = seeds_read(s.seeds_path, &s.c.base, &s.seeds, &s.n_seeds, err);
    } else {
        st = seeds_collect(rq, &s.c, &s.seeds, &s.n_seeds, err);
    }
    if (st != PMO_OK) {
        goto done;
    }
    if (s.n_seeds > o->pop) {
        st = pmo_fail(err, PMO_ERR_ARG, "--seed-params: %zu seeds for a population of %zu "
                                        "(expected at most pop)",
                      s.n_seeds, o->pop);
        goto done;
    }
    s.refs.n_seeds = s.n_seeds;
    if (s.cfg->optimize.fix_unvisited &&
        (st = campaign_fix_unvisited(&s.c, s.n_seeds > 0 ? &s.seeds[0] : &s.c.base,
                                     s.refs.fixed_modes, &s.refs.n_fixed_modes, err)) != PMO_OK) {
        goto done;
    }
    s.seed_x = malloc((s.n_seeds > 0 ? s.n_seeds : 1) * DESIGN_N_VEC * sizeof *s.seed_x);
    if (s.seed_x == NULL) {
        st = pmo_fail(err, PMO_ERR_NOMEM, "optimize: out of memory");
        goto done;
    }
    for (size_t k = 0; k < s.n_seeds; ++k) {
        s.refs.n_clamped += campaign_seed(&s.c, &s.seeds[k], s.seed_x + k * s.c.vars.n_free);
    }
    /* the non-optimal set's charge balance: the slope that corrects every row */
    s.refs.f1_quantity = campaign_f1_quantity(&s.c);
    {
        pmo_err cerr;
        pmo_err_clear(&cerr);
        if (charge_balance_run(&s.c.setup, &s.c.base, PLANT_FIDELITY_FAST, &s.c.ws[0],
                               &s.refs.cb, &cerr) != PMO_OK) {
            /* the run goes on; its charge-corrected columns are nan */
            memset(&s.refs.cb, 0, sizeof s.refs.cb);
            for (size_t q = 0; q < CB_N_QUANTITIES; ++q) {
                s.refs.cb.fit[q] = (cb_fit){NAN, NAN, NAN};
                s.refs.cb.fit_each[q] = (cb_fit_each){NAN, NAN, NAN, NAN};
            }
            snprintf(s.refs.cb_note, sizeof s.refs.cb_note, "%s", cerr.msg);
        }
    }
    if ((st = pmo_mkdir(out_dir, err)) != PMO_OK ||
        (st = rundir_lock(out_dir, &s.lock_fd, err)) != PMO_OK) {
        goto done;
    }

    double lower[DESIGN_N_VEC], upper[DESIGN_N_VEC];
    nsga2_problem prob;
    campaign_problem(&s.c, lower, upper, &prob);
    nsga2_settings set;
    nsga2_settings_default(&set, s.c.vars.n_free);
    set.pop_size = o->pop;
    set.generations = o->generations;
    set.seed = (uint64_t)o->seed;
    set.n_threads = n_threads;
    set.checkpoint_path = NULL; /* written by on_generation, after convergence.csv */
    set.hv_ref = s.c.hv_ref;
    const char *obj_names[CAMPAIGN_MAX_OBJ];
    for (size_t k = 0; k < s.c.n_obj; ++k) {
        obj_names[k] = campaign_obj_name(&s.c, k);
    }
    progress_ctx pc = {NULL,           &s.c, &s.log, s.conv_path, s.ckpt_path, obj_names,
                       o->generations, 0.0,  hooks,  PMO_OK,      {PMO_OK, ""}};
    set.progress = on_generation;
    set.progress_user = &pc;
    /* another evaluator (pmopt-mpi's ranks) gets the finished campaign */
    const optimize_evaluator *other = hooks != NULL ? hooks->evaluator : NULL;
    if (other != NULL) {
        if ((st = other->begin(other->user, &s.c, &s.cyc, err)) != PMO_OK) {
            goto done;
        }
        s.evaluator = other;
        set.batch = other->batch;
        set.batch_user = other->user;
    }
    if ((st = nsga2_create(&s.run, &prob, &set, err)) != PMO_OK) {
        goto done;
    }
    pc.run = s.run;
    pc.t0_s = pmo_now_s();
    run_manifest ri;
    manifest_of(s.cfg, &s.c, rq->overrides, rq->cycle_path, o, n_threads, &ri);
    manifest_refs(&s.c, &s.refs, &ri);
    ri.has_cycle_hash = true;
    ri.cycle_hash = cycle_content_hash(&s.cyc);
    pmopt_config_cycle_file(s.cfg, rq->cycle_path, ri.cycle_file, sizeof ri.cycle_file);

    struct stat sb;
    if (rq->resume) {
        rundir_remove_temporaries(out_dir);
    }
    /* A run killed before its first checkpoint (during the initial
     * population) has nothing to resume from: it starts generation 0 again,
     * which gives the same population (same seed and budget, read above). */
    if (rq->resume && stat(s.ckpt_path, &sb) == 0) {
        if ((st = nsga2_resume(s.run, s.ckpt_path, err)) != PMO_OK) {
            st = pmo_as_input_error(st, err);
            /* "CKPT: what" -> "CKPT:0: what (expected ...)" */
            size_t n = strlen(s.ckpt_path);
            if (err != NULL && strncmp(err->msg, s.ckpt_path, n) == 0 &&
                strncmp(err->msg + n, ": ", 2) == 0) {
                pmo_fail(err, st, "%s:0: %s (expected the checkpoint this run wrote)",
                         s.ckpt_path, err->msg + n + 2);
            }
            goto done;
        }
        /* the checkpoint's counters must be this run's: N evaluations per
         * generation after the initial N, failures among them */
        size_t g = nsga2_generation(s.run), ev = nsga2_evaluations(s.run);
        size_t fails = nsga2_failed_evaluations(s.run);
        if (g > o->generations || ev != o->pop * (g + 1) || fails > ev) {
            st = pmo_fail(err, PMO_ERR_PARSE,
                          "%s:0: generation %zu, evaluations %zu, failures %zu do not fit this "
                          "run (expected generation <= %zu, evaluations = pop %zu x (generation + "
                          "1), failures <= evaluations)",
                          s.ckpt_path, g, ev, fails, o->generations, o->pop);
            goto done;
        }
        conv_row row;
        if ((st = conv_load(s.conv_path, nsga2_generation(s.run), s.c.n_obj, &s.log, err)) !=
            PMO_OK) {
            goto done;
        }
        if ((st = conv_compute(s.run, s.c.n_obj, s.c.hv_ref, &row, err)) != PMO_OK ||
            (st = conv_push(&s.log, &row, err)) != PMO_OK ||
            (st = conv_write(s.conv_path, &s.log, s.c.n_obj, obj_names, err)) != PMO_OK) {
            goto done;
        }
        tell(hooks, false, "resuming %s at generation %zu of %zu", out_dir, nsga2_generation(s.run),
             o->generations);
    } else {
        if ((st = rundir_copy_file(rq->config_path, s.config_copy, err)) != PMO_OK ||
            (st = seeds_write(s.seeds_path, s.seeds, s.n_seeds, err)) != PMO_OK ||
            (st = run_manifest_write(s.manifest_path, &ri, err)) != PMO_OK) {
            goto done;
        }
        tell(hooks, false, "optimize: %zu variables (%zu fixed), pop %zu, %zu generations, %zu "
                           "threads, seed %zu, %zu seeds",
             s.c.vars.n_free, (size_t)DESIGN_N_VEC - s.c.vars.n_free, o->pop, o->generations,
             n_threads, o->seed, s.n_seeds);
        if (s.refs.cb_note[0] != '\0') {
            tell(hooks, true, "no charge balance of the non-optimal set (%s): the charge-corrected "
                              "columns are nan",
                 s.refs.cb_note);
        }
        if (s.refs.n_clamped > 0) {
            tell(hooks, true, "%zu values of the seeds lie outside the bounds and were clamped "
                              "into them",
                 s.refs.n_clamped);
        }
        if ((st = nsga2_init(s.run, s.n_seeds > 0 ? s.seed_x : NULL, s.n_seeds, err)) != PMO_OK) {
            goto done;
        }
    }
    double t_start = pmo_now_s();
    if (pc.status == PMO_OK && !stop_requested(hooks)) {
        st = nsga2_solve(s.run, err);
    }
    if (st == PMO_OK && pc.status != PMO_OK) {
        st = pc.status;
        if (err != NULL) {
            *err = pc.err;
        }
    }
    if (st != PMO_OK) {
        goto done;
    }
    bool interrupted = nsga2_generation(s.run) < o->generations;

    /* the front, with the dynamic fidelity beside the search's values */
    if ((st = front_collect(s.run, &s.c, &s.front, err)) != PMO_OK) {
        goto done;
    }
    size_t n_rows = s.front.n_rows;
    s.table = malloc(sizeof *s.table);
    s.table_values = malloc((n_rows > 0 ? n_rows : 1) *
                            (1 + DESIGN_N_VEC + CAMPAIGN_MAX_CON + 2 * CAMPAIGN_MAX_OBJ + FX_N) *
                            sizeof *s.table_values);
    if (s.table == NULL || s.table_values == NULL) {
        st = pmo_fail(err, PMO_ERR_NOMEM, "optimize: out of memory");
        goto done;
    }
    s.front.knee = SIZE_MAX;
    s.front.sustain = SIZE_MAX;
    s.front.straight_r2 = NAN;
    front_account(s.front.rows, n_rows, &s.c, &s.refs.cb, n_threads);
    if (n_rows > 0 && !interrupted) {
        front_to_table(&s.front, &s.c, s.table, s.table_values);
        front_choose(&s.front, s.table, s.front_path, s.c.sustain_tol_kJ);
        size_t *all = NULL;
        if (rq->verify_front) {
            all = malloc(n_rows * sizeof *all);
            for (size_t r = 0; all != NULL && r < n_rows; ++r) {
                all[r] = r;
            }
        }
        tell(hooks, false, "re-simulating %zu front rows with the dynamic fidelity",
             all != NULL ? n_rows : s.front.n_which);
        if (all != NULL) {
            ri.dyn_runs = n_rows;
            ri.dyn_failures = front_verify_dynamic(s.front.rows, all, n_rows, &s.c, n_threads);
            free(all);
        } else {
            ri.dyn_runs = s.front.n_which;
            ri.dyn_failures =
                front_verify_dynamic(s.front.rows, s.front.which, s.front.n_which, &s.c, n_threads);
        }
    }
    if (rq->benchmarks && !interrupted) {
        run_benchmarks(&s.c, n_threads, hooks, &s.refs);
        ri.has_bench = s.refs.have_dp || s.refs.have_ecms;
        ri.bench_dp_f1 = s.refs.have_dp ? s.refs.dp_model_f1 : NAN;
        ri.bench_dp_fast_f1 = s.refs.have_dp ? campaign_bl_f1(&s.c, &s.refs.dp_fast) : NAN;
        ri.bench_ecms_f1 = s.refs.have_ecms ? campaign_bl_f1(&s.c, &s.refs.ecms) : NAN;
        ri.bench_ecms_s = s.refs.have_ecms ? s.refs.ecms_s : NAN;
    }
    front_to_table(&s.front, &s.c, s.table, s.table_values);
    if ((st = pmopt_front_write(s.front_path, s.table, err)) != PMO_OK) {
        goto done;
    }
    static const char *const run_csvs[] = {"front.csv", "convergence.csv"};
    if (rq->mat && (st = mat_write_beside(out_dir, run_csvs, 2u, err)) != PMO_OK) {
        goto done;
    }
    ri.evaluations = nsga2_evaluations(s.run);
    ri.failures = nsga2_failed_evaluations(s.run);
    ri.generation = nsga2_generation(s.run);
    ri.wall_s = pmo_now_s() - t_start;
    snprintf(ri.status, sizeof ri.status, "%s", interrupted ? "interrupted" : "complete");
    if ((st = run_manifest_write(s.manifest_path, &ri, err)) != PMO_OK) {
        goto done;
    }
    pmo_err pnote;
    pmo_err_clear(&pnote);
    bool plots = optimize_plots(out_dir, &s.c, &pnote);
    if (!plots && pnote.msg[0] != '\0') {
        tell(hooks, true, "%s", pnote.msg);
    }
    if ((st = optimize_report_write(out_dir, &s.c, &ri, &s.front, &s.refs, &s.log, plots,
                                    err)) != PMO_OK) {
        goto done;
    }
    const conv_row *last = s.log.n > 0 ? &s.log.rows[s.log.n - 1] : NULL;
    sum->complete = !interrupted;
    sum->generation = ri.generation;
    sum->generations = o->generations;
    sum->evaluations = ri.evaluations;
    sum->failures = ri.failures;
    sum->front_size = n_rows;
    sum->hv = last != NULL ? last->hv : NAN;
    sum->wall_s = ri.wall_s;
    sum->knee_row = s.front.knee;
    sum->plots_made = plots;
    snprintf(sum->f1_name, sizeof sum->f1_name, "%s", campaign_obj_name(&s.c, 0));
    snprintf(sum->f2_name, sizeof sum->f2_name, "%s", campaign_obj_name(&s.c, 1));
    sum->sustain_row = s.front.sustain;
    sum->sustain_tol_kJ = s.c.sustain_tol_kJ;
    sum->nonopt_f1_sustain = ri.nonopt_f1_sustain;
    sum->nonopt_f1_sustain_each = ri.has_charge_balance_each ? ri.sustain_intercept_each : NAN;
    sum->straight_r2 = s.front.straight_r2;
    sum->dp_f1 = s.refs.have_dp ? s.refs.dp_model_f1 : NAN;
    sum->dp_fast_f1 = s.refs.have_dp ? campaign_bl_f1(&s.c, &s.refs.dp_fast) : NAN;
    sum->ecms_f1 = s.refs.have_ecms ? campaign_bl_f1(&s.c, &s.refs.ecms) : NAN;
    sum->have_dp = s.refs.have_dp;
    sum->have_ecms = s.refs.have_ecms;
    sum->dp_fuel_kJ = s.refs.have_dp ? s.refs.dp_model_fuel_J / PMO_J_PER_KJ : NAN;
    if (s.refs.have_dp) {
        sum->dp_fast = s.refs.dp_fast;
    }
    if (s.refs.have_ecms) {
        sum->ecms = s.refs.ecms;
    }
    sum->ecms_s = s.refs.have_ecms ? s.refs.ecms_s : NAN;
    sum->ecms_converged = s.refs.have_ecms && s.refs.ecms_converged;
    sum->sustain_f1 = sum->sustain_de_store_kJ = sum->sustain_f1_sustain = NAN;
    sum->sustain_de_bat_kJ = sum->sustain_de_sc_kJ = sum->sustain_f1_sustain_each = NAN;
    if (s.front.sustain != SIZE_MAX) {
        const front_row *sr = &s.front.rows[s.front.sustain];
        sum->sustain_f1 = sr->f[0];
        sum->sustain_de_store_kJ = sr->extra[FX_DE_STORE_KJ];
        sum->sustain_f1_sustain = sr->extra[FX_F1_SUSTAIN];
        sum->sustain_de_bat_kJ = sr->extra[FX_DE_BAT_KJ];
        sum->sustain_de_sc_kJ = sr->extra[FX_DE_SC_KJ];
        sum->sustain_f1_sustain_each = sr->extra[FX_F1_SUSTAIN_EACH];
        sum->sustain_fuel_kJ = sr->extra[FX_FUEL_KJ];
        sum->sustain_h2_g = sr->extra[FX_H2_G];
        sum->sustain_j_fc_kJ = sr->extra[FX_J_FC_KJ];
        sum->sustain_e_total_kJ = sr->extra[FX_E_TOTAL_KJ];
    }
    for (size_t r = 0; r < n_rows; ++r) {
        const front_row *row = &s.front.rows[r];
        sum->best_f1 = r == 0 || row->f[0] < sum->best_f1 ? row->f[0] : sum->best_f1;
        sum->best_f2 = r == 0 || row->f[1] < sum->best_f2 ? row->f[1] : sum->best_f2;
    }
    snprintf(sum->front_path, sizeof sum->front_path, "%s", s.front_path);
    snprintf(sum->manifest_path, sizeof sum->manifest_path, "%s", s.manifest_path);
    snprintf(sum->report_path, sizeof sum->report_path, "%s", s.report_path);
    snprintf(sum->config_path, sizeof sum->config_path, "%s",
             rq->config_path != NULL ? rq->config_path : "");
done:
    state_free(&s);
    return st;
}
