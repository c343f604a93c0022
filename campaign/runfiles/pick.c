/*
 * pick.c -- choosing one point of a campaign's Pareto front (pick.h has the
 * rules and their exact definitions).  The front is small (one population's
 * non-dominated rows): every rule is one pass over the rows in increasing
 * 'row' order, so the lower row number wins every tie without comparing
 * doubles for equality.  The knee's hyperplane through the M <= 3 extreme
 * points is an M x M linear solve by Gaussian elimination with partial
 * pivoting.  Objective values are in the front's own units (f1 in kJ or g,
 * f2 in its own); distances are in normalised units.
 * manifest.ini is read with cfg after blanking (line count kept, so that
 * cfg's FILE:LINE stays right) the sections and [run] keys pick does not
 * use: the campaign may record more without breaking pick.
 */
#include "pick.h"

#include <inttypes.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cfg.h"
#include "pmo_util.h"

/* Normalised distances below this count as zero (on the hyperplane). */
#define PICK_KNEE_TOL 1e-12
/* Pivots below this mean the extremes do not span a hyperplane. */
#define PICK_PIVOT_TOL 1e-12
/* inih's line limit (cfg.h) is well above any manifest line we keep. */

static const char *const pick_expected =
    "expected knee, weights=W1,W2[,W3], epsilon=F2MAX, index=K or sustaining[=TOL_kJ]";

/* ---- number formatting ---- */

void pmopt_pick_format_double(double v, char *buf, size_t n)
{
    for (int p = 1; p <= 17; ++p) {
        snprintf(buf, n, "%.*g", p, v);
        double back = strtod(buf, NULL);
        /* plain notation where %g would use an exponent only for lack of
         * digits (3300 rather than 3.3e+03) */
        bool plain = strchr(buf, 'e') == NULL || fabs(v) < 1e-4 || fabs(v) >= 1e16;
        if (memcmp(&back, &v, sizeof v) == 0 && plain) {
            return;
        }
    }
    snprintf(buf, n, "%.17g", v);
}

/* ---- --by expressions ---- */

static pmo_status parse_weights(const char *text, const char *list, pmopt_pick_expr *ex,
                                pmo_err *err)
{
    size_t n = 0;
    double sum = 0.0;
    const char *p = list;
    for (;;) {
        const char *comma = strchr(p, ',');
        size_t len = comma != NULL ? (size_t)(comma - p) : strlen(p);
        if (n == PMOPT_PICK_MAX_OBJ) {
            return pmo_fail(err, PMO_ERR_ARG, "--by '%s': more than %d weights (%s)", text,
                            PMOPT_PICK_MAX_OBJ, pick_expected);
        }
        char buf[64];
        double w = 0.0;
        if (len == 0 || len >= sizeof buf) {
            return pmo_fail(err, PMO_ERR_ARG, "--by '%s': weight %zu is empty or too long (%s)",
                            text, n + 1, pick_expected);
        }
        memcpy(buf, p, len);
        buf[len] = '\0';
        if (!cfg_parse_double(buf, &w)) {
            return pmo_fail(err, PMO_ERR_ARG,
                            "--by '%s': weight %zu '%s' is not a number (expected finite "
                            "weights >= 0, one per objective)",
                            text, n + 1, buf);
        }
        if (w < 0.0) {
            return pmo_fail(err, PMO_ERR_ARG,
                            "--by '%s': weight %zu is negative (expected weights >= 0)", text,
                            n + 1);
        }
        ex->weights[n++] = w;
        sum += w;
        if (comma == NULL) {
            break;
        }
        p = comma + 1;
    }
    if (n < 2) {
        return pmo_fail(err, PMO_ERR_ARG,
                        "--by '%s': %zu weight (expected one per objective: W1,W2 or W1,W2,W3)",
                        text, n);
    }
    if (!(sum > 0.0) || !isfinite(sum)) {
        return pmo_fail(err, PMO_ERR_ARG,
                        "--by '%s': the weights sum to %g (expected weights >= 0, not all 0)", text,
                        sum);
    }
    ex->n_weights = n;
    size_t w = (size_t)snprintf(ex->text, sizeof ex->text, "weights=");
    for (size_t i = 0; i < n && w < sizeof ex->text; ++i) {
        char num[32];
        pmopt_pick_format_double(ex->weights[i], num, sizeof num);
        w += (size_t)snprintf(ex->text + w, sizeof ex->text - w, "%s%s", i > 0 ? "," : "", num);
    }
    return PMO_OK;
}

