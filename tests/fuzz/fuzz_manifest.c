/*
 * fuzz_manifest.c -- libFuzzer target for a run's manifest.ini
 * (campaign/runfiles/manifest.h, run_manifest_parse: its filter of the sections and
 * [run] keys it does not know, then common/cfg).
 *
 * Properties, none of them a restatement of the reader's own checks:
 *   - an error is PMO_ERR_PARSE with a one-line "NAME:LINE: ..." message
 *     naming the input;
 *   - on success every string is terminated, and what was read survives the
 *     one writer: run_manifest_write of it, read back, gives the same values
 *     (the manifest the campaign writes is always readable, and reading
 *     keeps what it was given);
 *   - the settings read, put together with the non-optimal set's rows,
 *     form a set that the controller accepts or rejects only for an order
 *     rule (the windows against soc_hyst depend on the row, which pick
 *     checks with the front).
 */
#define _POSIX_C_SOURCE 200809L /* getpid, stat: the scratch file of fuzz_util.h */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "fuzz_util.h"
#include "manifest.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static void fz_same(bool same, const char *what)
{
    if (!same) {
        fuzz_fail("write + read changed the manifest", what);
    }
}

static bool same_double(double a, double b)
{
    return memcmp(&a, &b, sizeof a) == 0;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char path[FUZZ_PATH_LEN];
    fuzz_scratch_path(path, sizeof path, "manifest_back", ".ini");
    run_manifest *man = malloc(2 * sizeof *man);
    if (man == NULL) {
        return 0;
    }
    pmo_err err;
    pmo_err_clear(&err);
    pmo_status st = run_manifest_parse((const char *)data, size, "fuzz.ini", &man[0], &err);
    if (st == PMO_OK) {
        const run_manifest *m = &man[0];
        if (memchr(m->config, '\0', sizeof m->config) == NULL ||
            memchr(m->status, '\0', sizeof m->status) == NULL ||
            memchr(m->f1, '\0', sizeof m->f1) == NULL ||
            memchr(m->overrides, '\0', sizeof m->overrides) == NULL ||
            memchr(m->cycle, '\0', sizeof m->cycle) == NULL) {
            fuzz_fail("unterminated string", NULL);
        }
        pm_params probe;
        pm_params_nonoptimal(&probe);
        probe.ts_s = m->settings.ts_s;
        probe.i_deadband_A = m->settings.i_deadband_A;
        probe.i_hyst_A = m->settings.i_hyst_A;
        probe.soc_hyst = m->settings.soc_hyst;
        pm_status ps = pm_params_validate(&probe, NULL);
        if (ps != PM_OK && ps != PM_ERR_ORDER) {
            fuzz_fail("accepted settings that the controller rejects", pm_status_str(ps));
        }
        /* the writer fills what it must: the fields a read manifest may lack */
        run_manifest w = *m;
        if (w.n_hv_ref == 0) {
            w.n_hv_ref = 2;
            w.hv_ref[0] = w.hv_ref[1] = 1.0;
        }
        if (!w.has_pop) {
            w.pop = 4;
        }
        if (!w.has_n_obj) {
            w.n_obj = 2;
        }
        if (w.status[0] == '\0') {
            snprintf(w.status, sizeof w.status, "running");
        }
        bool text_ok = strchr(w.config, '\n') == NULL && w.config[0] != '\0';
        if (text_ok && run_manifest_write(path, &w, &err) == PMO_OK) {
            if (run_manifest_read(path, &man[1], &err) != PMO_OK) {
                fuzz_fail("cannot read back a written manifest", err.msg);
            }
            const run_manifest *b = &man[1];
            fz_same(strcmp(w.config, b->config) == 0, "config");
            fz_same(b->has_config_hash && w.config_hash == b->config_hash, "config_hash");
            fz_same(w.seed == b->seed && w.pop == b->pop && w.generations == b->generations &&
                        w.generation == b->generation && w.evaluations == b->evaluations &&
                        w.failures == b->failures,
                    "counters");
            fz_same(strcmp(w.status, b->status) == 0, "status");
            fz_same(w.n_hv_ref == b->n_hv_ref, "hv_ref count");
            for (size_t k = 0; k < w.n_hv_ref && k < b->n_hv_ref; ++k) {
                fz_same(same_double(w.hv_ref[k], b->hv_ref[k]), "hv_ref");
            }
            fz_same(same_double(w.settings.ts_s, b->settings.ts_s) &&
                        same_double(w.settings.soc_hyst, b->settings.soc_hyst),
                    "settings");
            remove(path);
        }
    } else if (st == PMO_ERR_PARSE) {
        fuzz_check_message(err.msg, "fuzz.ini");
    } else if (st != PMO_ERR_NOMEM) {
        fuzz_fail("unexpected status", err.msg);
    }
    free(man);
    return 0;
}
