/*
 * benchmark.c -- the DP optimum and ECMS of a configuration as runs of the
 * workflow, with their traces, tables, reports and plots (benchmark.h).
 */
#include "benchmark.h"
#include "mat_io.h"

#include <inttypes.h>
#include <math.h>
#include <omp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "config.h"
#include "cycle.h"
#include "plot.h"
#include "pmo_io.h"
#include "pmo_util.h"
#include "units.h"
#include "vehicle.h"

#define BENCHMARK_TRACE_HZ 10.0
#define BENCHMARK_PATH_LEN 1200
#define BENCHMARK_MIB 1048576.0

void benchmark_inputs_init(benchmark_inputs *in)
{
    memset(in, 0, sizeof *in);
    in->soc_bat_init = NAN;
    in->soc_sc_init = NAN;
    in->de_store_kJ = 0.0;
}

/* ---- the loaded inputs and the problem over them ---- */

/* The problem points into the config and the load. */
typedef struct bench_setup {
    pmopt_config cfg;
    cycle cyc;
    veh_demand load;
    bl_problem prob;
} bench_setup;

static void bench_setup_free(bench_setup *s)
{
    veh_demand_free(&s->load);
    cycle_free(&s->cyc);
}

/* Loads config, cycle and load and builds the problem; bad input as
 * PMO_ERR_PARSE / PMO_ERR_ARG.  On success free with bench_setup_free. */
static pmo_status bench_setup_load(const benchmark_inputs *in, bench_setup *s, pmo_err *err)
{
    memset(s, 0, sizeof *s);
    if (in->config_path == NULL || in->out_dir == NULL) {
        return pmo_fail(err, PMO_ERR_ARG, "benchmark: %s missing (expected a path)",
                        in->config_path == NULL ? "the config" : "the output directory");
    }
    pmo_status st = pmopt_config_load_set(in->config_path, in->sets, in->n_sets, &s->cfg, err);
    if (st != PMO_OK) {
        return st;
    }
    if ((st = pmopt_config_load_cycle(&s->cfg, in->cycle_path, &s->cyc, err)) != PMO_OK) {
        return pmo_as_input_error(st, err);
    }
    if ((st = veh_demand_create(&s->cfg.veh, &s->cyc, s->cfg.sim.ts_s, &s->load, err)) !=
        PMO_OK) {
        cycle_free(&s->cyc);
        return pmo_as_input_error(st, err);
    }
    /* the initial SoCs when none are given: the config's plant state */
    bl_problem *p = &s->prob;
    p->plant = &s->cfg.plant;
    p->load = &s->load;
    p->soc_bat_init = isnan(in->soc_bat_init) ? s->cfg.sim.soc_bat_init_frac : in->soc_bat_init;
    p->soc_sc_init = isnan(in->soc_sc_init) ? s->cfg.sim.soc_sc_init_frac : in->soc_sc_init;
    p->de_store_target_J = in->de_store_kJ * PMO_J_PER_KJ;
    if (!bl_objective_parse(in->objective != NULL ? in->objective : s->cfg.objective.f1,
                            &p->objective)) {
        p->objective = BL_OBJECTIVE_J_FC;
    }
    const bat_params *b = &s->cfg.plant.bat;
    const sc_params *c = &s->cfg.plant.sc;
    if (!(p->soc_bat_init >= b->soc_min_frac && p->soc_bat_init <= b->soc_max_frac)) {
        st = pmo_fail(err, PMO_ERR_ARG,
                      "--soc-bat-init: %g is outside the configured SoC window (expected %g .. "
                      "%g)",
                      p->soc_bat_init, b->soc_min_frac, b->soc_max_frac);
    } else if (!(p->soc_sc_init >= c->soc_min_frac && p->soc_sc_init <= c->soc_max_frac)) {
        st = pmo_fail(err, PMO_ERR_ARG,
                      "--soc-sc-init: %g is outside the configured SoC window (expected %g .. "
                      "%g)",
                      p->soc_sc_init, c->soc_min_frac, c->soc_max_frac);
    } else if (bl_problem_validate(p, err) != PMO_OK) {
        st = pmo_fail(err, PMO_ERR_PARSE, "%s:0: %s", in->config_path,
                      err != NULL ? err->msg : "");
    }
    if (st != PMO_OK) {
        bench_setup_free(s);
    }
    return st;
}