pmo_status pmopt_pick_parse(const char *text, pmopt_pick_expr *ex, pmo_err *err)
{
    memset(ex, 0, sizeof *ex);
    if (text == NULL || text[0] == '\0') {
        return pmo_fail(err, PMO_ERR_ARG, "--by '': empty rule (%s)", pick_expected);
    }
    if (strlen(text) >= PMOPT_PICK_TEXT_LEN) {
        return pmo_fail(err, PMO_ERR_ARG, "--by: expression of %zu characters (expected < %d)",
                        strlen(text), PMOPT_PICK_TEXT_LEN);
    }
    if (strcmp(text, "knee") == 0) {
        ex->rule = PMOPT_PICK_KNEE;
        snprintf(ex->text, sizeof ex->text, "knee");
        return PMO_OK;
    }
    if (strncmp(text, "weights=", 8) == 0) {
        ex->rule = PMOPT_PICK_WEIGHTS;
        return parse_weights(text, text + 8, ex, err);
    }
    if (strncmp(text, "epsilon=", 8) == 0) {
        ex->rule = PMOPT_PICK_EPSILON;
        if (!cfg_parse_double(text + 8, &ex->f2_max)) {
            return pmo_fail(err, PMO_ERR_ARG,
                            "--by '%s': F2MAX '%s' is not a number (expected epsilon=F2MAX, "
                            "the largest f2 allowed)",
                            text, text + 8);
        }
        char num[32];
        pmopt_pick_format_double(ex->f2_max, num, sizeof num);
        snprintf(ex->text, sizeof ex->text, "epsilon=%s", num);
        return PMO_OK;
    }
    if (strcmp(text, "sustaining") == 0) {
        ex->rule = PMOPT_PICK_SUSTAINING;
        ex->tol_kJ = NAN;
        snprintf(ex->text, sizeof ex->text, "sustaining");
        return PMO_OK;
    }
    if (strncmp(text, "sustaining=", 11) == 0) {
        ex->rule = PMOPT_PICK_SUSTAINING;
        if (!cfg_parse_double(text + 11, &ex->tol_kJ) || !(ex->tol_kJ > 0.0)) {
            return pmo_fail(err, PMO_ERR_ARG,
                            "--by '%s': TOL '%s' is not a number > 0 (expected sustaining=TOL, "
                            "the largest |de_store_kJ| allowed in kJ)",
                            text, text + 11);
        }
        char num[32];
        pmopt_pick_format_double(ex->tol_kJ, num, sizeof num);
        snprintf(ex->text, sizeof ex->text, "sustaining=%s", num);
        return PMO_OK;
    }
    if (strncmp(text, "index=", 6) == 0) {
        ex->rule = PMOPT_PICK_INDEX;
        const char *k = text + 6;
        size_t v = 0, nd = 0;
        for (; k[nd] >= '0' && k[nd] <= '9'; ++nd) {
            if (v > PMOPT_PICK_MAX_ROW) {
                break;
            }
            v = v * 10 + (size_t)(k[nd] - '0');
        }
        if (nd == 0 || k[nd] != '\0' || v > PMOPT_PICK_MAX_ROW) {
            return pmo_fail(err, PMO_ERR_ARG,
                            "--by '%s': K '%s' is not a row number (expected index=K, K a "
                            "decimal integer 0 .. %u)",
                            text, k, PMOPT_PICK_MAX_ROW);
        }
        ex->index = v;
        snprintf(ex->text, sizeof ex->text, "index=%zu", v);
        return PMO_OK;
    }
    return pmo_fail(err, PMO_ERR_ARG, "--by '%s': unknown rule (%s)", text, pick_expected);
}

/* ---- the front ---- */

typedef struct row_order {
    size_t row;
    size_t index;
} row_order;

