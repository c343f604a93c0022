/*
 * rc_branch.c -- exponential factors and the closed-form square integral of
 * an RC branch under constant current (rc_branch.h):
 *   int_0^dt u^2 = u_inf^2 dt + 2 u_inf d tau (1 - e^(-dt/tau))
 *                  + d^2 tau/2 (1 - e^(-2dt/tau)),      d = u0 - u_inf.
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

double rc_branch_square_integral(const rc_branch *b, double u0_V, double u_inf_V)
{
    double d = u0_V - u_inf_V;
    return u_inf_V * u_inf_V * b->dt_s - 2.0 * u_inf_V * d * b->tau_s * b->em1 -
           d * d * 0.5 * b->tau_s * b->em1_2;
}
