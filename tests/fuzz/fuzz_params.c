/*
 * fuzz_params.c -- libFuzzer target for the controller parameter file
 * reader (campaign/runfiles/params_io.h, pmopt_params_read; the file format of
 * 'simulate --params', 'pick' and 'codegen').
 *
 * pmopt_params_read takes a path, so each input is written to a scratch
 * file (fuzz_util.h).  Properties:
 *   - an error is PMO_ERR_PARSE or PMO_ERR_IO with a one-line
 *     "PATH:LINE: ..." message naming the scratch file;
 *   - on success pm_params_validate accepts the set, and writing it with
 *     pmopt_params_write then reading that file back gives the same bits in
 *     every one of the PM_N_FIELDS fields (the %.17g round trip params_io.h
 *     promises).
 */
#define _POSIX_C_SOURCE 200809L /* getpid, stat: the scratch file of fuzz_util.h */
#include <stdint.h>
#include <string.h>

#include "fuzz_util.h"
#include "params_io.h"
#include "pm.h"

static void fz_same_bits(const design *a, const design *b)
{
    for (size_t i = 0; i < DESIGN_N_FIELDS; ++i) {
        double va = design_get(a, i), vb = design_get(b, i);
        if (memcmp(&va, &vb, sizeof va) != 0) {
            fuzz_fail("write + read does not give the same bits", design_field_name(i));
        }
    }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char path[FUZZ_PATH_LEN];
    char back[FUZZ_PATH_LEN];
    fuzz_scratch_path(path, sizeof path, "params", ".ini");
    fuzz_scratch_path(back, sizeof back, "params_back", ".ini");
    if (!fuzz_write_file(path, data, size)) {
        return 0;
    }
    pmopt_params_file *pf = calloc(2, sizeof *pf);
    if (pf == NULL) {
        remove(path);
        return 0;
    }
    pm_params settings;
    pm_params_nonoptimal(&settings);
    pmo_err err;
    pmo_err_clear(&err);
    pmo_status st = pmopt_params_read(path, &settings, &pf[0], &err);
    if (st == PMO_OK) {
        if (design_validate(&pf[0].design, NULL) != PM_OK) {
            fuzz_fail("accepted a set that design_validate rejects", NULL);
        }
        if (memchr(pf[0].provenance, '\0', sizeof pf[0].provenance) == NULL) {
            fuzz_fail("provenance not terminated", NULL);
        }
        if (pmopt_params_write(back, &pf[0], &err) != PMO_OK) {
            fuzz_fail("cannot write an accepted set", err.msg);
        }
        if (pmopt_params_read(back, &settings, &pf[1], &err) != PMO_OK) {
            fuzz_fail("cannot read back a written set", err.msg);
        }
        fz_same_bits(&pf[0].design, &pf[1].design);
        remove(back);
    } else if (st == PMO_ERR_PARSE || st == PMO_ERR_IO) {
        fuzz_check_message(err.msg, path);
    } else {
        fuzz_fail("unexpected status", err.msg);
    }
    free(pf);
    remove(path);
    return 0;
}
