/*
 * pick.h -- choosing one point of a campaign's Pareto front ('pmopt pick').
 *
 * Input: a run directory RUN written by 'pmopt optimize': RUN/front.csv (the
 * feasible non-dominated rows, layout in front_io.h) and RUN/manifest.ini
 * ([run] config, config_hash, seed, ...; [settings] the fixed controller
 * settings ts_s, i_deadband_A, i_hyst_A, soc_hyst of the run).  Output: the
 * chosen row's DESIGN_N_VEC decision variables as a controller parameter set
 * (params_io.h) with the run's fixed settings and a provenance line.
 *
 * Objectives are the columns f1_<what> (exactly one, e.g. f1_fuel_kJ),
 * f2_<what> (f2_penalty, f2_fc_degradation_pct, ...) and, when present, one
 * f3_<what>: M = 2 or 3, all minimised (f1_sustain_<unit>, the
 * charge-corrected f1, is not an objective column).
 * Normalisation over the front: fn_i = (f_i - min_i) / (max_i - min_i), so
 * that fn_i is in [0, 1]; an objective that is constant over the front
 * (max_i == min_i) has fn_i = 0 for every row.
 *
 * Rules (the --by expression):
 *   knee              The row farthest below the hyperplane through the M
 *                     extreme points, in normalised space.  Extreme point
 *                     E_i = the row of minimum f_i.  The hyperplane is
 *                     {fn : n . fn = 1} with n solving E n = 1 (E's rows are
 *                     the extremes' fn); for a 2-objective front it is the
 *                     chord fn1 + fn2 = 1 between the two ends.  The distance
 *                     below it (on the side of the utopia point 0) is
 *                     d = (1 - n . fn) / |n|; the knee maximises d.  When the
 *                     front has fewer than 3 rows, an objective is constant,
 *                     the extremes do not span a hyperplane (|pivot| < 1e-12)
 *                     or no row lies below it by more than 1e-12 (a straight
 *                     or concave front), the knee is the row nearest the
 *                     utopia point: minimum of sum_i fn_i^2.
 *   weights=W1,W2[,W3] One weight per objective, each finite and >= 0, not
 *                     all 0, divided by their sum; minimises sum_i w_i fn_i.
 *                     weights=1,0 is the row of minimum f1.
 *   epsilon=F2MAX     Minimum f1 (own units) among rows with f2 <= F2MAX
 *                     (f2's own units); no such row: "selects nothing".
 *   sustaining[=TOL]  Minimum f1 among the rows whose stored-energy change
 *                     |de_store_kJ| <= TOL kJ (the charge-sustaining rows:
 *                     the paper's reading of fig 22, "lower fuel consumption
 *                     values that did not satisfy the minimum Delta SoC are
 *                     rejected").  Default TOL: the run's sustain_tol_kJ
 *                     (manifest.ini; 0.5 % of the cycle's net demand energy
 *                     unless configured).  Needs the de_store_kJ column.
 *   index=K           The row whose 'row' column equals K (decimal, >= 0).
 * A knee is ill-defined on a front that is close to a straight line:
 * pmopt_pick_straightness gives the R^2 of the least-squares line f2 over
 * f1, and pick warns above PMOPT_PICK_STRAIGHT_R2.
 * Ties are broken by the lower 'row' number: rows are scanned in increasing
 * 'row' order and only a strictly better value replaces the current choice.
 *
 * The paper's priority cases (Moulik & Soeffker 2016, section 7, fig 24):
 *   Case 1, the balance NSGA-II ends with        --by knee
 *   Case 2, high priority on fuel                --by weights=0.8,0.2
 *   Case 3, highest priority on fuel, least on
 *           Delta SoC                            --by weights=1,0
 *
 * Nothing here prints; every function is reentrant (no shared state).
 * Errors: PMO_ERR_ARG for a --by expression that does not parse (message
 * "--by 'TEXT': ..."), PMO_ERR_RANGE for one that selects nothing,
 * PMO_ERR_PARSE / PMO_ERR_IO with "FILE:LINE: ..." for the run's files.
 */
#ifndef PMOPT_PICK_H
#define PMOPT_PICK_H

#include <stdbool.h>
#include <stddef.h>

#include "front_io.h"
#include "manifest.h"
#include "params_io.h"
#include "pm.h"
#include "pmo_status.h"