static void bench_problem_record(const bench_setup *s, benchmark_problem *out)
{
    snprintf(out->config_name, sizeof out->config_name, "%s", s->cfg.meta.name);
    out->config_hash = s->cfg.content_hash;
    snprintf(out->cycle_name, sizeof out->cycle_name, "%s", s->cyc.name);
    out->n_sets = s->cfg.n_sets;
    for (size_t k = 0; k < s->cfg.n_sets && k < PMOPT_MAX_SETS; ++k) {
        snprintf(out->sets[k], sizeof out->sets[k], "%s", s->cfg.sets[k]);
    }
    out->objective = s->prob.objective;
    out->soc_bat_init = s->prob.soc_bat_init;
    out->soc_sc_init = s->prob.soc_sc_init;
    out->de_store_target_J = s->prob.de_store_target_J;
}

/* ---- the 10 Hz traces of the closed-loop runs ---- */

typedef struct bench_trace {
    size_t every;       /* one row per 'every' samples */
    size_t k;           /* samples seen */
    size_t n, cap;
    bl_sample *rows;
} bench_trace;

static pmo_status bench_trace_init(bench_trace *t, const veh_demand *load, pmo_err *err)
{
    memset(t, 0, sizeof *t);
    t->every = (size_t)fmax(1.0, floor(1.0 / (BENCHMARK_TRACE_HZ * load->ts_s) + 0.5));
    t->cap = load->n / t->every + 1;
    t->rows = calloc(t->cap, sizeof *t->rows);
    if (t->rows == NULL) {
        return pmo_fail(err, PMO_ERR_NOMEM, "trace: out of memory");
    }
    return PMO_OK;
}

static void bench_trace_free(bench_trace *t)
{
    free(t->rows);
    memset(t, 0, sizeof *t);
}

/* bl_sample_fn for a bench_trace. */
static void bench_trace_sample(const bl_sample *s, void *user)
{
    bench_trace *t = user;
    if (t->k++ % t->every == 0 && t->n < t->cap) {
        t->rows[t->n++] = *s;
    }
}

/* The optimiser's own SoCs at t_s ('model(user, t_s, &soc_bat, &soc_sc)'). */
typedef void (*bench_model_fn)(const void *user, double t_s, double *soc_bat, double *soc_sc);

/* DIR/trace.csv (benchmark.h), atomically. */
static pmo_status bench_write_trace(const char *dir, const cycle *cyc, const bench_trace *fast,
                                    const bench_trace *dyn, bench_model_fn model,
                                    const void *model_user, pmo_err *err)
{
    char path[BENCHMARK_PATH_LEN];
    snprintf(path, sizeof path, "%s/trace.csv", dir);
    pmo_atomic_file f;
    pmo_status st = pmo_atomic_open(&f, path, err);
    if (st != PMO_OK) {
        return st;
    }
    fprintf(f.fp, "t_s,v_mps,i_board_A,i_fc_A,i_bat_A,i_sc_A,soc_bat,soc_sc,p_fc_W,p_unmet_W,"
                  "dyn_soc_bat,dyn_soc_sc,dyn_p_fc_W%s\n",
            model != NULL ? ",model_soc_bat,model_soc_sc" : "");
    for (size_t r = 0; r < fast->n; ++r) {
        const bl_sample *a = &fast->rows[r];
        const bl_sample *d = r < dyn->n ? &dyn->rows[r] : NULL;
        fprintf(f.fp, "%.3f,%.4f,%.6g,%.6g,%.6g,%.6g,%.9g,%.9g,%.6g,%.6g,", a->t_s,
                cycle_speed_mps(cyc, a->t_s), a->i_board_A, a->i_fc_A, a->i_bat_A, a->i_sc_A,
                a->soc_bat, a->soc_sc, a->p_fc_W, a->p_unmet_W);
        if (d != NULL) {
            fprintf(f.fp, "%.9g,%.9g,%.6g", d->soc_bat, d->soc_sc, d->p_fc_W);
        } else {
            fputs("nan,nan,nan", f.fp);
        }
        if (model != NULL) {
            double sb, ss;
            model(model_user, a->t_s, &sb, &ss);
            fprintf(f.fp, ",%.9g,%.9g", sb, ss);
        }
        fputc('\n', f.fp);
    }
    return pmo_atomic_commit(&f, err);
}

