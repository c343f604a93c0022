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
 *                   (the controller FMU) or PMFMU_PLANT_VARS (the closed loop)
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

#define PMFMU_AS_VR_ENUM(id, vr, name, type, caus, unit, desc) id = vr,
enum pmfmu_ctrl_vr { PMFMU_CTRL_VARS(PMFMU_AS_VR_ENUM) PMFMU_MULTI_VARS(PMFMU_AS_VR_ENUM) };

#endif /* PMFMU_VARS_H */