#define PMOPT_PICK_MAX_OBJ 3
#define PMOPT_PICK_TEXT_LEN 128
#define PMOPT_PICK_PATH_LEN 1024
/* Largest accepted 'row' value and index=K (exact in a double). */
#define PMOPT_PICK_MAX_ROW 1000000000u
/* Above this R^2 of a straight line through the front, the knee is
 * ill-defined (any f1 / f2 exchange rate is the same everywhere). */
#define PMOPT_PICK_STRAIGHT_R2 0.99

typedef enum pmopt_pick_rule {
    PMOPT_PICK_KNEE,
    PMOPT_PICK_WEIGHTS,
    PMOPT_PICK_EPSILON,
    PMOPT_PICK_INDEX,
    PMOPT_PICK_SUSTAINING
} pmopt_pick_rule;

/* A parsed --by expression. */
typedef struct pmopt_pick_expr {
    pmopt_pick_rule rule;
    size_t n_weights;                   /* WEIGHTS: 2 or 3 */
    double weights[PMOPT_PICK_MAX_OBJ]; /* WEIGHTS: as given (>= 0, sum > 0) */
    double f2_max;                      /* EPSILON: in f2's units */
    double tol_kJ;                      /* SUSTAINING: NaN until resolved (the run's default) */
    size_t index;                       /* INDEX: the 'row' value */
    char text[PMOPT_PICK_TEXT_LEN];     /* canonical text, e.g. "weights=0.8,0.2" */
} pmopt_pick_expr;

/* The objective columns of a front. */
typedef struct pmopt_pick_objectives {
    size_t n_obj;                     /* M = 2 or 3 */
    size_t row_col;                   /* column 'row' (always 0) */
    size_t col[PMOPT_PICK_MAX_OBJ];   /* f1_*, f2_*, f3_* */
    long dyn_col[PMOPT_PICK_MAX_OBJ]; /* dyn_<name of col[i]>, -1 if absent */
    long de_store_col;                /* de_store_kJ, -1 if absent */
} pmopt_pick_objectives;

/* What was picked (for the caller's report). */
typedef struct pmopt_pick_result {
    size_t index; /* data row in the front (0-based) */
    size_t line;  /* its line in front.csv (index + 2) */
    size_t row;   /* its 'row' value */
    size_t n_obj;
    char name[PMOPT_PICK_MAX_OBJ][PMOPT_FRONT_NAME_LEN]; /* f1_..., f2_penalty, ... */
    double f[PMOPT_PICK_MAX_OBJ];                        /* search (fast fidelity) values */
    char dyn_name[PMOPT_PICK_MAX_OBJ][PMOPT_FRONT_NAME_LEN];
    double dyn[PMOPT_PICK_MAX_OBJ]; /* dynamic fidelity values, NaN if absent */
    char by[PMOPT_PICK_TEXT_LEN];   /* the rule as applied (a default tolerance filled in) */
    double de_store_kJ;             /* the row's stored-energy change, NaN if absent */
    char sustain_name[PMOPT_FRONT_NAME_LEN]; /* f1_sustain_kJ / _g, "" if absent */
    double f1_sustain;              /* its charge-corrected f1, NaN if absent */
    /* the row's account, NaN where front.csv has no such column */
    double fuel_kJ, h2_g, j_fc_kJ, e_total_kJ, fuel_sustain_kJ;
} pmopt_pick_result;


/*
 * Parses a --by expression ("knee", "weights=W1,W2[,W3]", "epsilon=F2MAX",
 * "index=K", "sustaining[=TOL]" with TOL > 0 in kJ) into '*ex'.  PMO_ERR_ARG with "--by 'TEXT': what (expected
 * ...)" when it does not parse: an unknown rule, a weight that is not a
 * finite number >= 0, all weights 0, not 2 or 3 weights, an empty or
 * non-finite F2MAX, K not a decimal integer in 0..PMOPT_PICK_MAX_ROW.
 */
pmo_status pmopt_pick_parse(const char *text, pmopt_pick_expr *ex, pmo_err *err);

/*
 * Finds the objective columns of 'fr' ('name' stands for the file in
 * messages) and checks the rows: at least one row, the 'row' values distinct
 * integers in 0..PMOPT_PICK_MAX_ROW, the objectives finite.  Errors
 * PMO_ERR_PARSE "NAME:LINE: ...": line 1 for a missing, repeated or extra
 * objective column (f4_* or more) and for an empty front, the data line for
 * a bad value.
 */