/* Writes the text of 'print(fp, user)' to DIR/NAME atomically. */
static pmo_status bench_write_file(const char *dir, const char *name,
                                   void (*print)(FILE *fp, const void *user), const void *user,
                                   pmo_err *err)
{
    char path[BENCHMARK_PATH_LEN];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    pmo_atomic_file f;
    pmo_status st = pmo_atomic_open(&f, path, err);
    if (st != PMO_OK) {
        return st;
    }
    print(f.fp, user);
    return pmo_atomic_commit(&f, err);
}

static void bench_print_text(FILE *fp, const void *user)
{
    fputs(user, fp);
}

/* ---- the reports ---- */

typedef struct bench_text {
    char *buf;
    size_t cap, len;
} bench_text;

/* The provenance and problem lines both reports start with. */
static void bench_put_problem(bench_text *t, const benchmark_problem *p)
{
    pmo_appendf(t->buf, t->cap, &t->len, "config=%s\nconfig_hash=%016" PRIx64 "\n",
                p->config_name, p->config_hash);
    for (size_t k = 0; k < p->n_sets; ++k) {
        pmo_appendf(t->buf, t->cap, &t->len, "set=%s\n", p->sets[k]);
    }
    pmo_appendf(t->buf, t->cap, &t->len, "cycle=%s\nobjective=%s\n", p->cycle_name,
                bl_objective_name(p->objective));
    pmo_appendf(t->buf, t->cap, &t->len,
                "soc_bat_init=%.6f\nsoc_sc_init=%.6f\nde_store_target_kJ=%.6f\n",
                p->soc_bat_init, p->soc_sc_init, p->de_store_target_J / PMO_J_PER_KJ);
}

/* A run's key=value lines with 'prefix' ("" for the headline run): h2_g,
 * fuel_kJ, j_fc_kJ, de_store_kJ, e_total_kJ, unmet_kJ, e_loss_dcdc_kJ,
 * e_loss_storage_kJ (fast), soc_bat_min/max/end, soc_sc_min/max/end,
 * di_fc_max_Aps. */
static void bench_put_run(bench_text *t, const char *prefix, const bl_run_result *r)
{
    const double kJ = PMO_J_PER_KJ;
    pmo_appendf(t->buf, t->cap, &t->len, "%sh2_g=%.6f\n%sfuel_kJ=%.6f\n%sj_fc_kJ=%.6f\n", prefix,
                r->h2_kg * 1e3, prefix, r->fuel_J / kJ, prefix, r->j_fc_J / kJ);
    pmo_appendf(t->buf, t->cap, &t->len, "%sde_store_kJ=%.6f\n%se_total_kJ=%.6f\n%sunmet_kJ=%.6f\n",
                prefix, r->de_store_J / kJ, prefix, r->e_total_J / kJ, prefix,
                r->e_unmet_J / kJ);
    pmo_appendf(t->buf, t->cap, &t->len, "%se_loss_dcdc_kJ=%.6f\n", prefix,
                r->e_loss_dcdc_J / kJ);
    if (!isnan(r->e_loss_storage_J)) {
        pmo_appendf(t->buf, t->cap, &t->len, "%se_loss_storage_kJ=%.6f\n", prefix,
                    r->e_loss_storage_J / kJ);
    }
    pmo_appendf(t->buf, t->cap, &t->len,
                "%ssoc_bat_min=%.6f\n%ssoc_bat_max=%.6f\n%ssoc_bat_end=%.6f\n", prefix,
                r->soc_bat_min, prefix, r->soc_bat_max, prefix, r->soc_bat_end);
    pmo_appendf(t->buf, t->cap, &t->len,
                "%ssoc_sc_min=%.6f\n%ssoc_sc_max=%.6f\n%ssoc_sc_end=%.6f\n", prefix,
                r->soc_sc_min, prefix, r->soc_sc_max, prefix, r->soc_sc_end);
    pmo_appendf(t->buf, t->cap, &t->len, "%sdi_fc_max_Aps=%.4f\n", prefix, r->di_fc_max_Aps);
}

/* PMO_ERR_RANGE when the report did not fit its buffer. */
static pmo_status bench_text_check(const bench_text *t, const char *name, pmo_err *err)
{
    if (t->len >= t->cap) {
        return pmo_fail(err, PMO_ERR_RANGE, "%s: the report exceeds %zu bytes", name, t->cap);
    }
    return PMO_OK;
}