static int row_order_cmp(const void *a, const void *b)
{
    const row_order *x = a, *y = b;
    return x->row < y->row ? -1 : x->row > y->row ? 1 : 0;
}

/* The data rows sorted by their 'row' value (checked by find_objectives). */
static pmo_status sorted_rows(const pmopt_front *fr, size_t row_col, row_order **out, pmo_err *err)
{
    row_order *o = malloc(fr->n_rows * sizeof *o);
    if (o == NULL) {
        return pmo_fail(err, PMO_ERR_NOMEM, "pick: out of memory for %zu rows", fr->n_rows);
    }
    for (size_t r = 0; r < fr->n_rows; ++r) {
        o[r].row = (size_t)pmopt_front_at(fr, r, row_col);
        o[r].index = r;
    }
    qsort(o, fr->n_rows, sizeof *o, row_order_cmp);
    *out = o;
    return PMO_OK;
}

/* "f<digits>_" prefix: the objective number, else 0 (f1_sustain_* is the
 * charge-corrected f1, not an objective). */
static unsigned objective_number(const char *name)
{
    if (name[0] != 'f' || name[1] < '1' || name[1] > '9' ||
        strncmp(name, "f1_sustain_", 11) == 0) {
        return 0;
    }
    unsigned k = 0;
    size_t i = 1;
    for (; name[i] >= '0' && name[i] <= '9' && k < 1000; ++i) {
        k = k * 10 + (unsigned)(name[i] - '0');
    }
    return name[i] == '_' ? k : 0;
}

pmo_status pmopt_pick_find_objectives(const pmopt_front *fr, const char *name,
                                      pmopt_pick_objectives *obj, pmo_err *err)
{
    memset(obj, 0, sizeof *obj);
    bool have[PMOPT_PICK_MAX_OBJ] = {false, false, false};
    for (size_t c = 0; c < fr->n_cols; ++c) {
        unsigned k = objective_number(fr->names[c]);
        if (k == 0) {
            continue;
        }
        if (k > PMOPT_PICK_MAX_OBJ) {
            return pmo_fail(err, PMO_ERR_PARSE,
                            "%s:1: objective column '%s' (expected at most %d objectives: "
                            "f1_<what>, f2_<what>, f3_<what>)",
                            name, fr->names[c], PMOPT_PICK_MAX_OBJ);
        }
        if (have[k - 1]) {
            return pmo_fail(err, PMO_ERR_PARSE,
                            "%s:1: second f%u objective column '%s' (expected one)", name, k,
                            fr->names[c]);
        }
        have[k - 1] = true;
        obj->col[k - 1] = c;
    }
    if (!have[0] || !have[1]) {
        return pmo_fail(err, PMO_ERR_PARSE,
                        "%s:1: no %s column (expected the objectives f1_<what> and f2_<what>)",
                        name, !have[0] ? "f1_<what>" : "f2_<what>");
    }
    obj->n_obj = have[2] ? 3 : 2;
    obj->row_col = 0;
    for (size_t i = 0; i < obj->n_obj; ++i) {
        char dyn[PMOPT_FRONT_NAME_LEN + 8];
        snprintf(dyn, sizeof dyn, "dyn_%s", fr->names[obj->col[i]]);
        obj->dyn_col[i] = pmopt_front_col(fr, dyn);
    }
    for (size_t i = obj->n_obj; i < PMOPT_PICK_MAX_OBJ; ++i) {
        obj->dyn_col[i] = -1;
    }
    obj->de_store_col = pmopt_front_col(fr, "de_store_kJ");
    if (fr->n_rows == 0) {
        return pmo_fail(err, PMO_ERR_PARSE,
                        "%s:1: the front has no rows (expected at least one feasible "
                        "non-dominated row)",
                        name);
    }
    for (size_t r = 0; r < fr->n_rows; ++r) {
        double v = pmopt_front_at(fr, r, obj->row_col), ip = 0.0;
        if (!(v >= 0.0 && v <= (double)PMOPT_PICK_MAX_ROW) || modf(v, &ip) != 0.0) {
            return pmo_fail(err, PMO_ERR_PARSE, "%s:%zu: row %g (expected an integer 0 .. %u)",
                            name, r + 2, v, PMOPT_PICK_MAX_ROW);
        }
        for (size_t i = 0; i < obj->n_obj; ++i) {
            double f = pmopt_front_at(fr, r, obj->col[i]);
            if (!isfinite(f)) {
                return pmo_fail(err, PMO_ERR_PARSE,
                                "%s:%zu: %s is %g (expected a finite objective value)", name, r + 2,
                                fr->names[obj->col[i]], f);
            }
        }
    }
    row_order *o = NULL;
    pmo_status st = sorted_rows(fr, obj->row_col, &o, err);
    if (st != PMO_OK) {
        return st;
    }
    for (size_t k = 1; k < fr->n_rows; ++k) {
        if (o[k].row == o[k - 1].row) {
            size_t a = o[k].index < o[k - 1].index ? o[k].index : o[k - 1].index;
            size_t b = o[k].index < o[k - 1].index ? o[k - 1].index : o[k].index;
            st = pmo_fail(err, PMO_ERR_PARSE,
                          "%s:%zu: row %zu repeats line %zu (expected distinct row numbers)", name,
                          b + 2, o[k].row, a + 2);
            break;
        }
    }
    free(o);
    return st;
}

