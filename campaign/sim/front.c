/*
 * front.c -- the final front of a campaign (front.h): its rows from the
 * last population, their full account on the fast plant, the rows chosen
 * for the dynamic re-simulation and the in-memory front.csv table.
 */
#include "front.h"

#include <math.h>
#include <omp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "pick.h"
#include "units.h"

static int front_row_cmp(const void *a, const void *b)
{
    const front_row *p = a, *q = b;
    for (size_t k = 0; k < CAMPAIGN_MAX_OBJ; ++k) {
        if (p->f[k] < q->f[k]) {
            return -1;
        }
        if (p->f[k] > q->f[k]) {
            return 1;
        }
    }
    return (p->pop_index > q->pop_index) - (p->pop_index < q->pop_index);
}

pmo_status front_collect(const nsga2_run *run, const campaign *c, optimize_front *out,
                         pmo_err *err)
{
    size_t N = nsga2_pop_size(run);
    size_t *idx = malloc(N * sizeof *idx);
    front_row *rows = calloc(N, sizeof *rows);
    if (idx == NULL || rows == NULL) {
        free(idx);
        free(rows);
        return pmo_fail(err, PMO_ERR_NOMEM, "front: out of memory");
    }
    size_t n = nsga2_front(run, idx);
    const double *x = nsga2_pop_x(run);
    const double *f = nsga2_pop_f(run);
    const double *g = nsga2_pop_g(run);
    for (size_t r = 0; r < n; ++r) {
        size_t i = idx[r];
        front_row *fr = &rows[r];
        fr->pop_index = i;
        design d;
        campaign_params(c, x + i * c->vars.n_free, &d);
        design_to_vector(&d, fr->x);
        for (size_t k = 0; k < CAMPAIGN_MAX_OBJ; ++k) {
            fr->f[k] = k < c->n_obj ? f[i * c->n_obj + k] : 0.0;
            fr->dyn[k] = NAN;
        }
        for (size_t k = 0; k < CAMPAIGN_MAX_CON; ++k) {
            fr->g[k] = k < c->n_con ? g[i * c->n_con + k] : 0.0;
        }
    }
    free(idx);
    qsort(rows, n, sizeof *rows, front_row_cmp);
    out->rows = rows;
    out->n_rows = n;
    return PMO_OK;
}

const char *front_extra_name(const campaign *c, front_extra k)
{
    static const char *const names[FX_N] = {
        "de_store_kJ",     "de_bat_kJ",          "de_sc_kJ",           "f1_sustain_kJ",
        "f1_sustain_each_kJ", "fuel_kJ",         "h2_g",               "j_fc_kJ",
        "fuel_sustain_kJ", "fuel_sustain_each_kJ", "e_total_kJ",       "e_loss_bat_kJ",
        "e_loss_sc_kJ",    "e_loss_sc_leak_kJ",  "fc_degradation_pct", "bat_wear_pct",
        "i_bat_rms_A"};
    if (k == FX_F1_SUSTAIN && c->f1 == CAMPAIGN_F1_H2) {
        return "f1_sustain_g";
    }
    if (k == FX_F1_SUSTAIN_EACH && c->f1 == CAMPAIGN_F1_H2) {
        return "f1_sustain_each_g";
    }
    return k < FX_N ? names[k] : NULL;
}

