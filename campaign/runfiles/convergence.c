/*
 * convergence.c -- the convergence log of a campaign (convergence.h).
 */
#include "convergence.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "pmo_io.h"

pmo_status conv_compute(const nsga2_run *run, size_t n_obj, const double *hv_ref, conv_row *row,
                        pmo_err *err)
{
    size_t N = nsga2_pop_size(run);
    const double *f = nsga2_pop_f(run);
    const double *cv = nsga2_pop_cv(run);
    const size_t *rank = nsga2_pop_rank(run);
    memset(row, 0, sizeof *row);
    row->generation = nsga2_generation(run);
    row->evaluations = nsga2_evaluations(run);
    for (size_t k = 0; k < CONV_MAX_OBJ; ++k) {
        row->best_f[k] = NAN;
    }
    double *front = malloc((N > 0 ? N : 1) * n_obj * sizeof *front);
    if (front == NULL) {
        return pmo_fail(err, PMO_ERR_NOMEM, "convergence: out of memory");
    }
    for (size_t i = 0; i < N; ++i) {
        if (cv[i] > 0.0) {
            continue;
        }
        ++row->feasible;
        for (size_t k = 0; k < n_obj; ++k) {
            double v = f[i * n_obj + k];
            row->best_f[k] = isnan(row->best_f[k]) ? v : fmin(row->best_f[k], v);
        }
        if (rank[i] == 0) {
            memcpy(front + row->front_size * n_obj, f + i * n_obj, n_obj * sizeof *front);
            ++row->front_size;
        }
    }
    pmo_status st = nsga2_hypervolume(front, row->front_size, n_obj, hv_ref, &row->hv, err);
    free(front);
    return st;
}

pmo_status conv_push(conv_log *log, const conv_row *row, pmo_err *err)
{
    if (log->n == log->cap) {
        size_t cap = log->cap ? 2 * log->cap : 64;
        conv_row *bigger = realloc(log->rows, cap * sizeof *bigger);
        if (bigger == NULL) {
            return pmo_fail(err, PMO_ERR_NOMEM, "convergence: out of memory");
        }
        log->rows = bigger;
        log->cap = cap;
    }
    log->rows[log->n++] = *row;
    return PMO_OK;
}

pmo_status conv_write(const char *path, const conv_log *log, size_t n_obj,
                      const char *const *obj_names, pmo_err *err)
{
    pmo_atomic_file f;
    pmo_status st = pmo_atomic_open(&f, path, err);
    if (st != PMO_OK) {
        return st;
    }
    fprintf(f.fp, "generation,evaluations,feasible,front_size,hypervolume");
    for (size_t k = 0; k < n_obj; ++k) {
        fprintf(f.fp, ",best_%s", obj_names[k]);
    }
    fputc('\n', f.fp);
    for (size_t r = 0; r < log->n; ++r) {
        const conv_row *row = &log->rows[r];
        fprintf(f.fp, "%zu,%zu,%zu,%zu,%.17g", row->generation, row->evaluations, row->feasible,
                row->front_size, row->hv);
        for (size_t k = 0; k < n_obj; ++k) {
            if (isnan(row->best_f[k])) {
                fprintf(f.fp, ",nan");
            } else {
                fprintf(f.fp, ",%.17g", row->best_f[k]);
            }
        }
        fputc('\n', f.fp);
    }
    return pmo_atomic_commit(&f, err);
}

pmo_status conv_load(const char *path, size_t g, size_t n_obj, conv_log *log, pmo_err *err)
{
    FILE *fp = NULL;
    pmo_status ost = pmo_open_input(path, "the run's convergence log", &fp, err);
    if (ost != PMO_OK) {
        return pmo_as_input_error(ost, err);
    }
    char line[1024];
    size_t line_no = 0;
    pmo_status st = PMO_OK;
    while (st == PMO_OK && fgets(line, sizeof line, fp) != NULL) {
        if (++line_no == 1) {
            continue;
        }
        conv_row row;
        memset(&row, 0, sizeof row);
        char *p = line;
        char *end;
        size_t *ints[4] = {&row.generation, &row.evaluations, &row.feasible, &row.front_size};
        bool ok = true;
        for (size_t k = 0; k < 4 && ok; ++k) {
            errno = 0;
            unsigned long long v = strtoull(p, &end, 10);
            ok = end != p && *end == ',' && errno == 0 && *p >= '0' && *p <= '9';
            *ints[k] = (size_t)v;
            p = end + 1;
        }
        double *dbl[1 + CONV_MAX_OBJ] = {&row.hv, &row.best_f[0], &row.best_f[1], &row.best_f[2]};
        for (size_t k = 0; k < 1 + n_obj && ok; ++k) {
            *dbl[k] = strtod(p, &end);
            ok = end != p && (*end == ',' || *end == '\n' || *end == '\0');
            p = end + 1;
        }
        if (!ok) {
            st = pmo_fail(err, PMO_ERR_PARSE, "%s:%zu: not a convergence row (expected %zu "
                                              "numbers)",
                          path, line_no, 5 + n_obj);
        } else if (row.generation < g) {
            st = conv_push(log, &row, err);
        }
    }
    fclose(fp);
    return st;
}

void conv_free(conv_log *log)
{
    free(log->rows);
    log->rows = NULL;
    log->n = log->cap = 0;
}