pmo_status pmopt_pick_find_vars(const pmopt_front *fr, const char *name,
                                size_t var_col[DESIGN_N_VEC], pmo_err *err)
{
    for (size_t i = 0; i < DESIGN_N_VEC; ++i) {
        design_field_desc fd;
        design_field(i, &fd);
        const char *field = fd.name;
        long c = pmopt_front_col(fr, field);
        if (c < 0) {
            return pmo_fail(err, PMO_ERR_PARSE,
                            "%s:1: no column '%s' (expected all %d decision variables of pm.h "
                            "after 'row')",
                            name, field, DESIGN_N_VEC);
        }
        var_col[i] = (size_t)c;
    }
    return PMO_OK;
}

/* ---- selection ---- */

typedef struct pick_norm {
    double lo[PMOPT_PICK_MAX_OBJ];
    double span[PMOPT_PICK_MAX_OBJ]; /* max - min; 0 for a constant objective */
} pick_norm;

static void norm_init(const pmopt_front *fr, const pmopt_pick_objectives *obj, pick_norm *nm)
{
    for (size_t i = 0; i < obj->n_obj; ++i) {
        double lo = pmopt_front_at(fr, 0, obj->col[i]), hi = lo;
        for (size_t r = 1; r < fr->n_rows; ++r) {
            double f = pmopt_front_at(fr, r, obj->col[i]);
            lo = f < lo ? f : lo;
            hi = f > hi ? f : hi;
        }
        nm->lo[i] = lo;
        nm->span[i] = hi - lo;
    }
}

static double norm_at(const pmopt_front *fr, const pmopt_pick_objectives *obj, const pick_norm *nm,
                      size_t r, size_t i)
{
    if (!(nm->span[i] > 0.0)) {
        return 0.0;
    }
    return (pmopt_front_at(fr, r, obj->col[i]) - nm->lo[i]) / nm->span[i];
}

static size_t pick_utopia(const pmopt_front *fr, const pmopt_pick_objectives *obj,
                          const pick_norm *nm, const row_order *o)
{
    size_t best = o[0].index;
    double best_d2 = INFINITY;
    for (size_t k = 0; k < fr->n_rows; ++k) {
        double d2 = 0.0;
        for (size_t i = 0; i < obj->n_obj; ++i) {
            double u = norm_at(fr, obj, nm, o[k].index, i);
            d2 += u * u;
        }
        if (d2 < best_d2) {
            best_d2 = d2;
            best = o[k].index;
        }
    }
    return best;
}


