/*
 * mat_io.c -- a CSV that pmopt wrote as a MAT file (mat_io.h) through
 * libmatio: the CSV read and checked, its columns typed (numbers, or
 * strings when a field is not one), the variables built and written to a
 * temporary name reserved by pmo_atomic_open, then committed.
 */
#include "mat_io.h"

#include <ctype.h>
#include <math.h>
#include <matio.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "pmo_io.h"
#include "pmo_version.h"

#define MAT_CSV_MAX ((size_t)1 << 30)
#define MAT_NAME_MAX 63 /* MATLAB's longest variable and field name */

/* The CSV as fields: 'cell[r * n_cols + c]' points into 'text' (row 0 is
 * the header). */
typedef struct mat_table {
    char *text;
    char **cell;
    size_t n_cols, n_rows; /* data rows, without the header */
} mat_table;

static void mat_table_free(mat_table *t)
{
    free(t->text);
    free(t->cell);
    memset(t, 0, sizeof *t);
}

/* Fields of one line, split at commas in place; the count. */
static size_t split_line(char *line, char **out, size_t cap)
{
    size_t n = 0;
    char *p = line;
    for (;;) {
        char *comma = strchr(p, ',');
        if (n < cap) {
            out[n] = p;
        }
        ++n;
        if (comma == NULL) {
            break;
        }
        *comma = '\0';
        p = comma + 1;
    }
    return n;
}

static pmo_status mat_read_csv(const char *path, mat_table *t, pmo_err *err)
{
    memset(t, 0, sizeof *t);
    size_t len = 0;
    pmo_status st = pmo_read_file(path, MAT_CSV_MAX, "a CSV file", &t->text, &len, err);
    if (st != PMO_OK) {
        return st;
    }
    size_t lines = 0;
    for (size_t i = 0; i < len; ++i) {
        lines += t->text[i] == '\n';
    }
    lines += len > 0 && t->text[len - 1] != '\n';
    char *first_nl = strchr(t->text, '\n');
    size_t hdr_len = first_nl != NULL ? (size_t)(first_nl - t->text) : len;
    size_t n_cols = 1;
    for (size_t i = 0; i < hdr_len; ++i) {
        n_cols += t->text[i] == ',';
    }
    if (lines == 0 || hdr_len == 0) {
        mat_table_free(t);
        return pmo_fail(err, PMO_ERR_PARSE, "%s:1: no header (expected a CSV with named columns)",
                        path);
    }
    t->cell = calloc(lines * n_cols, sizeof *t->cell);
    if (t->cell == NULL) {
        mat_table_free(t);
        return pmo_fail(err, PMO_ERR_NOMEM, "%s: out of memory", path);
    }
    t->n_cols = n_cols;
    char *p = t->text;
    size_t row = 0;
    while (p != NULL && *p != '\0') {
        char *nl = strchr(p, '\n');
        if (nl != NULL) {
            *nl = '\0';
        }
        size_t l = strlen(p);
        if (l > 0 && p[l - 1] == '\r') {
            p[l - 1] = '\0';
        }
        size_t got = split_line(p, &t->cell[row * n_cols], n_cols);
        if (got != n_cols) {
            mat_table_free(t);
            return pmo_fail(err, PMO_ERR_PARSE, "%s:%zu: %zu fields (expected %zu, as the header "
                                                "has)",
                            path, row + 1, got, n_cols);
        }
        ++row;
        p = nl != NULL ? nl + 1 : NULL;
    }
    t->n_rows = row - 1;
    return PMO_OK;
}

/* A number, the whole field (strtod: also nan and inf). */
static bool field_number(const char *s, double *v)
{
    char *end = NULL;
    *v = strtod(s, &end);
    return end != s && *end == '\0';
}

const char *mat_unit_of(const char *column)
{
    static const struct {
        const char *suffix;
        const char *unit;
    } units[] = {{"_mps", "m/s"}, {"_Aps", "A/s"}, {"_kJ", "kJ"},   {"_kg", "kg"},
                 {"_Ohm", "Ohm"}, {"_frac", "1"},  {"_pct", "%"},   {"_Ah", "Ah"},
                 {"_s", "s"},     {"_A", "A"},     {"_V", "V"},     {"_W", "W"},
                 {"_J", "J"},     {"_g", "g"},     {"_m", "m"},     {"_K", "K"}};
    size_t n = strlen(column);
    for (size_t k = 0; k < sizeof units / sizeof units[0]; ++k) {
        size_t sl = strlen(units[k].suffix);
        if (n > sl && strcmp(column + n - sl, units[k].suffix) == 0) {
            return units[k].unit;
        }
    }
    const char *base = strrchr(column, '.');
    base = base != NULL ? base + 1 : column;
    return strncmp(base, "soc", 3) == 0 ? "1" : "";
}