void front_account(front_row *rows, size_t n_rows, campaign *c, const charge_balance *cb,
                   size_t n_threads)
{
    sim_setup full = c->setup;
    full.skip_energy_detail = false;
    full.aging = true;
    const cb_fit *f1_fit = &cb->fit[campaign_f1_quantity(c)];
    const cb_fit *fuel_fit = &cb->fit[CB_FUEL_KJ];
    const cb_fit_each *f1_fe = &cb->fit_each[campaign_f1_quantity(c)];
    const cb_fit_each *fuel_fe = &cb->fit_each[CB_FUEL_KJ];
    const bool each = cb->have_each;
#pragma omp parallel for schedule(dynamic, 1) num_threads((int)n_threads)
    for (size_t r = 0; r < n_rows; ++r) {
        front_row *fr = &rows[r];
        design d = c->base;
        design_from_vector(&d, fr->x);
        sim_result res;
        pmo_err err;
        size_t t = (size_t)omp_get_thread_num();
        if (sim_run(&full, &d, PLANT_FIDELITY_FAST, &c->ws[t], NULL, NULL, &res, &err) != PMO_OK) {
            for (size_t k = 0; k < FX_N; ++k) {
                fr->extra[k] = NAN;
            }
            continue;
        }
        double de_kJ = res.de_store_J / PMO_J_PER_KJ;
        double *e = fr->extra;
        e[FX_DE_STORE_KJ] = de_kJ;
        e[FX_DE_BAT_KJ] = res.de_bat_J / PMO_J_PER_KJ;
        e[FX_DE_SC_KJ] = res.de_sc_J / PMO_J_PER_KJ;
        e[FX_FUEL_KJ] = res.fuel_J / PMO_J_PER_KJ;
        e[FX_F1_SUSTAIN] = cb_sustain(f1_fit, fr->f[0], de_kJ);
        e[FX_F1_SUSTAIN_EACH] =
            each ? cb_sustain_each(f1_fe, fr->f[0], e[FX_DE_BAT_KJ], e[FX_DE_SC_KJ]) : NAN;
        e[FX_FUEL_KJ] = res.fuel_J / PMO_J_PER_KJ;
        e[FX_H2_G] = res.h2_kg * 1e3;
        e[FX_J_FC_KJ] = res.j_fc_J / PMO_J_PER_KJ;
        e[FX_FUEL_SUSTAIN_KJ] = cb_sustain(fuel_fit, e[FX_FUEL_KJ], de_kJ);
        e[FX_FUEL_SUSTAIN_EACH_KJ] =
            each ? cb_sustain_each(fuel_fe, e[FX_FUEL_KJ], e[FX_DE_BAT_KJ], e[FX_DE_SC_KJ]) : NAN;
        e[FX_E_TOTAL_KJ] = res.e_total_J / PMO_J_PER_KJ;
        e[FX_E_LOSS_BAT_KJ] = res.e_loss_bat_J / PMO_J_PER_KJ;
        e[FX_E_LOSS_SC_KJ] = res.e_loss_sc_J / PMO_J_PER_KJ;
        e[FX_E_LOSS_SC_LEAK_KJ] = res.e_loss_sc_leak_J / PMO_J_PER_KJ;
        e[FX_FC_DEGRADATION_PCT] = res.fc_degradation_pct;
        e[FX_BAT_WEAR_PCT] = res.bat_wear_pct;
        e[FX_I_BAT_RMS_A] = res.i_bat_rms_A;
        memcpy(fr->mode_samples, res.mode_samples, sizeof fr->mode_samples);
    }
}

void front_to_table(const optimize_front *fr, const campaign *c, pmopt_front *t,
                    double *values)
{
    memset(t->names, 0, sizeof t->names);
    size_t col = 0;
    snprintf(t->names[col++], PMOPT_FRONT_NAME_LEN, "row");
    for (size_t k = 0; k < DESIGN_N_VEC; ++k) {
        snprintf(t->names[col++], PMOPT_FRONT_NAME_LEN, "%s", design_field_name(k));
    }
    for (size_t k = 0; k < c->n_obj; ++k) {
        snprintf(t->names[col++], PMOPT_FRONT_NAME_LEN, "%s", campaign_obj_name(c, k));
    }
    for (size_t k = 0; k < c->n_con; ++k) {
        snprintf(t->names[col++], PMOPT_FRONT_NAME_LEN, "%s", campaign_con_name(c, k));
    }
    for (size_t k = 0; k < c->n_obj; ++k) {
        snprintf(t->names[col++], PMOPT_FRONT_NAME_LEN, "dyn_%s", campaign_obj_name(c, k));
    }
    for (size_t k = 0; k < FX_N; ++k) {
        snprintf(t->names[col++], PMOPT_FRONT_NAME_LEN, "%s",
                 front_extra_name(c, (front_extra)k));
    }
    t->n_cols = col;
    t->n_rows = fr->n_rows;
    t->values = values;
    for (size_t r = 0; r < fr->n_rows; ++r) {
        const front_row *row = &fr->rows[r];
        double *v = values + r * col;
        size_t j = 0;
        v[j++] = (double)r;
        for (size_t k = 0; k < DESIGN_N_VEC; ++k) {
            v[j++] = row->x[k];
        }
        for (size_t k = 0; k < c->n_obj; ++k) {
            v[j++] = row->f[k];
        }
        for (size_t k = 0; k < c->n_con; ++k) {
            v[j++] = row->g[k];
        }
        for (size_t k = 0; k < c->n_obj; ++k) {
            v[j++] = row->dyn[k];
        }
        for (size_t k = 0; k < FX_N; ++k) {
            v[j++] = row->extra[k];
        }
    }
}

