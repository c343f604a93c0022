/*
 * overrides.c -- the sizing overrides of a configuration and the keys of
 * its --set overrides (overrides.h).
 */
#include "overrides.h"

#include <stdio.h>
#include <string.h>

/* A decimal integer in 1 .. OVERRIDES_MAX_UNITS filling all of [s, s + n). */
static bool parse_units(const char *s, size_t n, size_t *out)
{
    if (n == 0 || n > 4) {
        return false;
    }
    size_t v = 0;
    for (size_t i = 0; i < n; ++i) {
        if (s[i] < '0' || s[i] > '9') {
            return false;
        }
        v = 10 * v + (size_t)(s[i] - '0');
    }
    if (v < 1 || v > OVERRIDES_MAX_UNITS) {
        return false;
    }
    *out = v;
    return true;
}

pmo_status overrides_apply(pmopt_config *cfg, const char *text, const char *where,
                           pmo_err *err)
{
    if (strcmp(text, "none") == 0 || text[0] == '\0') {
        return PMO_OK;
    }
    plant_params p = cfg->plant;
    size_t file_n_fc = cfg->plant.fc.n_fc;
    const char *item = text;
    while (*item != '\0') {
        const char *end = strchr(item, ',');
        size_t len = end != NULL ? (size_t)(end - item) : strlen(item);
        const char *eq = memchr(item, '=', len);
        size_t v = 0;
        bool ok = eq != NULL && parse_units(eq + 1, len - (size_t)(eq + 1 - item), &v);
        size_t klen = eq != NULL ? (size_t)(eq - item) : 0;
        if (ok && klen == 11 && strncmp(item, "sc_parallel", 11) == 0) {
            p.sc.n_parallel = v;
        } else if (ok && klen == 4 && strncmp(item, "n_fc", 4) == 0) {
            p.fc.n_fc = v;
            p.dcdc_fc.p_rated_W = cfg->plant.dcdc_fc.p_rated_W * (double)v / (double)file_n_fc;
        } else {
            return pmo_fail(err, PMO_ERR_PARSE,
                            "%s: override '%.*s' does not parse (expected sc_parallel=K or "
                            "n_fc=N with K, N in 1..%d, comma-separated, or none)",
                            where, (int)(len > 60 ? 60 : len), item, OVERRIDES_MAX_UNITS);
        }
        item += len;
        if (*item == ',') {
            ++item;
            if (*item == '\0') {
                return pmo_fail(err, PMO_ERR_PARSE,
                                "%s: overrides '%s' end with a comma (expected another item)",
                                where, text);
            }
        }
    }
    pmo_err verr;
    if (plant_params_validate(&p, &verr) != PMO_OK) {
        return pmo_fail(err, PMO_ERR_PARSE, "%s: overrides '%s': %s", where, text, verr.msg);
    }
    cfg->plant = p;
    return PMO_OK;
}

void overrides_format(size_t sc_parallel, size_t n_fc, char *buf, size_t n)
{
    if (n_fc > 0) {
        snprintf(buf, n, "sc_parallel=%zu,n_fc=%zu", sc_parallel, n_fc);
    } else {
        snprintf(buf, n, "sc_parallel=%zu", sc_parallel);
    }
}

void overrides_set_key(const char *arg, char *key, size_t cap)
{
    size_t n = 0;
    for (const char *c = arg; *c != '\0' && *c != '='; ++c) {
        if (*c != ' ' && *c != '\t' && n + 1 < cap) {
            key[n++] = *c;
        }
    }
    if (cap > 0) {
        key[n] = '\0';
    }
}

pmo_status overrides_refuse_set(const pmopt_config *cfg, const char *key, const char *why,
                                const char *expected, pmo_err *err)
{
    for (size_t k = 0; k < cfg->n_sets; ++k) {
        char lhs[PMOPT_SET_LEN];
        overrides_set_key(cfg->sets[k], lhs, sizeof lhs);
        if (strcmp(lhs, key) == 0) {
            return pmo_fail(err, PMO_ERR_ARG, "--set: %s: %s (expected %s)", cfg->sets[k], why,
                            expected);
        }
    }
    return PMO_OK;
}
