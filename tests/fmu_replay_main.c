/*
 * fmu_replay_main.c -- built by test_fmu at run time from controller/'s
 * firmware core and a header of 'pmopt codegen' (-DRP_HEADER="path"
 * -DRP_PARAMS=sym_params, and -DPM_REAL_FLOAT for the float build): reads a
 * 'simulate --controller-trace' file (controller.csv) on stdin, feeds each
 * row's inputs to pm_step (rounded to pm_real, as the FMU's setters round
 * them) and prints what it returns, one line per row:
 *     I_FC I_BAT I_SC MODE SATURATED     (currents as C99 "%a")
 * The controller's trace of that build on those inputs: the reference the
 * float FMU is compared with, and, in the double build, a check of this
 * program against simulate's own requests.
 * Usage: fmu_replay < controller.csv
 */
#include <stdio.h>
#include <stdlib.h>

#include "pm_core.h"
#include RP_HEADER

int main(void)
{
    char line[1024];
    if (fgets(line, sizeof line, stdin) == NULL) { /* the header */
        fprintf(stderr, "fmu_replay: no input\n");
        return 2;
    }
    pm_state st;
    if (pm_init(&st, &RP_PARAMS, NULL) != PM_OK) {
        fprintf(stderr, "fmu_replay: invalid parameter set\n");
        return 2;
    }
    while (fgets(line, sizeof line, stdin) != NULL) {
        double t_s = 0.0, i_board_A = 0.0, soc_bat = 0.0, soc_sc = 0.0;
        if (sscanf(line, "%lf,%lf,%lf,%lf", &t_s, &i_board_A, &soc_bat, &soc_sc) != 4) {
            fprintf(stderr, "fmu_replay: bad row '%s'\n", line);
            return 2;
        }
        pm_inputs in = {(pm_real)i_board_A, (pm_real)soc_bat, (pm_real)soc_sc};
        pm_outputs out;
        pm_status s = pm_step(&st, &RP_PARAMS, &in, &out);
        printf("%a %a %a %d %d %d\n", (double)out.i_fc_A, (double)out.i_bat_A,
               (double)out.i_sc_A, (int)out.mode, out.bat_saturated ? 1 : 0, (int)s);
    }
    return 0;
}