/* The plot NAME.{gp,png,svg} in DIR of trace.csv: SoC_b, SoC_sc and P_FC of
 * the fast and dynamic runs (and the model's when 'with_model'). */
static bool bench_plot(const char *dir, const char *name, const char *title, bool with_model,
                       pmo_err *note)
{
    static const char *const terminals[2][2] = {{"pngcairo", "png"}, {"svg", "svg"}};
    char body[1600], script[4096];
    snprintf(body, sizeof body,
             "set datafile separator ','\nset grid\nset multiplot layout 3,1 title '%s' "
             "noenhanced\nset ylabel 'SoC_b [-]'\n"
             "plot 'trace.csv' using 1:7 with lines title 'fast plant', '' using 1:11 with lines "
             "title 'dynamic plant'%s\n"
             "set ylabel 'SoC_{sc} [-]'\n"
             "plot 'trace.csv' using 1:8 with lines title 'fast plant', '' using 1:12 with lines "
             "title 'dynamic plant'%s\n"
             "set ylabel 'P_{FC} [kW]'\nset xlabel 'time [s]'\n"
             "plot 'trace.csv' using 1:($9/1000) with lines title 'fast plant', '' using "
             "1:($13/1000) with lines title 'dynamic plant'\nunset multiplot\n",
             title, with_model ? ", '' using 1:14 with lines dt 2 title 'DP model'" : "",
             with_model ? ", '' using 1:15 with lines dt 2 title 'DP model'" : "");
    size_t used = (size_t)snprintf(script, sizeof script,
                                   "# %s: written by pmopt; re-run with 'gnuplot %s.gp' in this "
                                   "directory\n",
                                   name, name);
    for (size_t t = 0; t < 2; ++t) {
        used += (size_t)snprintf(script + used, sizeof script - used,
                                 "set terminal %s size 1100,900\nset output '%s.%s'\n%s",
                                 terminals[t][0], name, terminals[t][1], body);
    }
    return pmopt_gnuplot(dir, name, script, note);
}

static void bench_plot_outcome(const char *dir, const char *name, const char *title,
                               bool with_model, bool *made, char *note_msg, size_t note_cap)
{
    pmo_err note;
    pmo_err_clear(&note);
    *made = bench_plot(dir, name, title, with_model, &note);
    snprintf(note_msg, note_cap, "%s", *made ? "" : note.msg);
}

/* ---- DP ---- */

static void dp_report(const benchmark_dp_outcome *o, const dp_options *opt, bench_text *t)
{
    const double kJ = PMO_J_PER_KJ;
    bench_put_problem(t, &o->prob);
    pmo_appendf(t->buf, t->cap, &t->len, "grid=%zux%zu\ncontrols=%zux%zu\nstage_s=%g\nstages=%zu\n",
                o->n_soc_bat, o->n_soc_sc, opt->controls.n_i_fc, opt->controls.n_i_bat,
                o->stage_s, o->n_stages);
    pmo_appendf(t->buf, t->cap, &t->len,
                "h2_g=%.6f\nfuel_kJ=%.6f\nj_fc_kJ=%.6f\nde_store_kJ=%.6f\ne_total_kJ=%.6f\n",
                o->h2_kg * 1e3, o->fuel_J / kJ, o->j_fc_J / kJ, o->de_store_J / kJ,
                o->e_total_J / kJ);
    pmo_appendf(t->buf, t->cap, &t->len,
                "objective_kJ=%.6f\ncost_to_go0_kJ=%.6f\nsoc_violation_max=%.3g\n",
                o->cost_J / kJ, o->cost_to_go0_J / kJ, o->soc_violation_max);
    bench_put_run(t, "fast_", &o->fast);
    bench_put_run(t, "dyn_", &o->dyn);
    pmo_appendf(t->buf, t->cap, &t->len, "conv_grids=");
    for (size_t l = 0; l < BENCHMARK_DP_LEVELS; ++l) {
        pmo_appendf(t->buf, t->cap, &t->len, "%s%zux%zu", l ? "," : "", o->levels[l].n_soc_bat,
                    o->levels[l].n_soc_sc);
    }
    pmo_appendf(t->buf, t->cap, &t->len, "\nconv_objective_kJ=");
    for (size_t l = 0; l < BENCHMARK_DP_LEVELS; ++l) {
        pmo_appendf(t->buf, t->cap, &t->len, "%s%.6f", l ? "," : "", o->levels[l].cost_J / kJ);
    }
    const benchmark_dp_level *a = &o->levels[BENCHMARK_DP_LEVELS - 2];
    const benchmark_dp_level *b = &o->levels[BENCHMARK_DP_LEVELS - 1];
    pmo_appendf(t->buf, t->cap, &t->len, "\nconv_change_frac=%.6g\n",
                (b->cost_J - a->cost_J) / b->cost_J);
    pmo_appendf(t->buf, t->cap, &t->len,
                "dp_wall_s=%.3f\nwall_s=%.3f\nmemory_MB=%.3f\nthreads=%d\n", o->dp_wall_s,
                o->wall_s, (double)o->memory_B / BENCHMARK_MIB, o->threads);
}

