/*
 * fmu_replay_main.c -- built by test_fmu at run time from controller/'s
 * firmware core and a header of 'pmopt codegen' (-DRP_HEADER="path"
 * -DRP_PARAMS=sym_params, and -DPM_REAL_FLOAT for the float build; or a
 * multi-set header with -DRP_MULTI=sym_multi): reads a
 * 'simulate --controller-trace' file (controller.csv) on stdin, feeds each
 * row's inputs to pm_step (rounded to pm_real, as the FMU's setters round
 * them) and prints what it returns, one line per row:
 *     I_FC I_BAT I_SC MODE SATURATED STATUS SET   (currents as C99 "%a";
 *     SET the set in use, 1..N, with RP_MULTI, which feeds each row's
 *     v_mps to the recognizer; 1 otherwise)
 * The controller's trace of that build on those inputs: the reference the
 * float FMU is compared with, and, in the double build, a check of this
 * program against simulate's own requests.
 * Usage: fmu_replay < controller.csv
 */
#include <stdio.h>
#include <stdlib.h>

#include "pm_core.h"
#if defined(RP_MULTI)
#include "pm_multi.h"
#endif
#include RP_HEADER

int main(void)
{
    char line[1024];
    if (fgets(line, sizeof line, stdin) == NULL) { /* the header */
        fprintf(stderr, "fmu_replay: no input\n");
        return 2;
    }
#if defined(RP_MULTI)
    pm_multi_state st;
    if (pm_multi_init(&st, &RP_MULTI, NULL, NULL) != PM_OK) {
        fprintf(stderr, "fmu_replay: invalid multi-set parameters\n");
        return 2;
    }
#else
    pm_state st;
    if (pm_init(&st, &RP_PARAMS, NULL) != PM_OK) {
        fprintf(stderr, "fmu_replay: invalid parameter set\n");
        return 2;
    }
#endif
    while (fgets(line, sizeof line, stdin) != NULL) {
        double t_s = 0.0, i_board_A = 0.0, soc_bat = 0.0, soc_sc = 0.0, v_mps = 0.0;
        double skip[3];
        int mode = 0, sat = 0;
        if (sscanf(line, "%lf,%lf,%lf,%lf,%lf,%lf,%lf,%d,%d,%lf", &t_s, &i_board_A, &soc_bat,
                   &soc_sc, &skip[0], &skip[1], &skip[2], &mode, &sat, &v_mps) != 10) {
            fprintf(stderr, "fmu_replay: bad row '%s'\n", line);
            return 2;
        }
        pm_inputs in = {(pm_real)i_board_A, (pm_real)soc_bat, (pm_real)soc_sc};
        pm_outputs out;
#if defined(RP_MULTI)
        pm_status s = pm_multi_step(&st, &RP_MULTI, &in, (pm_real)v_mps, &out);
        unsigned set = (unsigned)st.rec.active + 1u;
#else
        pm_status s = pm_step(&st, &RP_PARAMS, &in, &out);
        unsigned set = 1u;
#endif
        printf("%a %a %a %d %d %d %u\n", (double)out.i_fc_A, (double)out.i_bat_A,
               (double)out.i_sc_A, (int)out.mode, out.bat_saturated ? 1 : 0, (int)s, set);
    }
    return 0;
}
