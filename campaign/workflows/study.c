/*
 * study.c -- the priority study (study.h).
 */
#include "study.h"

#include <inttypes.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cfg.h"
#include "config.h"
#include "manifest.h"
#include "overrides.h"
#include "pmo_io.h"
#include "pmo_util.h"
#include "rundir.h"
#include "units.h"

/* The plant's --set overrides: the run's recorded ones whose key the
 * study's do not name, then the study's.  PMO_ERR_PARSE when more than
 * PMOPT_MAX_SETS remain. */
static pmo_status merge_sets(const run_manifest *man, const char *const *sets, size_t n_sets,
                             const char **out, size_t *n_out, size_t *n_run, pmo_err *err)
{
    size_t n = 0;
    for (size_t k = 0; k < man->n_sets; ++k) {
        char key[PMOPT_SET_LEN], other[PMOPT_SET_LEN];
        overrides_set_key(man->sets[k], key, sizeof key);
        bool replaced = false;
        for (size_t j = 0; j < n_sets && !replaced; ++j) {
            overrides_set_key(sets[j], other, sizeof other);
            replaced = strcmp(key, other) == 0;
        }
        if (!replaced) {
            out[n++] = man->sets[k];
        }
    }
    *n_run = n;
    if (n + n_sets > PMOPT_MAX_SETS) {
        return pmo_fail(err, PMO_ERR_PARSE, "--set: %zu overrides with the run's %zu (expected at "
                                            "most %d in all)",
                        n_sets, n, PMOPT_MAX_SETS);
    }
    for (size_t j = 0; j < n_sets; ++j) {
        out[n++] = sets[j];
    }
    *n_out = n;
    return PMO_OK;
}

/* RUN/config.ini with the run's recorded overrides alone (a broken one is
 * the manifest's fault: "MANIFEST:LINE: ..."), then with the merged ones. */
static pmo_status load_plant(const char *cfg_path, const char *man_path, const run_manifest *man,
                             const char *const *sets, size_t n_sets, pmopt_config *cfg,
                             study_priority_result *res, pmo_err *err)
{
    const char *recorded[RUN_MANIFEST_MAX_SETS];
    for (size_t k = 0; k < man->n_sets && k < RUN_MANIFEST_MAX_SETS; ++k) {
        recorded[k] = man->sets[k];
    }
    pmo_status st = pmopt_config_load_set(cfg_path, recorded, man->n_sets, cfg, err);
    if (st != PMO_OK) {
        if (man->n_sets > 0 && strncmp(err->msg, "--set: ", 7) == 0) {
            char what[PMO_ERR_MSG_LEN];
            snprintf(what, sizeof what, "%s", err->msg + 7);
            pmo_fail(err, st, "%s:%zu: a recorded set_N does not load: %.400s", man_path,
                     cfg_find_line_in_file(man_path, "run", "set_1"), what);
        }
        return st;
    }
    const char *merged[PMOPT_MAX_SETS];
    size_t n = 0;
    if ((st = merge_sets(man, sets, n_sets, merged, &n, &res->n_run_sets, err)) != PMO_OK ||
        (st = pmopt_config_load_set(cfg_path, merged, n, cfg, err)) != PMO_OK) {
        return st;
    }
    res->n_sets = cfg->n_sets;
    for (size_t k = 0; k < cfg->n_sets; ++k) {
        snprintf(res->sets[k], sizeof res->sets[k], "%s", cfg->sets[k]);
    }
    return PMO_OK;
}

