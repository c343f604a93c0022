/*
 * cli_util.c -- shared helpers of the pmopt subcommands (see cli_util.h).
 */
#include "cli_util.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cfg.h"
#include "cli_common.h"

/* Writes text[0, n) with control and non-ASCII bytes escaped (\n, \t,
 * \xHH): a name that holds a newline cannot split the one-line message. */
static void put_escaped(FILE *fp, const char *text, size_t n)
{
    for (size_t i = 0; i < n; ++i) {
        unsigned char c = (unsigned char)text[i];
        if (c == '\n') {
            fputs("\\n", fp);
        } else if (c == '\t') {
            fputs("\\t", fp);
        } else if (c < 0x20 || c == 0x7f) {
            fprintf(fp, "\\x%02x", c);
        } else {
            fputc((int)c, fp);
        }
    }
}

void pmopt_cli_print_message(FILE *fp, const char *prefix, const char *msg)
{
    size_t len = strlen(msg);
    /* the leading "PATH:LINE:" of a file's message: a long PATH loses its
     * middle, never the reason */
    size_t path_len = 0;
    for (size_t i = 0; i < len; ++i) {
        if (msg[i] == ':' && i + 1 < len && isdigit((unsigned char)msg[i + 1])) {
            size_t j = i + 1;
            while (j < len && isdigit((unsigned char)msg[j])) {
                ++j;
            }
            if (j < len && msg[j] == ':') {
                path_len = i;
                break;
            }
        }
    }
    if (prefix != NULL) {
        fputs(prefix, fp);
    }
    if (path_len > PMOPT_CLI_PATH_SHOWN) {
        size_t head = PMOPT_CLI_PATH_SHOWN / 3, tail = PMOPT_CLI_PATH_SHOWN - head - 3;
        put_escaped(fp, msg, head);
        fputs("...", fp);
        put_escaped(fp, msg + path_len - tail, len - (path_len - tail));
    } else {
        put_escaped(fp, msg, len);
    }
    fputc('\n', fp);
}

int pmopt_cli_input_error(const pmo_err *err)
{
    const char *msg = err != NULL && err->msg[0] != '\0' ? err->msg : "bad input";
    pmopt_cli_print_message(stderr, NULL, msg);
    return PMOPT_EXIT_INPUT;
}

int pmopt_cli_exit_of(pmo_status st)
{
    if (st == PMO_OK) {
        return PMOPT_EXIT_OK;
    }
    return st == PMO_ERR_PARSE || st == PMO_ERR_ARG ? PMOPT_EXIT_INPUT : PMOPT_EXIT_FAIL;
}

int pmopt_cli_fail(const char *cmd, pmo_status st, const pmo_err *err)
{
    int rc = pmopt_cli_exit_of(st);
    if (rc == PMOPT_EXIT_INPUT) {
        return pmopt_cli_input_error(err);
    }
    const char *msg = err != NULL && err->msg[0] != '\0' ? err->msg : pmo_status_str(st);
    char prefix[80];
    snprintf(prefix, sizeof prefix, "pmopt %s: ", cmd);
    pmopt_cli_print_message(stderr, prefix, msg);
    return rc;
}

int pmopt_cli_usage_error(const char *cmd, const char *fmt, ...)
{
    char what[PMO_ERR_MSG_LEN];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(what, sizeof what, fmt, ap);
    va_end(ap);
    char line[PMO_ERR_MSG_LEN + 64];
    snprintf(line, sizeof line, "%s (try 'pmopt %s --help')", what, cmd);
    char prefix[80];
    snprintf(prefix, sizeof prefix, "pmopt %s: ", cmd);
    pmopt_cli_print_message(stderr, prefix, line);
    return PMOPT_EXIT_INPUT;
}

pmo_status pmopt_cli_parse_double(const char *option, const char *text, double lo, double hi,
                                  double *out, pmo_err *err)
{
    double v = 0.0;
    if (text == NULL || !cfg_parse_double(text, &v)) {
        return pmo_fail(err, PMO_ERR_ARG, "%s: '%s' is not a number (expected %g .. %g)", option,
                        text != NULL ? text : "", lo, hi);
    }
    if (v < lo || v > hi) {
        return pmo_fail(err, PMO_ERR_ARG, "%s: %s out of range (expected %g .. %g)", option, text,
                        lo, hi);
    }
    *out = v;
    return PMO_OK;
}

pmo_status pmopt_cli_parse_size(const char *option, const char *text, size_t lo, size_t hi,
                                size_t *out, pmo_err *err)
{
    bool digits = text != NULL && text[0] != '\0';
    for (const char *p = text; digits && *p != '\0'; ++p) {
        digits = isdigit((unsigned char)*p) != 0;
    }
    if (!digits) {
        return pmo_fail(err, PMO_ERR_ARG, "%s: '%s' is not an integer (expected %zu .. %zu)",
                        option, text != NULL ? text : "", lo, hi);
    }
    errno = 0;
    unsigned long long v = strtoull(text, NULL, 10);
    if (errno == ERANGE || v < lo || v > hi) {
        return pmo_fail(err, PMO_ERR_ARG, "%s: %s out of range (expected %zu .. %zu)", option,
                        text, lo, hi);
    }
    *out = (size_t)v;
    return PMO_OK;
}

pmo_status pmopt_cli_parse_range(const char *option, const char *text, double lo, double hi,
                                 double *a, double *b, pmo_err *err)
{
    const char *colon = text != NULL ? strchr(text, ':') : NULL;
    char first[64];
    if (colon == NULL || (size_t)(colon - text) >= sizeof first) {
        return pmo_fail(err, PMO_ERR_ARG, "%s: '%s' (expected A:B, e.g. 820:1144)", option,
                        text != NULL ? text : "");
    }
    memcpy(first, text, (size_t)(colon - text));
    first[colon - text] = '\0';
    double x = 0.0;
    double y = 0.0;
    pmo_status st = pmopt_cli_parse_double(option, first, lo, hi, &x, err);
    if (st == PMO_OK) {
        st = pmopt_cli_parse_double(option, colon + 1, lo, hi, &y, err);
    }
    if (st == PMO_OK && !(x < y)) {
        st = pmo_fail(err, PMO_ERR_ARG, "%s: '%s' (expected A < B)", option, text);
    }
    if (st == PMO_OK) {
        *a = x;
        *b = y;
    }
    return st;
}

const char *const pmopt_cli_formats[] = {"csv", "mat", NULL};
