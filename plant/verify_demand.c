/*
 * verify_demand.c -- 'nedc_demand' checks (see verify_demand.h): the
 * backward vehicle model's bus demand against the paper's eq 3-5 and 11.
 * Energies in J internally, reported in kJ and kW.
 */
#include "verify_demand.h"

#include "units.h"

pmo_status plant_checks_nedc_demand(const veh_params *veh, const cycle *cyc, double ts_s,
                                    plant_check_list *list, pmo_err *err)
{
    if (veh == NULL || cyc == NULL || list == NULL) {
        return pmo_fail(err, PMO_ERR_ARG, "plant_checks_nedc_demand: NULL argument");
    }
    veh_demand d;
    pmo_status st = veh_demand_create(veh, cyc, ts_s, &d, err);
    if (st != PMO_OK) {
        return st;
    }
    veh_demand_stats s;
    veh_demand_stats_compute(&d, &s);
    double window_J = 0.0;
    st = veh_demand_energy_window_J(&d, NEDC_DEMAND_WINDOW_T0_S, NEDC_DEMAND_WINDOW_T1_S,
                                    &window_J, err);
    veh_demand_free(&d);
    if (st != PMO_OK) {
        return st;
    }
    double fc_avg_W = s.power_mean_W / (NEDC_DEMAND_ETA_DCDC_FRAC * NEDC_DEMAND_ETA_FC_FRAC);
    st = plant_check_add(list, "nedc_demand_energy_net_kJ", s.energy_net_J / PMO_J_PER_KJ,
                         NEDC_DEMAND_ENERGY_NET_KJ, 0.01, true, "kJ", err);
    if (st == PMO_OK) {
        st = plant_check_add(list, "nedc_demand_power_mean_kW", s.power_mean_W / PMO_W_PER_KW,
                             NEDC_DEMAND_POWER_MEAN_KW, 0.01, true, "kW", err);
    }
    if (st == PMO_OK) {
        st = plant_check_add(list, "nedc_demand_energy_window_kJ", window_J / PMO_J_PER_KJ,
                             NEDC_DEMAND_ENERGY_WINDOW_KJ, 0.02, true, "kJ", err);
    }
    if (st == PMO_OK) {
        st = plant_check_add(list, "nedc_demand_power_fc_avg_kW", fc_avg_W / PMO_W_PER_KW,
                             NEDC_DEMAND_POWER_FC_AVG_KW, 0.01, true, "kW", err);
    }
    return st;
}
