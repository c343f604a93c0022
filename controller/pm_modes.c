/*
 * pm_modes.c -- mode selection block (Moulik & Soeffker 2016, fig 16).
 *
 * Input: the load current I_board [A] and the SoCs of battery and supercap
 * (fractions).  Output: the mode number 1..PM_N_MODES that indexes the LUT
 * block.  The table, the direction deadband/hysteresis and the SoC Schmitt
 * triggers are documented in pm.h ("MODE TABLE").
 *
 * Why Schmitt triggers: a SoC that hovers at a boundary (measurement noise,
 * or the controller itself reversing the current at the boundary) would flip
 * the mode every sample with plain comparisons; each flag here changes only
 * after the SoC has crossed its whole band of width soc_hyst, so the number
 * of switches caused by noise of amplitude < soc_hyst/2 is at most one.
 */
#include "pm.h"

#define PM_AS_INFO(id, name, cond, intent) {name, cond, intent},
static const pm_mode_info pm_mode_infos[PM_N_MODES] = {PM_MODE_LIST(PM_AS_INFO)};
#undef PM_AS_INFO

/* PM_N_MODES is written as a number so that generated headers can use it in
 * preprocessor conditions; this fails to compile if it disagrees with the list. */
typedef char pm_n_modes_matches_list[(PM_MODE_END - 1 == PM_N_MODES) ? 1 : -1];

const pm_mode_info *pm_mode_describe(pm_mode m)
{
    if (m < PM_MODE_DRIVE_BOTH_LOW || m > PM_N_MODES) {
        return NULL;
    }
    return &pm_mode_infos[(size_t)m - 1u];
}

/* "Low" trigger: set below 'lo', cleared at or above 'lo + h'. */
static bool pm_low_trigger(bool was, pm_real x, pm_real lo, pm_real h)
{
    return was ? (x < lo + h) : (x < lo);
}

/* "High" trigger: set at or above 'hi', cleared below 'hi - h'. */
static bool pm_high_trigger(bool was, pm_real x, pm_real hi, pm_real h)
{
    return was ? (x >= hi - h) : (x >= hi);
}

/* Direction with deadband 'db' and hysteresis 'ih' (0 <= ih <= db). */
static int8_t pm_direction(int8_t was, pm_real i_A, pm_real db, pm_real ih)
{
    const pm_real keep = db - ih; /* a held direction needs only |I| > db - ih */
    if (was > 0 && i_A > keep) {
        return 1;
    }
    if (was < 0 && i_A < -keep) {
        return -1;
    }
    if (i_A > db) {
        return 1;
    }
    if (i_A < -db) {
        return -1;
    }
    return 0;
}

pm_mode pm_select_mode(pm_state *st, const pm_params *p, const pm_inputs *in)
{
    const pm_real h = p->soc_hyst;
    st->dir = pm_direction(st->dir, in->i_board_A, p->i_deadband_A, p->i_hyst_A);
    st->bat_low = pm_low_trigger(st->bat_low, in->soc_bat, p->b_min, h);
    st->bat_high = pm_high_trigger(st->bat_high, in->soc_bat, p->b_max, h);
    st->sc_low = pm_low_trigger(st->sc_low, in->soc_sc, p->sc_min, h);
    st->sc_high = pm_high_trigger(st->sc_high, in->soc_sc, p->sc_max, h);
    st->sc_below = pm_low_trigger(st->sc_below, in->soc_sc, p->sc_opt_low, h);
    st->sc_above = pm_high_trigger(st->sc_above, in->soc_sc, p->sc_opt_high, h);

    if (st->dir > 0) {
        if (st->bat_low && st->sc_low) {
            return PM_MODE_DRIVE_BOTH_LOW;
        }
        if (st->bat_low) {
            return PM_MODE_DRIVE_BAT_LOW;
        }
        if (st->sc_low) {
            return PM_MODE_DRIVE_SC_LOW;
        }
        if (st->bat_high || st->sc_high) {
            return PM_MODE_DRIVE_HIGH;
        }
        return PM_MODE_DRIVE_NORMAL;
    }
    if (st->dir < 0) {
        if (!st->sc_above) {
            return PM_MODE_BRAKE_SC;
        }
        if (!st->sc_high) {
            return PM_MODE_BRAKE_SC_TOP;
        }
        if (!st->bat_high) {
            return PM_MODE_BRAKE_BAT;
        }
        return PM_MODE_BRAKE_FULL;
    }
    if (st->sc_below) {
        return PM_MODE_STAND_SC_LOW;
    }
    if (st->sc_above && !st->bat_high) {
        return PM_MODE_STAND_SC_HIGH;
    }
    if (st->bat_low) {
        return PM_MODE_STAND_BAT_LOW;
    }
    if (!st->bat_high) {
        return PM_MODE_STAND_NORMAL;
    }
    return PM_MODE_STAND_HOLD;
}
