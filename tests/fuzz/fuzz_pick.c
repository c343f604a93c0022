/*
 * fuzz_pick.c -- libFuzzer target for choosing a Pareto point (campaign/runfiles/pick.h):
 * the --by expression parser and the selection rules on a fuzzed front.
 *
 * Input: the first line is the --by expression ("knee", "weights=...",
 * "epsilon=...", "index=..."), the rest is a front.csv.  Pipeline:
 * pmopt_pick_parse, pmopt_front_parse, pmopt_pick_find_objectives,
 * pmopt_pick_select, then (when every decision variable has a column)
 * pmopt_pick_build with the non-optimal set's settings.  Properties:
 *   - errors are PMO_ERR_ARG / PMO_ERR_RANGE ("--by ..." messages) or
 *     PMO_ERR_PARSE with "fuzz.csv:LINE: ...";
 *   - a selection is a data row of the front; index=K selects the row whose
 *     'row' is K; epsilon=F selects a row with f2_penalty <= F and no such
 *     row has a smaller f1 (pick.h: minimum f1 among them, own units);
 *   - a built parameter set passes pm_params_validate.
 */
#define _POSIX_C_SOURCE 200809L /* getpid, stat: the scratch file of fuzz_util.h */
#include <math.h>
#include <stdint.h>
#include <string.h>

#include "front_io.h"
#include "fuzz_util.h"
#include "pick.h"

static void fz_check_error(pmo_status st, const pmo_err *err)
{
    if (st == PMO_ERR_PARSE) {
        fuzz_check_message(err->msg, "fuzz.csv");
    } else if (st != PMO_ERR_ARG && st != PMO_ERR_RANGE && st != PMO_ERR_NOMEM) {
        fuzz_fail("unexpected status", err->msg);
    }
}

static void fz_check_choice(const pmopt_front *fr, const pmopt_pick_objectives *obj,
                            const pmopt_pick_expr *ex, size_t index)
{
    if (index >= fr->n_rows) {
        fuzz_fail("selected row outside the front", ex->text);
    }
    if (ex->rule == PMOPT_PICK_INDEX &&
        pmopt_front_at(fr, index, obj->row_col) != (double)ex->index) {
        fuzz_fail("index=K selected another row", ex->text);
    }
    if (ex->rule == PMOPT_PICK_EPSILON) {
        double f1 = pmopt_front_at(fr, index, obj->col[0]);
        if (!(pmopt_front_at(fr, index, obj->col[1]) <= ex->f2_max)) {
            fuzz_fail("epsilon selected a row above F2MAX", ex->text);
        }
        for (size_t r = 0; r < fr->n_rows; ++r) {
            if (pmopt_front_at(fr, r, obj->col[1]) <= ex->f2_max &&
                pmopt_front_at(fr, r, obj->col[0]) < f1) {
                fuzz_fail("epsilon missed a row with a smaller f1", ex->text);
            }
        }
    }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const uint8_t *nl = size > 0 ? memchr(data, '\n', size) : NULL;
    size_t by_len = nl != NULL ? (size_t)(nl - data) : size;
    char *by = fuzz_cstring(data, by_len);
    pmopt_front *fr = malloc(sizeof *fr);
    pmopt_params_file *pf = malloc(sizeof *pf);
    pmopt_pick_result *res = malloc(sizeof *res);
    if (by == NULL || fr == NULL || pf == NULL || res == NULL) {
        goto done;
    }
    pmo_err err;
    pmo_err_clear(&err);
    pmopt_pick_expr ex;
    pmo_status st = pmopt_pick_parse(by, &ex, &err);
    if (st != PMO_OK) {
        if (st != PMO_ERR_ARG) {
            fuzz_fail("parse: unexpected status", err.msg);
        }
        goto done;
    }
    const char *text = nl != NULL ? (const char *)nl + 1 : "";
    size_t len = nl != NULL ? size - by_len - 1 : 0;
    st = pmopt_front_parse(text, len, "fuzz.csv", fr, &err);
    if (st != PMO_OK) {
        fz_check_error(st, &err);
        goto done;
    }
    pmopt_pick_objectives obj;
    st = pmopt_pick_find_objectives(fr, "fuzz.csv", &obj, &err);
    size_t index = SIZE_MAX;
    if (st == PMO_OK) {
        st = pmopt_pick_select(fr, &obj, &ex, &index, &err);
    }
    if (st == PMO_OK) {
        fz_check_choice(fr, &obj, &ex, index);
        size_t var_col[DESIGN_N_VEC];
        if (pmopt_pick_find_vars(fr, "fuzz.csv", var_col, &err) == PMO_OK) {
            run_manifest man;
            run_manifest_init(&man);
            snprintf(man.config, sizeof man.config, "fuzz");
            st = pmopt_pick_build(fr, "fuzz.csv", &obj, var_col, index, &man, "run", &ex, pf,
                                  res, &err);
            if (st == PMO_OK && design_validate(&pf->design, NULL) != PM_OK) {
                fuzz_fail("built a set that pm_params_validate rejects", NULL);
            }
            if (st == PMO_OK && res->index != index) {
                fuzz_fail("result names another row", NULL);
            }
        }
    }
    if (st != PMO_OK) {
        fz_check_error(st, &err);
    }
    pmopt_front_free(fr);
done:
    free(res);
    free(pf);
    free(fr);
    free(by);
    return 0;
}
