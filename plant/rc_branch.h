/*
 * rc_branch.h -- exact solution of one parallel RC branch under a constant
 * current, shared by the battery's two transient networks (eq 6), the
 * supercap's two branches (eq 16-17) and the fast fidelity's loss integrals.
 *
 * Over a step of length dt the branch voltage relaxes exponentially toward
 * its steady value u_inf (= current * R, sign as the caller defines it):
 *   u(t) = u_inf + (u0 - u_inf) e^(-t/tau),   tau = R C
 * written with expm1 so that steps much shorter than tau keep full
 * precision.  An rc_branch caches the two exponentials for one (tau, dt), so
 * a fixed-step simulation computes them once instead of every sample.
 */
#ifndef PLANT_RC_BRANCH_H
#define PLANT_RC_BRANCH_H

typedef struct rc_branch {
    double tau_s;  /* R C */
    double dt_s;   /* step the factors are for */
    double em1;    /* expm1(-dt/tau) = e^(-dt/tau) - 1 */
    double em1_2;  /* expm1(-2 dt/tau) */
} rc_branch;

/* Factors for time constant tau_s (> 0) and step dt_s (>= 0). */
void rc_branch_init(rc_branch *b, double tau_s, double dt_s);

/* Voltage after one step from u0_V toward u_inf_V. */
static inline double rc_branch_step(const rc_branch *b, double u0_V, double u_inf_V)
{
    return u0_V + (u0_V - u_inf_V) * b->em1;
}

/* Integral of u(t)^2 over the step [V^2 s]: divided by R it is the energy
 * dissipated in the branch's resistor.
 *   int_0^dt u^2 = u_inf^2 dt + 2 u_inf d tau (1 - e^(-dt/tau))
 *                  + d^2 tau/2 (1 - e^(-2dt/tau)),      d = u0 - u_inf. */
static inline double rc_branch_square_integral(const rc_branch *b, double u0_V, double u_inf_V)
{
    double d = u0_V - u_inf_V;
    return u_inf_V * u_inf_V * b->dt_s - 2.0 * u_inf_V * d * b->tau_s * b->em1 -
           d * d * 0.5 * b->tau_s * b->em1_2;
}

#endif /* PLANT_RC_BRANCH_H */