static void dp_print_policy(FILE *fp, const void *user)
{
    const dp_result *dp = user;
    fputs("stage,t_s,p_load_mean_W,soc_bat,soc_sc,i_fc_A,i_bat_A,cost_to_go_kJ,level_set_kJ,"
          "feasible_points\n",
          fp);
    for (size_t k = 0; k <= dp->n_stages; ++k) {
        const dp_stage_point *tp = &dp->trajectory[k];
        fprintf(fp, "%zu,%.3f,%.6g,%.9g,%.9g,%.6g,%.6g,%.9g,%.6g,%zu\n", k, tp->t_s,
                tp->p_load_mean_W, tp->soc_bat, tp->soc_sc, tp->i_fc_A, tp->i_bat_A,
                tp->cost_to_go_J / PMO_J_PER_KJ, tp->level_set_J / PMO_J_PER_KJ,
                tp->feasible_points);
    }
}

static void dp_print_cost_to_go(FILE *fp, const void *user)
{
    const dp_result *dp = user;
    fputs("soc_bat,soc_sc,cost_to_go_kJ,level_set_kJ,i_fc_A,i_bat_A\n", fp);
    for (size_t i = 0; i < dp->n_soc_bat; ++i) {
        for (size_t j = 0; j < dp->n_soc_sc; ++j) {
            double i_fc_A = NAN, i_bat_A = NAN;
            dp_policy(dp, 0, i, j, &i_fc_A, &i_bat_A);
            fprintf(fp, "%.9g,%.9g,%.9g,%.6g,%.6g,%.6g\n", dp_grid_soc_bat(dp, i),
                    dp_grid_soc_sc(dp, j), dp_cost_to_go_J(dp, 0, i, j) / PMO_J_PER_KJ,
                    dp_level_set(dp, 0, i, j) / PMO_J_PER_KJ, i_fc_A, i_bat_A);
        }
    }
}

static void dp_print_convergence(FILE *fp, const void *user)
{
    const benchmark_dp_outcome *o = user;
    const double kJ = PMO_J_PER_KJ;
    fputs("grid,n_soc_bat,n_soc_sc,objective_kJ,h2_g,fuel_kJ,j_fc_kJ,de_store_kJ,"
          "cost_to_go0_kJ,wall_s,memory_MB\n",
          fp);
    for (size_t l = 0; l < BENCHMARK_DP_LEVELS; ++l) {
        const benchmark_dp_level *v = &o->levels[l];
        fprintf(fp, "%zux%zu,%zu,%zu,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.3f,%.3f\n", v->n_soc_bat,
                v->n_soc_sc, v->n_soc_bat, v->n_soc_sc, v->cost_J / kJ, v->h2_kg * 1e3,
                v->fuel_J / kJ, v->j_fc_J / kJ, v->de_store_J / kJ, v->cost_to_go0_J / kJ,
                v->wall_s, (double)v->memory_B / BENCHMARK_MIB);
    }
}

/* The model trajectory's SoCs at t_s (the stage start's values). */
static void dp_model_socs(const void *user, double t_s, double *soc_bat, double *soc_sc)
{
    const dp_result *dp = user;
    size_t k = (size_t)floor(t_s / dp->stage_s + 1e-9);
    k = k > dp->n_stages ? dp->n_stages : k;
    *soc_bat = dp->trajectory[k].soc_bat;
    *soc_sc = dp->trajectory[k].soc_sc;
}

static void dp_level_of(const dp_result *r, const dp_options *opt, benchmark_dp_level *v)
{
    v->n_soc_bat = opt->n_soc_bat;
    v->n_soc_sc = opt->n_soc_sc;
    v->cost_J = r->cost_J;
    v->h2_kg = r->h2_kg;
    v->fuel_J = r->fuel_J;
    v->j_fc_J = r->j_fc_J;
    v->de_store_J = r->de_store_J;
    v->cost_to_go0_J = r->cost_to_go0_J;
    v->wall_s = r->wall_s;
    v->memory_B = r->memory_B;
}

