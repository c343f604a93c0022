/*
 * front_io.c -- reading the campaign's front.csv (front_io.h).  The table is
 * small (a population's front): it is read whole, then split into lines and
 * comma-separated fields, each parsed with cfg_parse_double ("nan" is kept
 * as NaN: rows that were not re-simulated with the dynamic fidelity).
 */
#include "front_io.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cfg.h"
#include "pmo_io.h"

/* Next line of text[pos..len): its start and length (without '\n', '\r'). */
static bool next_line(const char *text, size_t len, size_t *pos, const char **line,
                      size_t *line_len)
{
    if (*pos >= len) {
        return false;
    }
    const char *start = text + *pos;
    const char *nl = memchr(start, '\n', len - *pos);
    size_t n = nl != NULL ? (size_t)(nl - start) : len - *pos;
    *pos += n + (nl != NULL ? 1 : 0);
    if (n > 0 && start[n - 1] == '\r') {
        --n;
    }
    *line = start;
    *line_len = n;
    return true;
}

static bool parse_field(const char *s, size_t n, double *out)
{
    char buf[128];
    if (n == 0 || n >= sizeof buf) {
        return false;
    }
    memcpy(buf, s, n);
    buf[n] = '\0';
    if (strcmp(buf, "nan") == 0) {
        *out = NAN;
        return true;
    }
    return cfg_parse_double(buf, out);
}

pmo_status pmopt_front_parse(const char *text, size_t len, const char *name, pmopt_front *fr,
                             pmo_err *err)
{
    memset(fr->names, 0, sizeof fr->names);
    fr->n_rows = fr->n_cols = 0;
    fr->values = NULL;
    const char *nul = memchr(text, '\0', len);
    if (nul != NULL) {
        size_t at_line = 1;
        for (const char *p = text; p < nul; ++p) {
            at_line += *p == '\n';
        }
        return pmo_fail(err, PMO_ERR_PARSE, "%s:%zu: NUL byte (expected text)", name, at_line);
    }
    size_t pos = 0, line_no = 1;
    const char *line;
    size_t n;
    if (!next_line(text, len, &pos, &line, &n) || n == 0) {
        return pmo_fail(err, PMO_ERR_PARSE, "%s:1: empty file (expected a header line)", name);
    }
    /* header */
    size_t col = 0;
    for (size_t i = 0; i <= n; ++col) {
        size_t j = i;
        while (j < n && line[j] != ',') {
            ++j;
        }
        if (col >= PMOPT_FRONT_MAX_COLS || j - i == 0 || j - i >= PMOPT_FRONT_NAME_LEN) {
            return pmo_fail(err, PMO_ERR_PARSE,
                            "%s:1: header column %zu empty, too long or too many (expected up to "
                            "%d names of < %d characters)",
                            name, col + 1, PMOPT_FRONT_MAX_COLS, PMOPT_FRONT_NAME_LEN);
        }
        memcpy(fr->names[col], line + i, j - i);
        i = j + 1;
    }
    fr->n_cols = col;
    if (strcmp(fr->names[0], "row") != 0) {
        return pmo_fail(err, PMO_ERR_PARSE, "%s:1: first column '%s' (expected 'row')", name,
                        fr->names[0]);
    }
    size_t cap = 16;
    fr->values = malloc(cap * fr->n_cols * sizeof *fr->values);
    if (fr->values == NULL) {
        return pmo_fail(err, PMO_ERR_NOMEM, "%s: out of memory", name);
    }
    while (next_line(text, len, &pos, &line, &n)) {
        ++line_no;
        if (n == 0 && pos >= len) {
            break; /* final newline */
        }
        if (fr->n_rows == cap) {
            double *bigger = realloc(fr->values, 2 * cap * fr->n_cols * sizeof *bigger);
            if (bigger == NULL) {
                pmopt_front_free(fr);
                return pmo_fail(err, PMO_ERR_NOMEM, "%s: out of memory", name);
            }
            fr->values = bigger;
            cap *= 2;
        }
        double *row = fr->values + fr->n_rows * fr->n_cols;
        size_t c = 0;
        for (size_t i = 0; i <= n; ++c) {
            size_t j = i;
            while (j < n && line[j] != ',') {
                ++j;
            }
            if (c >= fr->n_cols) {
                pmopt_front_free(fr);
                return pmo_fail(err, PMO_ERR_PARSE,
                                "%s:%zu: more than %zu fields (expected one per header column)",
                                name, line_no, fr->n_cols);
            }
            if (!parse_field(line + i, j - i, &row[c])) {
                pmopt_front_free(fr);
                return pmo_fail(err, PMO_ERR_PARSE,
                                "%s:%zu: column '%s': '%.*s' is not a number (expected a "
                                "number or nan)",
                                name, line_no, fr->names[c], (int)(j - i > 40 ? 40 : j - i),
                                line + i);
            }
            i = j + 1;
        }
        if (c != fr->n_cols) {
            pmopt_front_free(fr);
            return pmo_fail(err, PMO_ERR_PARSE,
                            "%s:%zu: %zu fields (expected %zu, one per header column)", name,
                            line_no, c, fr->n_cols);
        }
        ++fr->n_rows;
    }
    return PMO_OK;
}

pmo_status pmopt_front_read(const char *path, pmopt_front *fr, pmo_err *err)
{
    fr->values = NULL;
    fr->n_rows = fr->n_cols = 0;
    char *buf = NULL;
    size_t len = 0;
    pmo_status st = pmo_read_file(path, (size_t)1 << 28, "a front.csv", &buf, &len, err);
    if (st == PMO_OK) {
        st = pmopt_front_parse(buf, len, path, fr, err);
    }
    free(buf);
    return pmo_as_input_error(st, err);
}

pmo_status pmopt_front_write(const char *path, const pmopt_front *t, pmo_err *err)
{
    pmo_atomic_file f;
    pmo_status st = pmo_atomic_open(&f, path, err);
    if (st != PMO_OK) {
        return st;
    }
    for (size_t c = 0; c < t->n_cols; ++c) {
        fprintf(f.fp, "%s%s", c ? "," : "", t->names[c]);
    }
    fputc('\n', f.fp);
    for (size_t r = 0; r < t->n_rows; ++r) {
        for (size_t c = 0; c < t->n_cols; ++c) {
            double v = t->values[r * t->n_cols + c];
            if (c == 0) {
                fprintf(f.fp, "%zu", (size_t)v);
            } else if (isnan(v)) {
                fprintf(f.fp, ",nan");
            } else {
                fprintf(f.fp, ",%.17g", v);
            }
        }
        fputc('\n', f.fp);
    }
    return pmo_atomic_commit(&f, err);
}

long pmopt_front_col(const pmopt_front *fr, const char *name)
{
    for (size_t c = 0; c < fr->n_cols; ++c) {
        if (strcmp(fr->names[c], name) == 0) {
            return (long)c;
        }
    }
    return -1;
}

double pmopt_front_at(const pmopt_front *fr, size_t row, size_t col)
{
    return fr->values[row * fr->n_cols + col];
}

void pmopt_front_free(pmopt_front *fr)
{
    if (fr != NULL) {
        free(fr->values);
        fr->values = NULL;
        fr->n_rows = 0;
    }
}
