/*
 * verify.h -- the model checks of the paper's section 4, as library code:
 * each check runs a test profile on a component model, measures, compares
 * with an independent expectation (closed form, the paper's numbers) and
 * fills plant_check records.  'pmopt verify' prints them and 'make test'
 * asserts them.  A check may write its trace as CSV into 'out_dir' (NULL: no
 * files).  Nothing here prints.
 *
 * Implemented in verify_storage.c (battery_pulse*, sc_*), verify_dcdc.c
 * (dcdc_step*), verify_demand.c (nedc_demand*).
 */
#ifndef PLANT_VERIFY_H
#define PLANT_VERIFY_H

#include <stdbool.h>
#include <stddef.h>

#include "pmo_status.h"

#define PLANT_CHECK_NAME_LEN 64

typedef struct plant_check {
    char name[PLANT_CHECK_NAME_LEN]; /* e.g. "battery_pulse_soc_gain" */
    double measured;
    double expected;
    double tol;        /* absolute tolerance on |measured - expected| unless 'relative' */
    bool relative;     /* tol is a fraction of |expected| */
    bool pass;
    char unit[16];     /* unit of measured/expected, "" if none */
} plant_check;

/* A growable-free list: the caller provides storage for 'cap' checks. */
typedef struct plant_check_list {
    plant_check *items;
    size_t n;
    size_t cap;
} plant_check_list;

/* Appends one check and computes 'pass'.  PMO_ERR_RANGE when the list is full. */
pmo_status plant_check_add(plant_check_list *list, const char *name, double measured,
                           double expected, double tol, bool relative, const char *unit,
                           pmo_err *err);

#endif /* PLANT_VERIFY_H */