static size_t pick_knee(const pmopt_front *fr, const pmopt_pick_objectives *obj,
                        const pick_norm *nm, const row_order *o)
{
    const size_t m = obj->n_obj;
    if (fr->n_rows < 3) {
        return pick_utopia(fr, obj, nm, o);
    }
    for (size_t i = 0; i < m; ++i) {
        if (!(nm->span[i] > 0.0)) {
            return pick_utopia(fr, obj, nm, o);
        }
    }
    /* extreme point of objective i: its minimum (lowest row on ties) */
    double a[PMOPT_PICK_MAX_OBJ * PMOPT_PICK_MAX_OBJ];
    for (size_t i = 0; i < m; ++i) {
        size_t e = o[0].index;
        double best = INFINITY;
        for (size_t k = 0; k < fr->n_rows; ++k) {
            double f = pmopt_front_at(fr, o[k].index, obj->col[i]);
            if (f < best) {
                best = f;
                e = o[k].index;
            }
        }
        for (size_t j = 0; j < m; ++j) {
            a[i * m + j] = norm_at(fr, obj, nm, e, j);
        }
    }
    double n[PMOPT_PICK_MAX_OBJ] = {0.0, 0.0, 0.0};
    double ones[PMOPT_PICK_MAX_OBJ] = {1.0, 1.0, 1.0};
    /* a pivot of at least PICK_PIVOT_TOL: "> the next double below it" */
    if (!pmo_solve_dense(m, a, ones, n, nextafter(PICK_PIVOT_TOL, 0.0))) {
        return pick_utopia(fr, obj, nm, o);
    }
    double len = 0.0;
    for (size_t j = 0; j < m; ++j) {
        len += n[j] * n[j];
    }
    len = sqrt(len);
    size_t knee = o[0].index;
    double best_d = -INFINITY;
    for (size_t k = 0; k < fr->n_rows; ++k) {
        double dot = 0.0;
        for (size_t j = 0; j < m; ++j) {
            dot += n[j] * norm_at(fr, obj, nm, o[k].index, j);
        }
        double d = (1.0 - dot) / len;
        if (d > best_d) {
            best_d = d;
            knee = o[k].index;
        }
    }
    if (!(best_d > PICK_KNEE_TOL)) {
        return pick_utopia(fr, obj, nm, o);
    }
    return knee;
}