size_t front_verify_dynamic(front_row *rows, const size_t *which, size_t n_which,
                            campaign *c, size_t n_threads)
{
    size_t n_failed = 0;
#pragma omp parallel for schedule(dynamic, 1) num_threads((int)n_threads) reduction(+ : n_failed)
    for (size_t j = 0; j < n_which; ++j) {
        front_row *fr = &rows[which[j]];
        design d = c->base;
        design_from_vector(&d, fr->x);
        pmo_err err;
        size_t t = (size_t)omp_get_thread_num();
        if (campaign_objectives(c, &d, PLANT_FIDELITY_DYNAMIC, &c->ws[t], fr->dyn, &err) !=
            PMO_OK) {
            for (size_t k = 0; k < CAMPAIGN_MAX_OBJ; ++k) {
                fr->dyn[k] = NAN;
            }
            ++n_failed;
        }
    }
    return n_failed;
}

void front_choose(optimize_front *fr, const pmopt_front *table, const char *front_path,
                  double sustain_tol_kJ)
{
    pmopt_pick_objectives obj;
    pmopt_pick_expr knee, sus;
    size_t knee_row = 0, sus_row = 0;
    pmo_err err;
    fr->n_which = 0;
    fr->knee = SIZE_MAX;
    fr->sustain = SIZE_MAX;
    fr->straight_r2 = NAN;
    if (pmopt_pick_find_objectives(table, front_path, &obj, &err) != PMO_OK) {
        return;
    }
    fr->straight_r2 = pmopt_pick_straightness(table, &obj);
    if (pmopt_pick_parse("knee", &knee, &err) == PMO_OK &&
        pmopt_pick_select(table, &obj, &knee, &knee_row, &err) == PMO_OK) {
        fr->which[fr->n_which++] = knee_row;
        fr->knee = knee_row;
    }
    if (pmopt_pick_parse("sustaining", &sus, &err) == PMO_OK) {
        sus.tol_kJ = sustain_tol_kJ;
        if (pmopt_pick_select(table, &obj, &sus, &sus_row, &err) == PMO_OK) {
            fr->sustain = sus_row;
            if (sus_row != knee_row || fr->knee == SIZE_MAX) {
                fr->which[fr->n_which++] = sus_row;
            }
        }
    }
    /* the extremes: rows are sorted by f1, so row 0 has the least f1 */
    size_t best_f2 = 0;
    for (size_t r = 1; r < fr->n_rows; ++r) {
        if (fr->rows[r].f[1] < fr->rows[best_f2].f[1]) {
            best_f2 = r;
        }
    }
    size_t extremes[2] = {0, best_f2};
    for (size_t e = 0; e < 2; ++e) {
        bool seen = false;
        for (size_t j = 0; j < fr->n_which; ++j) {
            seen = seen || fr->which[j] == extremes[e];
        }
        if (!seen) {
            fr->which[fr->n_which++] = extremes[e];
        }
    }
}
