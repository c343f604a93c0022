/*
 * rc_branch.c -- exponential factors and the closed-form square integral of
 * an RC branch under constant current (rc_branch.h).
 */
#include "rc_branch.h"

#include <math.h>

void rc_branch_init(rc_branch *b, double tau_s, double dt_s)
{
    b->tau_s = tau_s;
    b->dt_s = dt_s;
    b->em1 = expm1(-dt_s / tau_s);
    b->em1_2 = expm1(-2.0 * dt_s / tau_s);
}
