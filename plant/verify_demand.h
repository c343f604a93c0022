/*
 * verify_demand.h -- the 'nedc_demand' checks (paper eq 3-5 and 11): the
 * net energy the vehicle draws from the DC bus over the paper's 1200 s NEDC,
 * its mean power, the energy of the EUDC window 820-1144 s, and the fuel-cell
 * mean power of eq 5.  Implemented in verify_demand.c on top of vehicle.h.
 */
#ifndef PLANT_VERIFY_DEMAND_H
#define PLANT_VERIFY_DEMAND_H

#include "cycle.h"
#include "pmo_status.h"
#include "vehicle.h"
#include "verify.h"

/* Paper values (eq 3, 4, 5, 11) and the tolerances of the issue. */
#define NEDC_DEMAND_ENERGY_NET_KJ 3821.0
#define NEDC_DEMAND_POWER_MEAN_KW 3.184
#define NEDC_DEMAND_WINDOW_T0_S 820.0
#define NEDC_DEMAND_WINDOW_T1_S 1144.0
#define NEDC_DEMAND_ENERGY_WINDOW_KJ 3100.0
#define NEDC_DEMAND_POWER_FC_AVG_KW 3.515
#define NEDC_DEMAND_ETA_DCDC_FRAC 0.98 /* eq 5 */
#define NEDC_DEMAND_ETA_FC_FRAC 0.92   /* eq 5 */

/* Computes the demand of 'veh' on 'cyc' (expected: the NEDC with 20 s idle
 * lead, 1200 s) at 'ts_s' and appends four checks to 'list':
 *   nedc_demand_energy_net_kJ     3821 kJ +-1 %
 *   nedc_demand_power_mean_kW     3.184 kW +-1 %
 *   nedc_demand_energy_window_kJ  3100 kJ +-2 % (820-1144 s)
 *   nedc_demand_power_fc_avg_kW   3.515 kW +-1 % (eq 5: mean / (0.98*0.92))
 * A failed check is not an error: PMO_OK with pass = false.  Errors: invalid
 * params or ts_s, a cycle shorter than 1144 s (PMO_ERR_RANGE), a full list.
 * Nothing is printed; thread-safe. */
pmo_status plant_checks_nedc_demand(const veh_params *veh, const cycle *cyc, double ts_s,
                                    plant_check_list *list, pmo_err *err);

#endif /* PLANT_VERIFY_DEMAND_H */
