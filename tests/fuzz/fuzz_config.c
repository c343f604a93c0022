/*
 * fuzz_config.c -- libFuzzer target for the whole-program configuration
 * (campaign/config/config.h, pmopt_config_load: every section table of the plant,
 * vehicle, cycle, solver and objective, then each module's validation).
 *
 * pmopt_config_load takes a path, so each input is written to a scratch
 * file first (fuzz_util.h).  Properties:
 *   - an error is PMO_ERR_PARSE or PMO_ERR_IO with a one-line
 *     "PATH:LINE: ..." message naming the scratch file;
 *   - on success the recorded path and the FNV-1a 64 content hash match the
 *     input, and when the cycle is the built-in NEDC, loading it gives a
 *     cycle of 1180 s + idle_lead_s (cycle.h).  A CSV source is not opened:
 *     the fuzzer would pick arbitrary paths of this machine.
 */
#define _POSIX_C_SOURCE 200809L /* getpid, stat: the scratch file of fuzz_util.h */
#include <math.h>
#include <stdint.h>
#include <string.h>

#include "config.h"
#include "pmo_util.h"
#include "fuzz_util.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char path[FUZZ_PATH_LEN];
    fuzz_scratch_path(path, sizeof path, "config", ".ini");
    if (!fuzz_write_file(path, data, size)) {
        return 0;
    }
    pmopt_config *cfg = malloc(sizeof *cfg);
    if (cfg == NULL) {
        remove(path);
        return 0;
    }
    pmo_err err;
    pmo_err_clear(&err);
    pmo_status st = pmopt_config_load(path, cfg, &err);
    if (st == PMO_OK) {
        if (strcmp(cfg->path, path) != 0) {
            fuzz_fail("config path not recorded", cfg->path);
        }
        if (cfg->content_hash != pmo_fnv1a64(PMO_FNV1A64_INIT, data, size)) {
            fuzz_fail("content hash differs from the input's", NULL);
        }
        if (!(cfg->sim.ts_s > 0.0) || !isfinite(cfg->sim.ts_s)) {
            fuzz_fail("ts_s not positive", NULL);
        }
        if (strcmp(cfg->cycle.source, "nedc") == 0) {
            cycle c;
            pmo_err cerr;
            pmo_err_clear(&cerr);
            if (pmopt_config_load_cycle(cfg, NULL, &c, &cerr) != PMO_OK) {
                fuzz_fail("built-in NEDC does not load", cerr.msg);
            }
            double want_s = CYCLE_NEDC_DURATION_S + cfg->cycle.idle_lead_s;
            if (!pmo_near(cycle_duration_s(&c), want_s, 1e-12, 1e-9)) {
                fuzz_fail("NEDC duration differs from 1180 s + idle_lead_s", NULL);
            }
            cycle_free(&c);
        }
    } else if (st == PMO_ERR_PARSE || st == PMO_ERR_IO) {
        fuzz_check_message(err.msg, path);
    } else {
        fuzz_fail("unexpected status", err.msg);
    }
    free(cfg);
    remove(path);
    return 0;
}
