/*
 * fuzz_front.c -- libFuzzer target for the campaign's front.csv reader
 * (campaign/runfiles/front_io.h, pmopt_front_parse; the input is the file's bytes, length
 * given).
 *
 * Properties:
 *   - an error is PMO_ERR_PARSE (or PMO_ERR_NOMEM) with a one-line
 *     "fuzz.csv:LINE: ..." message and no values left allocated;
 *   - on success the first column is "row", 1 <= n_cols <=
 *     PMOPT_FRONT_MAX_COLS, every name is non-empty and terminated, every
 *     column is found by name (pmopt_front_col gives the first column of
 *     that name) and every value is readable (ASan checks the table's
 *     size) and finite or NaN.
 *
 * Found by this target and fixed: the reader accepted NUL bytes (a header
 * "row,\0..." gave an empty column name, a field "1\0x" read as 1); it now
 * rejects any input with a NUL byte, which is checked below.
 * tests/fuzz/corpus/front/nul_header.csv keeps the input that showed it.
 */
#define _POSIX_C_SOURCE 200809L /* getpid, stat: the scratch file of fuzz_util.h */
#include <math.h>
#include <stdbool.h>
#include <stdint.h>
#include <string.h>

#include "front_io.h"
#include "fuzz_util.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    pmopt_front *fr = malloc(sizeof *fr);
    if (fr == NULL) {
        return 0;
    }
    pmo_err err;
    pmo_err_clear(&err);
    bool has_nul = size > 0 && memchr(data, '\0', size) != NULL;
    pmo_status st = pmopt_front_parse((const char *)data, size, "fuzz.csv", fr, &err);
    if (st == PMO_OK && has_nul) {
        fuzz_fail("input with a NUL byte accepted", NULL);
    }
    if (st == PMO_OK) {
        if (fr->n_cols < 1 || fr->n_cols > PMOPT_FRONT_MAX_COLS ||
            strcmp(fr->names[0], "row") != 0) {
            fuzz_fail("bad header accepted", NULL);
        }
        for (size_t c = 0; c < fr->n_cols; ++c) {
            if (memchr(fr->names[c], '\0', PMOPT_FRONT_NAME_LEN) == NULL) {
                fuzz_fail("unterminated column name", NULL);
            }
            if (fr->names[c][0] == '\0') {
                fuzz_fail("empty column name accepted", NULL);
            }
            long found = pmopt_front_col(fr, fr->names[c]);
            if (found < 0 || (size_t)found > c || strcmp(fr->names[found], fr->names[c]) != 0) {
                fuzz_fail("column not found by its name", fr->names[c]);
            }
        }
        for (size_t r = 0; r < fr->n_rows; ++r) {
            for (size_t c = 0; c < fr->n_cols; ++c) {
                double v = pmopt_front_at(fr, r, c);
                if (isinf(v)) {
                    fuzz_fail("infinite value accepted", fr->names[c]);
                }
            }
        }
        pmopt_front_free(fr);
    } else if (st == PMO_ERR_PARSE) {
        fuzz_check_message(err.msg, "fuzz.csv");
        if (fr->values != NULL) {
            fuzz_fail("failed parse left values allocated", err.msg);
        }
    } else if (st == PMO_ERR_NOMEM) {
        pmopt_front_free(fr);
    } else {
        fuzz_fail("unexpected status", err.msg);
    }
    free(fr);
    return 0;
}