/* The 'len' characters at 's' as a MATLAB name into 'out' (a letter
 * first, at most MAT_NAME_MAX characters). */
static void mat_name(const char *s, size_t len, char *out)
{
    size_t n = 0;
    if (len == 0 || !isalpha((unsigned char)s[0])) {
        out[n++] = 'x';
    }
    for (size_t i = 0; i < len && n < MAT_NAME_MAX; ++i) {
        unsigned char c = (unsigned char)s[i];
        out[n++] = isalnum(c) || c == '_' ? (char)c : '_';
    }
    out[n] = '\0';
}

/* A cell array (n x 1) of strings. */
static matvar_t *mat_strings(const char *name, char *const *s, size_t n)
{
    size_t dims[2] = {n, 1};
    matvar_t *mv = Mat_VarCreate(name, MAT_C_CELL, MAT_T_CELL, 2, dims, NULL, 0);
    for (size_t k = 0; mv != NULL && k < n; ++k) {
        size_t sd[2] = {1, strlen(s[k])};
        matvar_t *e = Mat_VarCreate(NULL, MAT_C_CHAR, MAT_T_UTF8, 2, sd, s[k], 0);
        if (e == NULL) {
            Mat_VarFree(mv);
            mv = NULL;
        } else {
            Mat_VarFree(Mat_VarSetCell(mv, (int)k, e)); /* returns the cell it replaced */
        }
    }
    return mv;
}

/* Column c's values as a matvar named 'name' (a double vector or a cell of strings). */
static matvar_t *mat_column(const mat_table *t, size_t c, const char *name)
{
    size_t dims[2] = {t->n_rows, 1};
    bool numeric = true;
    double *v = malloc((t->n_rows > 0 ? t->n_rows : 1) * sizeof *v);
    if (v == NULL) {
        return NULL;
    }
    for (size_t r = 0; r < t->n_rows && numeric; ++r) {
        numeric = field_number(t->cell[(r + 1) * t->n_cols + c], &v[r]);
    }
    matvar_t *mv = NULL;
    if (numeric) {
        mv = Mat_VarCreate(name, MAT_C_DOUBLE, MAT_T_DOUBLE, 2, dims, v, 0);
        free(v);
        return mv;
    }
    free(v);
    char **texts = malloc((t->n_rows > 0 ? t->n_rows : 1) * sizeof *texts);
    if (texts == NULL) {
        return NULL;
    }
    for (size_t r = 0; r < t->n_rows; ++r) {
        texts[r] = t->cell[(r + 1) * t->n_cols + c];
    }
    mv = mat_strings(name, texts, t->n_rows);
    free(texts);
    return mv;
}

static bool mat_put(mat_t *mat, matvar_t *mv)
{
    bool ok = mv != NULL && Mat_VarWrite(mat, mv, MAT_COMPRESSION_NONE) == 0;
    Mat_VarFree(mv);
    return ok;
}

/* The variable names of the columns: top[c] and (for "A.B") field[c]. */
static pmo_status mat_names(const mat_table *t, const char *path, char (*top)[MAT_NAME_MAX + 1],
                            char (*field)[MAT_NAME_MAX + 1], pmo_err *err)
{
    static const char *const reserved[] = {"columns", "units", "source"};
    for (size_t c = 0; c < t->n_cols; ++c) {
        const char *h = t->cell[c];
        const char *dot = strchr(h, '.');
        mat_name(h, dot != NULL ? (size_t)(dot - h) : strlen(h), top[c]);
        field[c][0] = '\0';
        if (dot != NULL) {
            mat_name(dot + 1, strlen(dot + 1), field[c]);
        }
        for (size_t k = 0; k < sizeof reserved / sizeof reserved[0]; ++k) {
            if (strcmp(top[c], reserved[k]) == 0) {
                return pmo_fail(err, PMO_ERR_PARSE, "%s:1: column '%s' (expected a name other "
                                                    "than columns, units, source)",
                                path, h);
            }
        }
        for (size_t d = 0; d < c; ++d) {
            bool clash = strcmp(top[c], top[d]) == 0 &&
                         (strcmp(field[c], field[d]) == 0 || field[c][0] == '\0' ||
                          field[d][0] == '\0');
            if (clash) {
                return pmo_fail(err, PMO_ERR_PARSE, "%s:1: columns '%s' and '%s' give the same "
                                                    "MAT variable (expected distinct names)",
                                path, t->cell[d], h);
            }
        }
    }
    return PMO_OK;
}