pmo_status pmopt_pick_select(const pmopt_front *fr, const pmopt_pick_objectives *obj,
                             const pmopt_pick_expr *ex, size_t *index, pmo_err *err)
{
    if (fr->n_rows == 0) {
        return pmo_fail(err, PMO_ERR_RANGE, "--by '%s' selects nothing (the front is empty)",
                        ex->text);
    }
    if (ex->rule == PMOPT_PICK_WEIGHTS && ex->n_weights != obj->n_obj) {
        return pmo_fail(err, PMO_ERR_ARG,
                        "--by '%s': %zu weights for %zu objectives (expected one weight per "
                        "objective column)",
                        ex->text, ex->n_weights, obj->n_obj);
    }
    row_order *o = NULL;
    pmo_status st = sorted_rows(fr, obj->row_col, &o, err);
    if (st != PMO_OK) {
        return st;
    }
    pick_norm nm;
    norm_init(fr, obj, &nm);
    bool found = false;
    size_t choice = 0;
    switch (ex->rule) {
    case PMOPT_PICK_KNEE:
        choice = pick_knee(fr, obj, &nm, o);
        found = true;
        break;
    case PMOPT_PICK_WEIGHTS: {
        double sum = 0.0;
        for (size_t i = 0; i < ex->n_weights; ++i) {
            sum += ex->weights[i];
        }
        double best = INFINITY;
        for (size_t k = 0; k < fr->n_rows; ++k) {
            double s = 0.0;
            for (size_t i = 0; i < obj->n_obj; ++i) {
                s += ex->weights[i] / sum * norm_at(fr, obj, &nm, o[k].index, i);
            }
            if (s < best) {
                best = s;
                choice = o[k].index;
                found = true;
            }
        }
        break;
    }
    case PMOPT_PICK_EPSILON: {
        double best = INFINITY, f2_min = INFINITY;
        for (size_t k = 0; k < fr->n_rows; ++k) {
            double f1 = pmopt_front_at(fr, o[k].index, obj->col[0]);
            double f2 = pmopt_front_at(fr, o[k].index, obj->col[1]);
            f2_min = f2 < f2_min ? f2 : f2_min;
            if (f2 <= ex->f2_max && (!found || f1 < best)) {
                best = f1;
                choice = o[k].index;
                found = true;
            }
        }
        if (!found) {
            st = pmo_fail(err, PMO_ERR_RANGE,
                          "--by '%s' selects nothing (no row has %s <= %g; the "
                          "smallest on the front is %.17g)",
                          ex->text, fr->names[obj->col[1]], ex->f2_max, f2_min);
        }
        break;
    }
    case PMOPT_PICK_SUSTAINING: {
        if (obj->de_store_col < 0) {
            st = pmo_fail(err, PMO_ERR_ARG,
                          "--by '%s': the front has no de_store_kJ column (expected a front "
                          "written by pmopt 2 or later)",
                          ex->text);
            break;
        }
        if (!(ex->tol_kJ > 0.0)) {
            st = pmo_fail(err, PMO_ERR_ARG, "--by '%s': no tolerance (expected sustaining=TOL)",
                          ex->text);
            break;
        }
        double best = INFINITY, de_min = INFINITY;
        for (size_t k = 0; k < fr->n_rows; ++k) {
            double f1 = pmopt_front_at(fr, o[k].index, obj->col[0]);
            double de = fabs(pmopt_front_at(fr, o[k].index, (size_t)obj->de_store_col));
            de_min = de < de_min ? de : de_min;
            if (de <= ex->tol_kJ && (!found || f1 < best)) {
                best = f1;
                choice = o[k].index;
                found = true;
            }
        }
        if (!found) {
            st = pmo_fail(err, PMO_ERR_RANGE,
                          "--by '%s' selects nothing (no row has |de_store_kJ| <= %g kJ; the "
                          "smallest on the front is %.6g kJ: a larger TOL, a longer search, or "
                          "formulation = sustaining)",
                          ex->text, ex->tol_kJ, de_min);
        }
        break;
    }
    case PMOPT_PICK_INDEX:
        for (size_t k = 0; k < fr->n_rows && !found; ++k) {
            if (o[k].row == ex->index) {
                choice = o[k].index;
                found = true;
            }
        }
        if (!found) {
            st = pmo_fail(err, PMO_ERR_RANGE,
                          "--by '%s' selects nothing (no row %zu; the front has %zu rows "
                          "numbered %zu .. %zu)",
                          ex->text, ex->index, fr->n_rows, o[0].row, o[fr->n_rows - 1].row);
        }
        break;
    }
    free(o);
    if (st == PMO_OK) {
        *index = choice;
    }
    return st;
}

double pmopt_pick_straightness(const pmopt_front *fr, const pmopt_pick_objectives *obj)
{
    size_t n = fr->n_rows;
    if (n < 3) {
        return NAN;
    }
    double *x = malloc(2 * n * sizeof *x);
    if (x == NULL) {
        return NAN;
    }
    for (size_t r = 0; r < n; ++r) {
        x[r] = pmopt_front_at(fr, r, obj->col[0]);
        x[n + r] = pmopt_front_at(fr, r, obj->col[1]);
    }
    double slope = 0.0, icpt = 0.0, r2 = NAN;
    if (!pmo_linear_fit(x, x + n, n, &slope, &icpt, &r2)) {
        r2 = NAN;
    }
    free(x);
    return r2;
}

pmo_status pmopt_pick_resolve(pmopt_pick_expr *ex, const run_manifest *man, const char *man_path,
                              pmo_err *err)
{
    if (ex->rule != PMOPT_PICK_SUSTAINING || !isnan(ex->tol_kJ)) {
        return PMO_OK;
    }
    if (!man->has_sustain_tol || !(man->sustain_tol_kJ > 0.0)) {
        return pmo_fail(err, PMO_ERR_PARSE,
                        "%s:1: no sustain_tol_kJ in [run] (expected a run of this pmopt, or "
                        "--by sustaining=TOL)",
                        man_path);
    }
    ex->tol_kJ = man->sustain_tol_kJ;
    char num[32];
    pmopt_pick_format_double(ex->tol_kJ, num, sizeof num);
    snprintf(ex->text, sizeof ex->text, "sustaining=%s", num);
    return PMO_OK;
}

