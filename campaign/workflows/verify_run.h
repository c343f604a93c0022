/*
 * verify_run.h -- 'pmopt verify' as a library: the component model checks
 * of the paper's section 4 on a configuration (the battery pulse test, the
 * supercap charge test, the DC/DC step test) and the NEDC demand
 * calibration (eq 3-5, 11), in that order, with their CSV traces and plots
 * (figs 9-13) in 'out_dir' when given.
 *
 * The demand checks are the NEDC's: a cycle shorter than their 820 .. 1144
 * s window is refused before any work (PMO_ERR_PARSE at the cycle).  Errors:
 * PMO_ERR_PARSE / PMO_ERR_ARG for bad input, nothing written; another code
 * when a check could not run.  A check that fails is not an error: the list
 * says pass or fail.  Nothing printed; a plot that could not be made leaves
 * its reason in '*note'.
 */
#ifndef PMOPT_VERIFY_RUN_H
#define PMOPT_VERIFY_RUN_H

#include <stddef.h>

#include "config.h"
#include "pmo_status.h"
#include "verify.h"

typedef struct verify_request {
    const char *config_path;
    const char *const *sets;
    size_t n_sets;
    const char *cycle_path;   /* NULL: the config's */
    const char *out_dir;      /* NULL: no traces, no plots */
} verify_request;

pmo_status campaign_verify(const verify_request *rq, plant_check_list *list, pmo_err *note,
                           pmo_err *err);

#endif /* PMOPT_VERIFY_RUN_H */
