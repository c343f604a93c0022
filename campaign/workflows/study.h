/*
 * study.h -- the priority study of the paper's section 7 (fig 24): the
 * three cases picked from one campaign's front,
 *   Case 1  the balance NSGA-II ends with          pick --by knee
 *   Case 2  high priority on fuel, less on dSoC    pick --by weights=0.8,0.2
 *   Case 3  highest priority on fuel, least dSoC   pick --by weights=1,0
 * each simulated with the fast fidelity on the run's plant: RUN/config.ini
 * with the --set overrides recorded in RUN/manifest.ini (set_1 ...), then
 * the study's own --set overrides (one of the same key replaces the
 * recorded one), then the sizing 'overrides' recorded there (e.g.
 * sc_parallel=2 from a sweep; overrides.h).  The built-in non-optimal set
 * is simulated on the same plant, and its charge balance (charge_balance.h,
 * SAE J1711 style) gives the slope that converts every case's fuel to zero
 * stored-energy change.  DIR (default RUN/study_priority) gets:
 *   priority.csv       case, rule, front_row, the energy account of
 *                      study_util.h (fuel_kJ, h2_g, j_fc_kJ, de_store_kJ,
 *                      e_total_kJ = J_FC - dE_store, fuel_sustain_kJ,
 *                      e_terminal_kJ = fig 25's measure, e_load_kJ,
 *                      unmet_kJ, e_loss_dcdc_kJ, e_loss_bat_kJ,
 *                      e_loss_sc_kJ, e_loss_resistive_kJ,
 *                      e_loss_selfdischarge_kJ), dsoc_bat, dsoc_sc (final -
 *                      initial), penalty (eq 51-53), soc_bat_min,
 *                      soc_sc_std, soc_bat_range
 *   case<N>.ini        the case's parameter set (as 'pmopt pick' writes it)
 *   trace_case<N>.csv  its closed loop at 10 Hz (study_util.h columns)
 *   priority.{gp,png,svg}  SoC_b, SoC_sc and P_FC of the three cases on
 *                      shared axes (fig 24)
 *   report.md          what was run (with every --set), the tables (the
 *                      cases and the non-optimal set with its J1711
 *                      intercept), the plot, the findings
 * Every file is written to a temporary name and renamed.  Everything is
 * read and checked before anything is written: PMO_ERR_PARSE / PMO_ERR_ARG
 * for bad input (a recorded override that no longer loads:
 * "MANIFEST:LINE: ..."; a --set that does not: "--set: ..."; a --set of
 * supercap.sc_parallel or fuelcell.n_fc where the run's sizing overrides
 * set them), other codes for a simulation or write that failed.  Nothing
 * here prints.
 */
#ifndef PMOPT_STUDY_H
#define PMOPT_STUDY_H

#include <stdbool.h>
#include <stddef.h>

#include "pmo_status.h"
#include "study_report.h"

/* Runs the study of RUN into 'out_dir' (NULL: RUN/study_priority) with the
 * study's --set overrides 'sets' ("SECTION.KEY=VALUE", n_sets of them; may
 * be NULL when 0), applied after the run's recorded ones. */
pmo_status campaign_study_priority(const char *run_dir, const char *out_dir,
                                   const char *const *sets, size_t n_sets,
                                   study_priority_result *res, pmo_err *err);

#endif /* PMOPT_STUDY_H */