/* The struct of every column whose name is TOP.FIELD. */
static matvar_t *mat_struct(const mat_table *t, size_t first, char (*top)[MAT_NAME_MAX + 1],
                            char (*field)[MAT_NAME_MAX + 1])
{
    const char *fields[1] = {NULL};
    size_t dims[2] = {1, 1};
    matvar_t *st = Mat_VarCreateStruct(top[first], 2, dims, fields, 0);
    for (size_t c = first; st != NULL && c < t->n_cols; ++c) {
        if (strcmp(top[c], top[first]) != 0 || field[c][0] == '\0') {
            continue;
        }
        matvar_t *col = mat_column(t, c, field[c]);
        if (col == NULL || Mat_VarAddStructField(st, field[c]) != 0) {
            Mat_VarFree(col);
            Mat_VarFree(st);
            st = NULL;
        } else {
            /* returns the field it replaced (none: a new field) */
            Mat_VarFree(Mat_VarSetStructFieldByName(st, field[c], 0, col));
        }
    }
    return st;
}

static bool mat_write_vars(mat_t *mat, const mat_table *t, const char *csv_path,
                           char (*top)[MAT_NAME_MAX + 1], char (*field)[MAT_NAME_MAX + 1])
{
    bool ok = true;
    for (size_t c = 0; ok && c < t->n_cols; ++c) {
        if (field[c][0] == '\0') {
            ok = mat_put(mat, mat_column(t, c, top[c]));
            continue;
        }
        bool seen = false;
        for (size_t d = 0; d < c && !seen; ++d) {
            seen = strcmp(top[d], top[c]) == 0;
        }
        if (!seen) {
            ok = mat_put(mat, mat_struct(t, c, top, field));
        }
    }
    char **units = calloc(t->n_cols, sizeof *units);
    ok = ok && units != NULL;
    if (ok) {
        char *buf = calloc(t->n_cols, 8);
        ok = buf != NULL;
        for (size_t c = 0; ok && c < t->n_cols; ++c) {
            units[c] = buf + 8 * c;
            snprintf(units[c], 8, "%s", mat_unit_of(t->cell[c]));
        }
        ok = ok && mat_put(mat, mat_strings("columns", t->cell, t->n_cols)) &&
             mat_put(mat, mat_strings("units", units, t->n_cols));
        free(buf);
    }
    free(units);
    if (ok) {
        const char *base = strrchr(csv_path, '/');
        char src[600];
        snprintf(src, sizeof src, "pmopt %s: %s", PMOPT_VERSION, base != NULL ? base + 1 : csv_path);
        size_t sd[2] = {1, strlen(src)};
        ok = mat_put(mat, Mat_VarCreate("source", MAT_C_CHAR, MAT_T_UTF8, 2, sd, src, 0));
    }
    return ok;
}

pmo_status mat_write_from_csv(const char *csv_path, const char *mat_path, pmo_err *err)
{
    mat_table t;
    pmo_status st = mat_read_csv(csv_path, &t, err);
    if (st != PMO_OK) {
        return pmo_as_input_error(st, err);
    }
    char (*top)[MAT_NAME_MAX + 1] = calloc(t.n_cols, sizeof *top);
    char (*field)[MAT_NAME_MAX + 1] = calloc(t.n_cols, sizeof *field);
    if (top == NULL || field == NULL) {
        st = pmo_fail(err, PMO_ERR_NOMEM, "%s: out of memory", mat_path);
    } else {
        st = mat_names(&t, csv_path, top, field, err);
    }
    /* a temporary name of our own; libmatio writes it, the atomic writer
     * syncs (fsync of the same file through the reserved descriptor) and
     * renames it */
    pmo_atomic_file f;
    if (st == PMO_OK && (st = pmo_atomic_open(&f, mat_path, err)) == PMO_OK) {
        mat_t *mat = Mat_CreateVer(f.tmp_path, NULL, MAT_FT_MAT5);
        bool ok = mat != NULL && mat_write_vars(mat, &t, csv_path, top, field);
        if (mat != NULL) {
            ok = Mat_Close(mat) == 0 && ok;
        }
        st = ok ? pmo_atomic_commit(&f, err)
                : (pmo_atomic_abort(&f),
                   pmo_fail(err, PMO_ERR_IO, "%s:0: cannot write the MAT file (expected room on "
                                             "its device)",
                            mat_path));
    }
    free(top);
    free(field);
    mat_table_free(&t);
    return st;
}

pmo_status mat_write_beside(const char *dir, const char *const *names, size_t n, pmo_err *err)
{
    for (size_t k = 0; k < n; ++k) {
        char csv[1200], mat[1200];
        size_t l = strlen(names[k]);
        if (l < 5 || strcmp(names[k] + l - 4, ".csv") != 0) {
            return pmo_fail(err, PMO_ERR_ARG, "mat_write_beside: '%s' (expected NAME.csv)",
                            names[k]);
        }
        snprintf(csv, sizeof csv, "%s/%s", dir, names[k]);
        snprintf(mat, sizeof mat, "%s/%.*s.mat", dir, (int)(l - 4), names[k]);
        pmo_status st = mat_write_from_csv(csv, mat, err);
        if (st != PMO_OK) {
            return st;
        }
    }
    return PMO_OK;
}