pmo_status pmopt_pick_find_objectives(const pmopt_front *fr, const char *name,
                                      pmopt_pick_objectives *obj, pmo_err *err);

/*
 * Finds the column of each of the DESIGN_N_VEC decision variables (named
 * as design_field(i)) in 'fr': var_col[i].  PMO_ERR_PARSE "NAME:1: no column
 * 'X' ..." for the first one missing.
 */
pmo_status pmopt_pick_find_vars(const pmopt_front *fr, const char *name,
                                size_t var_col[DESIGN_N_VEC], pmo_err *err);

/*
 * Applies rule 'ex' to the rows of 'fr' (objective columns 'obj', as checked
 * by pmopt_pick_find_objectives); '*index' receives the chosen data row
 * (0-based position in 'fr').  PMO_ERR_ARG when the weights do not match
 * the number of objectives; PMO_ERR_RANGE "--by 'TEXT' selects nothing
 * (...)" when no row qualifies; PMO_ERR_NOMEM.
 */
pmo_status pmopt_pick_select(const pmopt_front *fr, const pmopt_pick_objectives *obj,
                             const pmopt_pick_expr *ex, size_t *index, pmo_err *err);


/* The R^2 of the least-squares line f2 = a + b f1 over the rows (NaN with
 * fewer than 3 rows or a constant f1); a front of 3 objectives is judged by
 * the same two. */
double pmopt_pick_straightness(const pmopt_front *fr, const pmopt_pick_objectives *obj);

/* The default tolerance of the sustaining rule from the run's manifest:
 * its sustain_tol_kJ.  Fills ex->tol_kJ when it is NaN; PMO_ERR_PARSE
 * "MANIFEST:1: ..." when the manifest records none (a run of an older
 * pmopt: give sustaining=TOL). */
pmo_status pmopt_pick_resolve(pmopt_pick_expr *ex, const run_manifest *man, const char *man_path,
                              pmo_err *err);

/*
 * Builds the parameter set of data row 'index' of 'fr': the decision
 * variables from columns 'var_col', the fixed settings of 'man', and the
 * provenance "run=RUN row=K by=RULE <f1 name>=V f2_penalty=V [f3...]
 * config=... [config_hash=...] [seed=S] [dyn_<f>=V ...]" (objectives with
 * 10 significant digits, front.csv holds the exact values; dyn_* only where
 * the row was re-simulated; params_io cuts the line after 180 characters,
 * so the identifying items come first).  Fills '*res'.
 * PMO_ERR_PARSE "NAME:LINE: row K: [section] key: ..." if the set fails
 * pm_params_validate ('name' is front.csv's name).
 */
pmo_status pmopt_pick_build(const pmopt_front *fr, const char *name,
                            const pmopt_pick_objectives *obj, const size_t var_col[DESIGN_N_VEC],
                            size_t index, const run_manifest *man, const char *run_dir,
                            const pmopt_pick_expr *ex, pmopt_params_file *pf,
                            pmopt_pick_result *res, pmo_err *err);

/*
 * Formats 'v' as the shortest "%.Ng" (N = 1..17) that strtod reads back to
 * the same double (e.g. 0.02 -> "0.02", 0.1 + 0.2 -> "0.30000000000000004").
 * 'buf' of 'n' >= 32 bytes.
 */
void pmopt_pick_format_double(double v, char *buf, size_t n);

/*
 * Everything but writing: reads RUN/manifest.ini and RUN/front.csv, checks
 * them, selects with 'ex' and builds '*pf' and '*res'.  Nothing is written.
 */
pmo_status pmopt_pick_from_run(const char *run_dir, const pmopt_pick_expr *ex,
                               pmopt_params_file *pf, pmopt_pick_result *res, pmo_err *err);

/* The same, and '*straight_r2' the front's straightness (for the knee's
 * warning; NaN when undefined). */
pmo_status pmopt_pick_from_run_ex(const char *run_dir, const pmopt_pick_expr *ex,
                                  pmopt_params_file *pf, pmopt_pick_result *res,
                                  double *straight_r2, pmo_err *err);

#endif /* PMOPT_PICK_H */