/* ---- the parameter set ---- */

pmo_status pmopt_pick_build(const pmopt_front *fr, const char *name,
                            const pmopt_pick_objectives *obj, const size_t var_col[DESIGN_N_VEC],
                            size_t index, const run_manifest *man, const char *run_dir,
                            const pmopt_pick_expr *ex, pmopt_params_file *pf,
                            pmopt_pick_result *res, pmo_err *err)
{
    if (index >= fr->n_rows) {
        return pmo_fail(err, PMO_ERR_ARG, "%s: row index %zu of %zu", name, index, fr->n_rows);
    }
    memset(res, 0, sizeof *res);
    res->index = index;
    res->line = index + 2;
    res->row = (size_t)pmopt_front_at(fr, index, obj->row_col);
    res->n_obj = obj->n_obj;
    for (size_t i = 0; i < obj->n_obj; ++i) {
        snprintf(res->name[i], sizeof res->name[i], "%s", fr->names[obj->col[i]]);
        res->f[i] = pmopt_front_at(fr, index, obj->col[i]);
        res->dyn[i] = NAN;
        if (obj->dyn_col[i] >= 0) {
            snprintf(res->dyn_name[i], sizeof res->dyn_name[i], "%s", fr->names[obj->dyn_col[i]]);
            res->dyn[i] = pmopt_front_at(fr, index, (size_t)obj->dyn_col[i]);
        }
    }

    snprintf(res->by, sizeof res->by, "%s", ex->text);
    res->de_store_kJ = obj->de_store_col >= 0
                           ? pmopt_front_at(fr, index, (size_t)obj->de_store_col)
                           : NAN;
    res->f1_sustain = NAN;
    const struct {
        const char *col;
        double *to;
    } acc[] = {{"fuel_kJ", &res->fuel_kJ},     {"h2_g", &res->h2_g},
               {"j_fc_kJ", &res->j_fc_kJ},     {"e_total_kJ", &res->e_total_kJ},
               {"fuel_sustain_kJ", &res->fuel_sustain_kJ}};
    for (size_t k = 0; k < sizeof acc / sizeof acc[0]; ++k) {
        long c = pmopt_front_col(fr, acc[k].col);
        *acc[k].to = c >= 0 ? pmopt_front_at(fr, index, (size_t)c) : NAN;
    }
    for (size_t c = 0; c < fr->n_cols; ++c) {
        if (strncmp(fr->names[c], "f1_sustain_", 11) == 0) {
            snprintf(res->sustain_name, sizeof res->sustain_name, "%s", fr->names[c]);
            res->f1_sustain = pmopt_front_at(fr, index, c);
        }
    }
    double x[DESIGN_N_VEC];
    for (size_t i = 0; i < DESIGN_N_VEC; ++i) {
        x[i] = pmopt_front_at(fr, index, var_col[i]);
    }
    pmopt_params_file out;
    memset(&out, 0, sizeof out);
    out.design.ctrl = man->settings;
    design_from_vector(&out.design, x);
    size_t bad = 0;
    double lo = 0.0, hi = 0.0;
    if (!pmopt_params_in_range(&out, &bad, &lo, &hi)) {
        design_field_desc fd;
        bool known = design_field(bad, &fd);
        return pmo_fail(err, PMO_ERR_PARSE,
                        "%s:%zu: row %zu: %s = %.17g outside %g .. %g (expected what a parameter "
                        "file may hold)",
                        name, res->line, res->row, known ? fd.name : "?",
                        design_get(&out.design, bad), lo, hi);
    }
    pm_status ps = design_validate(&out.design, &bad);
    if (ps != PM_OK) {
        design_field_desc fd;
        bool known = design_field(bad, &fd);
        return pmo_fail(err, PMO_ERR_PARSE,
                        "%s:%zu: row %zu: %s (%s%s): %s (expected a set that pm_params_validate "
                        "accepts: i_bat_min_A <= i_bat_max_A, b_min < b_max, sc_min <= "
                        "sc_opt_low < sc_opt_high <= sc_max, ...)",
                        name, res->line, res->row, known ? fd.name : "?", known ? fd.group : "?",
                        bad >= DESIGN_N_VEC ? ", from manifest.ini [settings]" : "",
                        pm_status_str(ps));
    }

    /* provenance: the identifying items first (params_io cuts long lines) */
    char *p = out.provenance;
    const size_t cap = sizeof out.provenance;
    size_t w = 0;
    char num[64];
    pmo_appendf(p, cap, &w, "run=%s row=%zu", run_dir, res->row);
    pmo_appendf(p, cap, &w, " by=%s", ex->text);
    for (size_t i = 0; i < res->n_obj; ++i) {
        snprintf(num, sizeof num, "%.10g", res->f[i]);
        pmo_appendf(p, cap, &w, " %s=%s", res->name[i], num);
    }
    pmo_appendf(p, cap, &w, " config=%s", man->config);
    if (man->has_config_hash) {
        pmo_appendf(p, cap, &w, " config_hash=%016" PRIx64, man->config_hash);
    }
    if (man->has_seed) {
        pmo_appendf(p, cap, &w, " seed=%zu", man->seed);
    }
    for (size_t i = 0; i < res->n_obj; ++i) {
        if (isfinite(res->dyn[i])) {
            snprintf(num, sizeof num, "%.10g", res->dyn[i]);
            pmo_appendf(p, cap, &w, " %s=%s", res->dyn_name[i], num);
        }
    }
    *pf = out;
    return PMO_OK;
}

