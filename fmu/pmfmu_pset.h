/*
 * pmfmu_pset.h -- the controller's parameter set as FMU parameters, for
 * every model kind that holds one (pmfmu_ctrl.c, pmfmu_loop.c): field i of
 * pm_core.h's flat view at value reference PMFMU_VR_SET(0) + i.  The
 * PM_N_VEC LUT values and SoC boundaries are tunable (set in
 * initialization or step mode; the set is validated with
 * pm_params_validate when the next step starts, an invalid set is an error
 * naming the field), i_deadband_A, i_hyst_A and soc_hyst fixed (before
 * initialization ends), ts_s a constant (the step).  Values are stored as
 * pm_real: in the float build (PM_REAL_FLOAT) a value set is rounded to
 * binary32, as the float build's header rounds it.  Internal to the FMU's
 * sources.
 */
#ifndef PMFMU_PSET_H
#define PMFMU_PSET_H

#include <stdbool.h>
#include <stddef.h>

#include "pm_core.h"
#include "pmfmu_base.h"

/* Field i of the set (NULL for a bad index). */
pm_real *pmfmu_pset_field(pm_params *p, size_t i);

/* The field a value reference names, or PM_N_FIELDS; '*set' (may be
 * NULL) its set, 0 .. n_sets - 1 (value references PMFMU_VR_SET(set) + i). */
size_t pmfmu_pset_locate(unsigned vr, size_t n_sets, size_t *set);

/* The field's name (pm_meta's, from the generated model header). */
const char *pmfmu_pset_name(size_t i);

/* Sets field i (from pmfmu_pset_index) to 'v' under the variability rules
 * above; '*changed' becomes true.  Logs and returns PMFMU_ERROR when the
 * field may not be set now. */
int pmfmu_pset_set(const pmfmu_base *b, pm_params *p, bool *changed, size_t i, double v);

/* pm_params_validate on 'p', the offending field named; clears '*changed'
 * on success. */
int pmfmu_pset_validate(const pmfmu_base *b, const pm_params *p, bool *changed,
                        const char *function);

/* The text of a controller status. */
const char *pmfmu_pm_status_text(pm_status s);

#endif /* PMFMU_PSET_H */
