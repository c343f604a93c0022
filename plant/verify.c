/*
 * verify.c -- the check list shared by all section-4 checks (verify.h).
 */
#include "verify.h"

#include <math.h>
#include <stdio.h>

pmo_status plant_check_add(plant_check_list *list, const char *name, double measured,
                           double expected, double tol, bool relative, const char *unit,
                           pmo_err *err)
{
    if (list->n >= list->cap) {
        return pmo_fail(err, PMO_ERR_RANGE, "plant_check_add: list full (%zu) at %s", list->cap,
                        name);
    }
    plant_check *c = &list->items[list->n++];
    snprintf(c->name, sizeof c->name, "%s", name);
    snprintf(c->unit, sizeof c->unit, "%s", unit != NULL ? unit : "");
    c->measured = measured;
    c->expected = expected;
    c->tol = tol;
    c->relative = relative;
    double allowed = relative ? tol * fabs(expected) : tol;
    c->pass = isfinite(measured) && fabs(measured - expected) <= allowed;
    return PMO_OK;
}