pmo_status campaign_study_priority(const char *run_dir, const char *out_dir_opt,
                                   const char *const *sets, size_t n_sets,
                                   study_priority_result *res, pmo_err *err)
{
    memset(res, 0, sizeof *res);
    char man_path[STUDY_PATH_LEN], cfg_path[STUDY_PATH_LEN];
    char *out_dir = res->out_dir;
    if (!rundir_path(man_path, sizeof man_path, run_dir, "manifest.ini") ||
        !rundir_path(cfg_path, sizeof cfg_path, run_dir, "config.ini") ||
        strlen(out_dir_opt != NULL ? out_dir_opt : run_dir) > STUDY_PATH_LEN - 100) {
        return pmo_fail(err, PMO_ERR_ARG, "RUN or --out DIR is longer than %d characters",
                        STUDY_PATH_LEN - 100);
    }
    if (out_dir_opt != NULL) {
        snprintf(out_dir, STUDY_PATH_LEN, "%s", out_dir_opt);
    } else {
        snprintf(out_dir, STUDY_PATH_LEN, "%s/study_priority", run_dir);
    }
    char pop[32], gens[32], where[STUDY_PATH_LEN + 32];
    char *overrides = res->overrides;
    pmopt_config *cfg = malloc(sizeof *cfg);
    study_env *env = malloc(sizeof *env);
    run_manifest *man = malloc(sizeof *man);
    study_case *cs = res->cases;
    bool have_env = false;
    pmo_status st = PMO_OK;
    if (cfg == NULL || env == NULL || man == NULL) {
        st = pmo_fail(err, PMO_ERR_NOMEM, "study: out of memory");
        goto done;
    }
    /* everything read and checked before anything is written */
    if ((st = run_manifest_read(man_path, man, err)) != PMO_OK) {
        goto done;
    }
    snprintf(pop, sizeof pop, man->has_pop ? "%zu" : "?", man->pop);
    snprintf(gens, sizeof gens, man->has_generations ? "%zu" : "?", man->generations);
    /* a run made before overrides existed has none */
    snprintf(overrides, sizeof res->overrides, "%s",
             man->overrides[0] != '\0' ? man->overrides : "none");
    size_t line = man->overrides[0] != '\0' ? cfg_find_line_in_file(man_path, "run", "overrides")
                                             : 0;
    if ((st = load_plant(cfg_path, man_path, man, sets, n_sets, cfg, res, err)) != PMO_OK) {
        goto done;
    }
    /* the sizing overrides apply after every --set: one of the keys they set
     * would be overwritten */
    if ((strstr(overrides, "sc_parallel=") != NULL &&
         (st = overrides_refuse_set(cfg, "supercap.sc_parallel", "the run's overrides set it",
                                "another key", err)) != PMO_OK) ||
        (strstr(overrides, "n_fc=") != NULL &&
         (st = overrides_refuse_set(cfg, "fuelcell.n_fc", "the run's overrides set it",
                                "another key", err)) != PMO_OK)) {
        goto done;
    }
    /* the cycle file the run read (recorded as an absolute path), checked by
     * content below */
    const char *cycle_override = NULL;
    if (man->cycle_file[0] != '\0' && strcmp(man->cycle_file, "nedc") != 0) {
        if (strcmp(man->cycle, "config") == 0) {
            snprintf(cfg->cycle.source, sizeof cfg->cycle.source, "%s", man->cycle_file);
        } else {
            cycle_override = man->cycle_file;
        }
    }
    snprintf(where, sizeof where, "%s:%zu", man_path, line);
    if ((st = overrides_apply(cfg, overrides, where, err)) != PMO_OK) {
        goto done;
    }
    for (size_t k = 0; k < STUDY_N_CASES; ++k) {
        pmopt_pick_expr ex;
        cs[k].rule = study_case_rule(k);
        if ((st = pmopt_pick_parse(study_case_rule(k), &ex, err)) != PMO_OK ||
            (st = pmopt_pick_from_run(run_dir, &ex, &cs[k].pf, &cs[k].pick, err)) != PMO_OK) {
            goto done;
        }
        if (!(fabs(cs[k].pf.design.ctrl.ts_s - cfg->sim.ts_s) <= 1e-12)) {
            st = pmo_fail(err, PMO_ERR_PARSE,
                          "%s:%zu: [settings] ts_s = %g differs from %s's [sim] ts_s = %g "
                          "(expected the run's own config)",
                          man_path, cfg_find_line_in_file(man_path, "settings", "ts_s"),
                          cs[k].pf.design.ctrl.ts_s, cfg_path, cfg->sim.ts_s);
            goto done;
        }
    }
    if ((st = study_env_init(env, cfg, cycle_override, err)) != PMO_OK) {
        st = pmo_as_input_error(st, err);
        goto done;
    }
    have_env = true;
    if (man->has_cycle_hash && cycle_content_hash(&env->cyc) != man->cycle_hash) {
        st = pmo_fail(err, PMO_ERR_PARSE,
                      "%s:%zu: cycle_hash %016" PRIx64 " differs from %s's %016" PRIx64
                      " (expected the cycle the run read, unchanged)",
                      man_path, cfg_find_line_in_file(man_path, "run", "cycle_hash"),
                      man->cycle_hash, man->cycle_file, cycle_content_hash(&env->cyc));
        goto done;
    }
    /* the baseline and its charge balance, before anything is written */
    design nonopt;
    study_nonoptimal(env, &nonopt);
    if ((st = study_simulate(env, &nonopt, NULL, &res->nonopt, err)) != PMO_OK) {
        goto done;
    }
    pmo_err cerr;
    pmo_err_clear(&cerr);
    res->cb_ok = study_charge_balance(env, &nonopt, &res->cb, &cerr) == PMO_OK;
    if (!res->cb_ok) {
        snprintf(res->cb_msg, sizeof res->cb_msg, "%s", cerr.msg);
    }
    const cb_fit *fit = res->cb_ok ? &res->cb.fit[CB_FUEL_KJ] : NULL;
    study_energy_of(&res->nonopt.res, fit, res->e_nonopt);
    if ((st = pmo_mkdir(out_dir, err)) != PMO_OK) {
        goto done;
    }
    for (size_t k = 0; k < STUDY_N_CASES; ++k) {
        char path[STUDY_PATH_LEN + 32];
        snprintf(path, sizeof path, "%s/trace_case%zu.csv", out_dir, k + 1);
        if ((st = study_simulate(env, &cs[k].pf.design, path, &cs[k].run, err)) != PMO_OK) {
            char tmp[PMO_ERR_MSG_LEN];
            snprintf(tmp, sizeof tmp, "%s", err->msg);
            pmo_fail(err, st, "case %zu (%s): simulation failed: %.400s", k + 1, study_case_rule(k),
                     tmp);
            goto done;
        }
        study_energy_of(&cs[k].run.res, fit, cs[k].e);
        snprintf(path, sizeof path, "%s/case%zu.ini", out_dir, k + 1);
        if ((st = pmopt_params_write(path, &cs[k].pf, err)) != PMO_OK) {
            goto done;
        }
    }
    if ((st = study_priority_csv(out_dir, cs, err)) != PMO_OK) {
        goto done;
    }
    pmo_err note;
    pmo_err_clear(&note);
    res->plots_made = study_priority_plot(out_dir, &note);
    snprintf(res->plot_note, sizeof res->plot_note, "%s", note.msg);
    st = study_priority_report(out_dir, run_dir, cfg,
                               cycle_override != NULL ? cycle_override : cfg->cycle.source, man,
                               pop, gens, res, err);
done:
    if (have_env) {
        study_env_destroy(env);
    }
    free(env);
    free(cfg);
    free(man);
    return st;
}
