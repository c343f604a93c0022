/*
 * overrides.h -- the sizing overrides of a configuration, and the keys of
 * its --set overrides (config.h).
 *
 * Overrides are the text a campaign records in RUN/manifest.ini ('overrides
 * = ...'): "none", or comma-separated items
 *   sc_parallel=K   supercap strings in parallel ([supercap] sc_parallel)
 *   n_fc=N          fuel-cell modules in series ([fuelcell] n_fc); the FC
 *                   converter's rating [dcdc_fc] p_rated_kW is scaled by
 *                   N / (the file's n_fc) so that its load fraction, and
 *                   hence its efficiency, stays that of the file's sizing
 * K and N are decimal integers in 1 .. OVERRIDES_MAX_UNITS.
 *
 * Nothing here prints.
 */
#ifndef PMOPT_OVERRIDES_H
#define PMOPT_OVERRIDES_H

#include <stddef.h>

#include "config.h"
#include "pmo_status.h"

#define OVERRIDES_MAX_UNITS 1000
#define OVERRIDES_LEN 128

/* Applies override text 'text' (see above) to '*cfg'; 'where' names the
 * text's origin in messages ("FILE:LINE" or an option).  PMO_ERR_PARSE
 * "WHERE: override 'ITEM' ... (expected sc_parallel=K or n_fc=N ...)" for an
 * item that does not parse; the config is then unchanged.  The result is
 * validated with plant_params_validate. */
pmo_status overrides_apply(pmopt_config *cfg, const char *text, const char *where,
                           pmo_err *err);

/* The override text of a sizing: "sc_parallel=K" and, when n_fc > 0,
 * ",n_fc=N".  'buf' of OVERRIDES_LEN bytes. */
void overrides_format(size_t sc_parallel, size_t n_fc, char *buf, size_t n);

/* The left side of override 'arg' ("SECTION.KEY=VALUE") without its
 * spaces, into key[cap] (cut to fit). */
void overrides_set_key(const char *arg, char *key, size_t cap);

/* PMO_ERR_ARG "--set: ARG: WHY (expected EXPECTED)" when one of cfg->sets
 * (the --set overrides applied) sets 'key' ("SECTION.KEY"; spaces in the
 * override's left side ignored), e.g. a sweep's supercap.sc_parallel, which
 * the sizes set. */
pmo_status overrides_refuse_set(const pmopt_config *cfg, const char *key, const char *why,
                                const char *expected, pmo_err *err);

#endif /* PMOPT_OVERRIDES_H */