/* The stage, memory and option checks before anything is solved: bad
 * input, PMO_ERR_ARG. */
static pmo_status dp_check(const bench_setup *s, const dp_options *opt, pmo_err *err)
{
    const veh_demand *load = &s->load;
    size_t per_stage = dp_samples_per_stage(load, opt->stage_s);
    if (per_stage == 0) {
        return pmo_fail(err, PMO_ERR_ARG,
                        "--stage-s: %g does not divide the cycle (expected a multiple of the %g "
                        "s sample time that divides the %g s cycle)",
                        opt->stage_s, load->ts_s, load->duration_s);
    }
    double need_MB = (double)dp_memory_bytes(&s->prob, opt) / BENCHMARK_MIB;
    if (need_MB > (double)opt->memory_cap_MB) {
        return pmo_fail(err, PMO_ERR_ARG,
                        "--grid-bat %zu --grid-sc %zu: needs %.0f MiB with %zu x %zu controls "
                        "and %zu stages (expected at most the %zu MiB cap)",
                        opt->n_soc_bat, opt->n_soc_sc, need_MB, opt->controls.n_i_fc,
                        opt->controls.n_i_bat, load->n / per_stage, opt->memory_cap_MB);
    }
    pmo_status st = dp_options_validate(&s->prob, opt, err);
    if (st != PMO_OK) {
        return pmo_fail(err, PMO_ERR_ARG, "dp options: %s", err != NULL ? err->msg : "");
    }
    return PMO_OK;
}

/* A failure while running keeps its code, except that one a caller would
 * take for bad input (the inputs were checked already) becomes 'as'. */
static pmo_status bench_run_failure(pmo_status st, pmo_status as)
{
    return st == PMO_ERR_PARSE || st == PMO_ERR_ARG ? as : st;
}

/* Prefixes err->msg with 'what' and sets the code (a run failure); pmo_fail
 * formats aside first, so err->msg may be its own argument. */
static pmo_status bench_fail_prefixed(pmo_err *err, pmo_status st, const char *what)
{
    return pmo_fail(err, st, "%s%s", what, err != NULL ? err->msg : "");
}

