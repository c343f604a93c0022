/*
 * params_io.h -- the controller parameter file (INI) that 'simulate --params',
 * 'pick' and 'codegen' read and write:
 *
 *   [provenance]          optional: where the set comes from (free text)
 *   source = ...          e.g. "runs/ref front.csv row 12"
 *   [mode.<name>]         one section per mode of pm.h, all PM_N_MODES required
 *   i_fcin_A, powersplit, i_bat_max_A, i_bat_min_A, ratelimit_fc_Aps, ratelimit_bat_Aps
 *   [bounds]              b_min, b_max, sc_min, sc_max, sc_opt_low, sc_opt_high
 *   [init]                soc_bat_init, soc_sc_init
 *   [settings]            optional: ts_s, i_deadband_A, i_hyst_A, soc_hyst
 *
 * Every decision variable is required; values are written with %.17g so that
 * a written file reads back to the same bits.  Errors: "FILE:LINE: ..." with
 * PMO_ERR_PARSE; a value that pm_params_validate rejects is reported at the
 * line of the offending key.
 */
#ifndef PMOPT_PARAMS_IO_H
#define PMOPT_PARAMS_IO_H

#include <stdbool.h>

#include "design.h"
#include "pm.h"
#include "pmo_status.h"

#define PMOPT_PROVENANCE_LEN 512

typedef struct pmopt_params_file {
    design design;  /* the controller's set and its initial SoCs ([init]) */
    char provenance[PMOPT_PROVENANCE_LEN]; /* [provenance] source, "" if absent */
} pmopt_params_file;

/* Reads 'path'; the fixed settings not in the file keep the values of
 * 'settings_from' (e.g. the config's ts_s; NULL: the non-optimal set's).
 * '*out' is written on success. */
pmo_status pmopt_params_read(const char *path, const pm_params *settings_from,
                             pmopt_params_file *out, pmo_err *err);

/* The ranges the reader accepts, checked on a set in memory (pick builds
 * one from a front row): false with the first field outside its range in
 * '*bad' and the range in '*lo', '*hi'. */
bool pmopt_params_in_range(const pmopt_params_file *pf, size_t *bad, double *lo, double *hi);

/* The range the reader accepts for design field 'i' (false for a bad index). */
bool pmopt_params_range(size_t i, double *lo, double *hi);

/* The set a command runs: the file at 'path', or the built-in non-optimal
 * set when 'path' is NULL (provenance "built-in non-optimal set"), with the
 * settings the file leaves out from the non-optimal set and the
 * configuration's sample time 'ts_s'.  A file whose [settings] ts_s differs
 * from 'ts_s': PMO_ERR_PARSE at its line.  Read errors as input errors. */
pmo_status pmopt_params_load_for(const char *path, double ts_s, pmopt_params_file *pf,
                                 pmo_err *err);

/* Writes 'pf' to 'path' atomically (temporary file, then rename). */
pmo_status pmopt_params_write(const char *path, const pmopt_params_file *pf, pmo_err *err);

#endif /* PMOPT_PARAMS_IO_H */
