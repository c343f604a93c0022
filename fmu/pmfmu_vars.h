/*
 * pmfmu_vars.h -- the variables of pmopt's FMUs (FMI 2.0 / 3.0
 * co-simulation, Modelica Association, "Functional Mock-up Interface"),
 * one list that both sides read: the FMU's binary (the wrapper in fmu/, compiled by
 * 'pmopt fmu') answers get/set calls by these value references, and the
 * model description that codegen/cg_fmu.c writes declares them.  A change
 * here changes both, so they cannot disagree.
 *
 * Value references:
 *   0               time (the independent variable; declared by FMI 3 only)
 *   1 .. 99         the fixed inputs, outputs and locals of PMFMU_CTRL_VARS
 *                   (the controller FMU) or PMFMU_LOOP_VARS (the closed loop)
 *   900, 901        the closed loop's initial SoCs
 *   1000 * (K + 1) + i   field i (pm_core.h's flat view, 0 .. PM_N_FIELDS-1)
 *                   of parameter set K (0-based; a single-set FMU has set 0)
 *
 * Each X(ID, VR, NAME, TYPE, CAUSALITY, UNIT, DESCRIPTION): TYPE one of
 * PMFMU_T_*, CAUSALITY one of PMFMU_C_*, UNIT "" for none.  The real
 * inputs are continuous-time signals that the model samples once, at the
 * start of each step; everything else changes only in a step.
 *
 * C99, no allocation; only macros.
 */
#ifndef PMFMU_VARS_H
#define PMFMU_VARS_H

#define PMFMU_T_REAL 0
#define PMFMU_T_INT 1
#define PMFMU_T_BOOL 2
#define PMFMU_T_STRING 3

#define PMFMU_C_INPUT 0
#define PMFMU_C_OUTPUT 1
#define PMFMU_C_LOCAL 2

#define PMFMU_VR_TIME 0u
/* First value reference of the parameter fields of set K: PMFMU_VR_SET(K) + i. */
#define PMFMU_VR_SET_STRIDE 1000u
#define PMFMU_VR_SET(k) (PMFMU_VR_SET_STRIDE * ((unsigned)(k) + 1u))

/* The controller FMU: the inputs pm_step reads (and the speed the
 * drive-pattern recognizer of a multi-set FMU reads), its requests, mode
 * and status, and the requests as exact C99 hexadecimal strings ("%a"),
 * for a client that prints reals with fewer than 17 digits. */
#define PMFMU_CTRL_VARS(X)                                                                       \
    X(PMFMU_VR_I_BOARD, 1u, "i_board_A", PMFMU_T_REAL, PMFMU_C_INPUT, "A",                       \
      "bus load current I_board at the bus, + drive, - brake (sampled at the start of the step)") \
    X(PMFMU_VR_SOC_BAT, 2u, "soc_bat", PMFMU_T_REAL, PMFMU_C_INPUT, "1",                         \
      "battery state of charge, fraction 0..1")                                                  \
    X(PMFMU_VR_SOC_SC, 3u, "soc_sc", PMFMU_T_REAL, PMFMU_C_INPUT, "1",                           \
      "supercapacitor state of charge, fraction 0..1")                                           \
    X(PMFMU_VR_I_FC, 10u, "i_fc_A", PMFMU_T_REAL, PMFMU_C_OUTPUT, "A",                           \
      "fuel-cell converter current request, bus side, >= 0")                                     \
    X(PMFMU_VR_I_BAT, 11u, "i_bat_A", PMFMU_T_REAL, PMFMU_C_OUTPUT, "A",                         \
      "battery converter current request, bus side, + discharge")                                \
    X(PMFMU_VR_I_SC, 12u, "i_sc_A", PMFMU_T_REAL, PMFMU_C_OUTPUT, "A",                           \
      "supercapacitor converter current request, bus side, + discharge")                         \
    X(PMFMU_VR_MODE, 13u, "mode", PMFMU_T_INT, PMFMU_C_OUTPUT, "",                               \
      "mode of the step, 1..14 as in fig 16 of Moulik and Soeffker 2016 (0 before the first)")   \
    X(PMFMU_VR_STATUS, 14u, "status", PMFMU_T_INT, PMFMU_C_OUTPUT, "",                           \
      "pm_step status of the step: 0 ok, 2 an input was NaN or Inf (the requests are then NaN)") \
    X(PMFMU_VR_BAT_SAT, 15u, "bat_saturated", PMFMU_T_BOOL, PMFMU_C_OUTPUT, "",                  \
      "the battery request was clipped to its row's I_bat_min / I_bat_max")                      \
    X(PMFMU_VR_X_I_FC, 20u, "exact.i_fc_A", PMFMU_T_STRING, PMFMU_C_LOCAL, "",                   \
      "i_fc_A as a C99 hexadecimal floating constant (exact)")                                   \
    X(PMFMU_VR_X_I_BAT, 21u, "exact.i_bat_A", PMFMU_T_STRING, PMFMU_C_LOCAL, "",                 \
      "i_bat_A as a C99 hexadecimal floating constant (exact)")                                  \
    X(PMFMU_VR_X_I_SC, 22u, "exact.i_sc_A", PMFMU_T_STRING, PMFMU_C_LOCAL, "",                   \
      "i_sc_A as a C99 hexadecimal floating constant (exact)")