pmo_status campaign_dp(const benchmark_dp_request *rq, benchmark_dp_outcome *out, pmo_err *err)
{
    memset(out, 0, sizeof *out);
    const double t0_s = pmo_now_s();
    const dp_options *opt = &rq->opt;
    bench_setup s;
    pmo_status st = bench_setup_load(&rq->in, &s, err);
    if (st != PMO_OK) {
        return st;
    }
    if ((st = dp_check(&s, opt, err)) != PMO_OK) {
        bench_setup_free(&s);
        return st;
    }
    bench_problem_record(&s, &out->prob);
    dp_result dp;
    st = dp_solve(&s.prob, opt, &dp, err);
    if (st != PMO_OK) {
        st = bench_fail_prefixed(err, bench_run_failure(st, PMO_ERR_RANGE),
                                 st == PMO_ERR_INFEASIBLE ? "infeasible: " : "");
        bench_setup_free(&s);
        return st;
    }
    bench_trace tf, td;
    memset(&tf, 0, sizeof tf);
    memset(&td, 0, sizeof td);
    if ((st = bench_trace_init(&tf, &s.load, err)) != PMO_OK ||
        (st = bench_trace_init(&td, &s.load, err)) != PMO_OK) {
        goto done;
    }
    if ((st = dp_replay(&dp, BL_PLANT_FAST, bench_trace_sample, &tf, &out->fast, err)) != PMO_OK ||
        (st = dp_replay(&dp, BL_PLANT_DYNAMIC, bench_trace_sample, &td, &out->dyn, err)) !=
            PMO_OK) {
        st = bench_fail_prefixed(err, bench_run_failure(st, PMO_ERR_SOLVER), "replay failed: ");
        goto done;
    }
    /* the convergence study: two coarser grids, then the requested one */
    for (size_t l = 0; l < BENCHMARK_DP_LEVELS; ++l) {
        dp_options lo;
        dp_options_coarser(opt, (unsigned)(BENCHMARK_DP_LEVELS - 1 - l), &lo);
        if (l + 1 == BENCHMARK_DP_LEVELS) {
            dp_level_of(&dp, &lo, &out->levels[l]);
            continue;
        }
        dp_result coarse;
        if ((st = dp_solve(&s.prob, &lo, &coarse, err)) != PMO_OK) {
            char what[96];
            snprintf(what, sizeof what, "convergence grid %zux%zu: ", lo.n_soc_bat, lo.n_soc_sc);
            st = bench_fail_prefixed(err, bench_run_failure(st, PMO_ERR_RANGE), what);
            goto done;
        }
        dp_level_of(&coarse, &lo, &out->levels[l]);
        dp_result_free(&coarse);
    }
    out->n_soc_bat = dp.n_soc_bat;
    out->n_soc_sc = dp.n_soc_sc;
    out->n_stages = dp.n_stages;
    out->stage_s = dp.stage_s;
    out->cost_J = dp.cost_J;
    out->h2_kg = dp.h2_kg;
    out->fuel_J = dp.fuel_J;
    out->j_fc_J = dp.j_fc_J;
    out->de_store_J = dp.de_store_J;
    out->e_total_J = dp.e_total_J;
    out->cost_to_go0_J = dp.cost_to_go0_J;
    out->soc_violation_max = dp.soc_violation_max;
    out->dp_wall_s = dp.wall_s;
    out->memory_B = dp.memory_B;
    out->threads = opt->threads > 0 ? (int)opt->threads : omp_get_max_threads();
    out->wall_s = pmo_now_s() - t0_s;
    bench_text rep = {out->report, sizeof out->report, 0};
    dp_report(out, opt, &rep);
    const char *dir = rq->in.out_dir;
    if ((st = bench_text_check(&rep, "dp.txt", err)) != PMO_OK ||
        (st = pmo_mkdir(dir, err)) != PMO_OK ||
        (st = bench_write_trace(dir, &s.cyc, &tf, &td, dp_model_socs, &dp, err)) != PMO_OK ||
        (st = bench_write_file(dir, "policy.csv", dp_print_policy, &dp, err)) != PMO_OK ||
        (st = bench_write_file(dir, "cost_to_go.csv", dp_print_cost_to_go, &dp, err)) !=
            PMO_OK ||
        (st = bench_write_file(dir, "convergence.csv", dp_print_convergence, out, err)) !=
            PMO_OK ||
        (st = bench_write_file(dir, "dp.txt", bench_print_text, out->report, err)) != PMO_OK) {
        goto done;
    }
    static const char *const dp_csvs[] = {"trace.csv", "policy.csv", "cost_to_go.csv",
                                          "convergence.csv"};
    if (rq->in.mat && (st = mat_write_beside(dir, dp_csvs, 4u, err)) != PMO_OK) {
        goto done;
    }
    bench_plot_outcome(dir, "dp", "DP policy replayed: fast and dynamic plant, DP model", true,
                       &out->plot_made, out->plot_note, sizeof out->plot_note);
done:
    bench_trace_free(&tf);
    bench_trace_free(&td);
    dp_result_free(&dp);
    bench_setup_free(&s);
    return st;
}

/* ---- ECMS ---- */

static void ecms_report(const benchmark_ecms_outcome *o, const ecms_options *opt, bench_text *t)
{
    bench_put_problem(t, &o->prob);
    pmo_appendf(t->buf, t->cap, &t->len, "grid=none\ncontrols=%zux%zu\ndecision_s=%g\ngain=%g\n",
                opt->controls.n_i_fc, opt->controls.n_i_bat, opt->decision_s,
                opt->feedback_gain);
    pmo_appendf(t->buf, t->cap, &t->len, "s=%.9g\niterations=%zu\nconverged=%d\ntol_kJ=%g\n",
                o->res.s, o->res.iterations, o->res.converged ? 1 : 0,
                opt->de_store_tol_J / PMO_J_PER_KJ);
    bench_put_run(t, "", &o->res.run);
    bench_put_run(t, "dyn_", &o->dyn);
    pmo_appendf(t->buf, t->cap, &t->len, "ecms_wall_s=%.3f\nwall_s=%.3f\nmemory_MB=%.6f\n",
                o->res.wall_s, o->wall_s, (double)o->res.memory_B / BENCHMARK_MIB);
}

