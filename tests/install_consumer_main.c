/*
 * install_consumer_main.c -- a program outside pmopt's tree, built by
 * test_install against an installed pmopt ('make install' into a
 * temporary DESTDIR) with nothing but 'pkg-config --cflags --libs
 * pmopt-controller' and a header the installed 'pmopt codegen' wrote
 * (-DCONSUMER_HEADER="path", symbol 'cons'): the controller at standstill
 * for N samples, one line per sample: I_FC (C99 "%a") MODE_NAME.
 * Usage: install_consumer N SOC_BAT SOC_SC
 */
#include <stdio.h>
#include <stdlib.h>

#include "pm.h"
#include CONSUMER_HEADER

int main(int argc, char **argv)
{
    if (argc != 4) {
        fprintf(stderr, "usage: %s N SOC_BAT SOC_SC\n", argv[0]);
        return 2;
    }
    long n = strtol(argv[1], NULL, 10);
    pm_state st;
    if (pm_init(&st, &cons_params, NULL) != PM_OK) {
        fprintf(stderr, "pm_init refused the generated set\n");
        return 1;
    }
    pm_inputs in = {0.0, strtod(argv[2], NULL), strtod(argv[3], NULL)};
    for (long k = 0; k < n; ++k) {
        pm_outputs out;
        if (pm_step(&st, &cons_params, &in, &out) != PM_OK) {
            return 1;
        }
        const pm_mode_info *mi = pm_mode_describe(out.mode); /* the library's metadata */
        printf("%a %s\n", out.i_fc_A, mi != NULL ? mi->name : "?");
    }
    return 0;
}