/* The multi-set controller FMU adds the recognizer's input and its choice. */
#define PMFMU_MULTI_VARS(X)                                                                      \
    X(PMFMU_VR_V, 4u, "v_mps", PMFMU_T_REAL, PMFMU_C_INPUT, "m/s",                               \
      "vehicle speed, read by the drive-pattern recognizer every step")                          \
    X(PMFMU_VR_ACTIVE_SET, 16u, "active_set", PMFMU_T_INT, PMFMU_C_OUTPUT, "",                   \
      "parameter set in use, 1..N (the recognized drive-pattern class)")

/* The closed-loop FMU: the vehicle's speed and the road's grade in, the
 * backward vehicle, the controller and the fast plant inside; the storages'
 * states, the fuel, the stored-energy change and the sources' currents out
 * (what 'pmopt simulate' prints, as running totals since the start). */
#define PMFMU_LOOP_VARS(X)                                                                       \
    X(PMFMU_VR_L_V, 1u, "v_mps", PMFMU_T_REAL, PMFMU_C_INPUT, "m/s",                             \
      "vehicle speed (sampled at the start of each step)")                                       \
    X(PMFMU_VR_L_GRADE, 2u, "grade_frac", PMFMU_T_REAL, PMFMU_C_INPUT, "",                       \
      "road grade, rise over run (sampled at the start of each step)")                           \
    X(PMFMU_VR_L_SOC_BAT, 10u, "soc_bat", PMFMU_T_REAL, PMFMU_C_OUTPUT, "",                      \
      "battery state of charge at the end of the step, fraction")                                \
    X(PMFMU_VR_L_SOC_SC, 11u, "soc_sc", PMFMU_T_REAL, PMFMU_C_OUTPUT, "",                        \
      "supercapacitor state of charge at the end of the step, fraction")                         \
    X(PMFMU_VR_L_FUEL, 12u, "fuel_kJ", PMFMU_T_REAL, PMFMU_C_OUTPUT, "kJ",                       \
      "hydrogen used since the start times its lower heating value 120 MJ/kg")                  \
    X(PMFMU_VR_L_H2, 13u, "h2_g", PMFMU_T_REAL, PMFMU_C_OUTPUT, "g",                             \
      "hydrogen used since the start (paper eq 49)")                                             \
    X(PMFMU_VR_L_JFC, 14u, "j_fc_kJ", PMFMU_T_REAL, PMFMU_C_OUTPUT, "kJ",                        \
      "fuel-cell electric energy since the start (paper eq 50)")                                 \
    X(PMFMU_VR_L_DE, 15u, "de_store_kJ", PMFMU_T_REAL, PMFMU_C_OUTPUT, "kJ",                     \
      "change of the energy the battery and supercapacitor hold since the start")                \
    X(PMFMU_VR_L_IFC_SRC, 16u, "i_fc_src_A", PMFMU_T_REAL, PMFMU_C_OUTPUT, "A",                  \
      "fuel-cell current at its terminals")                                                      \
    X(PMFMU_VR_L_IBAT_SRC, 17u, "i_bat_src_A", PMFMU_T_REAL, PMFMU_C_OUTPUT, "A",                \
      "battery current at its terminals, + discharge")                                           \
    X(PMFMU_VR_L_ISC_SRC, 18u, "i_sc_src_A", PMFMU_T_REAL, PMFMU_C_OUTPUT, "A",                  \
      "supercapacitor current at its terminals, + discharge")                                    \
    X(PMFMU_VR_L_IBOARD, 19u, "i_board_A", PMFMU_T_REAL, PMFMU_C_OUTPUT, "A",                    \
      "bus load current the vehicle drew in the step")                                           \
    X(PMFMU_VR_L_MODE, 20u, "mode", PMFMU_T_INT, PMFMU_C_OUTPUT, "",                             \
      "controller mode of the step, 1..14 (0 before the first)")                                 \
    X(PMFMU_VR_L_STATUS, 21u, "status", PMFMU_T_INT, PMFMU_C_OUTPUT, "",                         \
      "0 ok; otherwise the step failed (a non-finite input, a storage out of 0..1)")            \
    X(PMFMU_VR_L_X_FUEL, 30u, "exact.fuel_kJ", PMFMU_T_STRING, PMFMU_C_LOCAL, "",                \
      "fuel_kJ as a C99 hexadecimal floating constant (exact)")                                  \
    X(PMFMU_VR_L_X_SOC_BAT, 31u, "exact.soc_bat", PMFMU_T_STRING, PMFMU_C_LOCAL, "",             \
      "soc_bat as a C99 hexadecimal floating constant (exact)")                                  \
    X(PMFMU_VR_L_X_SOC_SC, 32u, "exact.soc_sc", PMFMU_T_STRING, PMFMU_C_LOCAL, "",               \
      "soc_sc as a C99 hexadecimal floating constant (exact)")

/* The closed loop's initial SoCs: fixed parameters (the set's [init]). */
#define PMFMU_VR_L_SOC_BAT0 900u
#define PMFMU_VR_L_SOC_SC0 901u

#define PMFMU_AS_VR_ENUM(id, vr, name, type, caus, unit, desc) id = vr,
enum pmfmu_ctrl_vr { PMFMU_CTRL_VARS(PMFMU_AS_VR_ENUM) PMFMU_MULTI_VARS(PMFMU_AS_VR_ENUM) };
enum pmfmu_loop_vr { PMFMU_LOOP_VARS(PMFMU_AS_VR_ENUM) };

#endif /* PMFMU_VARS_H */