pmo_status pmopt_pick_from_run(const char *run_dir, const pmopt_pick_expr *ex,
                               pmopt_params_file *pf, pmopt_pick_result *res, pmo_err *err)
{
    double r2;
    return pmopt_pick_from_run_ex(run_dir, ex, pf, res, &r2, err);
}

pmo_status pmopt_pick_from_run_ex(const char *run_dir, const pmopt_pick_expr *ex_in,
                                  pmopt_params_file *pf, pmopt_pick_result *res,
                                  double *straight_r2, pmo_err *err)
{
    *straight_r2 = NAN;
    pmopt_pick_expr exr = *ex_in;
    pmopt_pick_expr *ex = &exr;
    char front_path[PMOPT_PICK_PATH_LEN], man_path[PMOPT_PICK_PATH_LEN];
    int a = snprintf(front_path, sizeof front_path, "%s/front.csv", run_dir);
    int b = snprintf(man_path, sizeof man_path, "%s/manifest.ini", run_dir);
    if (a < 0 || b < 0 || (size_t)a >= sizeof front_path || (size_t)b >= sizeof man_path) {
        return pmo_fail(err, PMO_ERR_ARG, "run directory name of %zu characters (expected < %d)",
                        strlen(run_dir), PMOPT_PICK_PATH_LEN - 16);
    }
    run_manifest *man = malloc(sizeof *man);
    pmopt_front *fr = calloc(1, sizeof *fr);
    pmo_status st = PMO_ERR_NOMEM;
    if (man == NULL || fr == NULL) {
        pmo_fail(err, st, "pick: out of memory");
        goto done;
    }
    st = run_manifest_read(man_path, man, err);
    if (st != PMO_OK || (st = pmopt_pick_resolve(ex, man, man_path, err)) != PMO_OK) {
        goto done;
    }
    st = pmopt_front_read(front_path, fr, err);
    if (st != PMO_OK) {
        goto done;
    }
    pmopt_pick_objectives obj;
    st = pmopt_pick_find_objectives(fr, front_path, &obj, err);
    if (st != PMO_OK) {
        goto done;
    }
    size_t var_col[DESIGN_N_VEC];
    st = pmopt_pick_find_vars(fr, front_path, var_col, err);
    if (st != PMO_OK) {
        goto done;
    }
    *straight_r2 = pmopt_pick_straightness(fr, &obj);
    size_t index = 0;
    st = pmopt_pick_select(fr, &obj, ex, &index, err);
    if (st != PMO_OK) {
        goto done;
    }
    st = pmopt_pick_build(fr, front_path, &obj, var_col, index, man, run_dir, ex, pf, res, err);
done:
    if (fr != NULL) {
        pmopt_front_free(fr);
    }
    free(fr);
    free(man);
    return st;
}