/* The decision period and option checks: bad input, PMO_ERR_ARG. */
static pmo_status ecms_check(const bench_setup *s, const ecms_options *opt, pmo_err *err)
{
    const veh_demand *load = &s->load;
    double per = opt->decision_s / load->ts_s;
    if (!(fabs(per - floor(per + 0.5)) <= 1e-9 * per) || floor(per + 0.5) < 1.0 ||
        opt->decision_s > load->duration_s) {
        return pmo_fail(err, PMO_ERR_ARG,
                        "--decision-s: %g is not a multiple of the %g s sample time within the "
                        "%g s cycle (expected k x %g s)",
                        opt->decision_s, load->ts_s, load->duration_s, load->ts_s);
    }
    pmo_status st = ecms_options_validate(&s->prob, opt, err);
    if (st != PMO_OK) {
        return pmo_fail(err, PMO_ERR_ARG, "ecms options: %s", err != NULL ? err->msg : "");
    }
    return PMO_OK;
}

pmo_status campaign_ecms(const benchmark_ecms_request *rq, benchmark_ecms_outcome *out,
                         pmo_err *err)
{
    memset(out, 0, sizeof *out);
    const double t0_s = pmo_now_s();
    const ecms_options *opt = &rq->opt;
    bench_setup s;
    pmo_status st = bench_setup_load(&rq->in, &s, err);
    if (st != PMO_OK) {
        return st;
    }
    if ((st = ecms_check(&s, opt, err)) != PMO_OK) {
        bench_setup_free(&s);
        return st;
    }
    bench_problem_record(&s, &out->prob);
    bench_trace tf, td;
    memset(&tf, 0, sizeof tf);
    memset(&td, 0, sizeof td);
    if ((st = ecms_solve(&s.prob, opt, &out->res, err)) != PMO_OK) {
        st = bench_run_failure(st, PMO_ERR_RANGE);
        if (err != NULL) {
            err->code = st;
        }
        goto done;
    }
    if (!out->res.converged) {
        st = pmo_fail(err, PMO_ERR_INFEASIBLE,
                      "no equivalence factor ends within %g kJ of the stored-energy target in "
                      "%zu runs (closest: s=%g, de_store %.3f kJ for a target of %.3f kJ)",
                      opt->de_store_tol_J / PMO_J_PER_KJ, out->res.iterations, out->res.s,
                      out->res.run.de_store_J / PMO_J_PER_KJ,
                      s.prob.de_store_target_J / PMO_J_PER_KJ);
        goto done;
    }
    /* the trace: the found factor's fast run again (the same bits), then the dynamic plant */
    bl_run_result fast;
    if ((st = bench_trace_init(&tf, &s.load, err)) != PMO_OK ||
        (st = bench_trace_init(&td, &s.load, err)) != PMO_OK ||
        (st = ecms_simulate(&s.prob, opt, out->res.s, BL_PLANT_FAST, bench_trace_sample, &tf,
                            &fast, err)) != PMO_OK ||
        (st = ecms_simulate(&s.prob, opt, out->res.s, BL_PLANT_DYNAMIC, bench_trace_sample, &td,
                            &out->dyn, err)) != PMO_OK) {
        st = bench_run_failure(st, PMO_ERR_SOLVER);
        if (err != NULL) {
            err->code = st;
        }
        goto done;
    }
    out->wall_s = pmo_now_s() - t0_s;
    bench_text rep = {out->report, sizeof out->report, 0};
    ecms_report(out, opt, &rep);
    const char *dir = rq->in.out_dir;
    if ((st = bench_text_check(&rep, "ecms.txt", err)) != PMO_OK ||
        (st = pmo_mkdir(dir, err)) != PMO_OK ||
        (st = bench_write_trace(dir, &s.cyc, &tf, &td, NULL, NULL, err)) != PMO_OK ||
        (st = bench_write_file(dir, "ecms.txt", bench_print_text, out->report, err)) != PMO_OK) {
        goto done;
    }
    static const char *const ecms_csvs[] = {"trace.csv"};
    if (rq->in.mat && (st = mat_write_beside(dir, ecms_csvs, 1u, err)) != PMO_OK) {
        goto done;
    }
    bench_plot_outcome(dir, "ecms", "ECMS: fast and dynamic plant", false, &out->plot_made,
                       out->plot_note, sizeof out->plot_note);
done:
    bench_trace_free(&tf);
    bench_trace_free(&td);
    bench_setup_free(&s);
    return st;
}
