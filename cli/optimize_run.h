/*
 * optimize_run.h -- one optimization campaign with its run directory, as
 * 'pmopt optimize' runs it (cmd_optimize.c documents the files), callable by
 * other commands (the sweep runs one per size).  It prints progress on
 * stderr (unless quiet) and a key=value summary on stdout, like the command.
 */
#ifndef PMOPT_OPTIMIZE_RUN_H
#define PMOPT_OPTIMIZE_RUN_H

#include <stdbool.h>
#include <stddef.h>

#include "config.h"

typedef struct pmopt_optimize_request {
    const char *config_path;     /* the configuration file: copied into RUN, its hash recorded */
    const pmopt_config *config;  /* NULL: load config_path; else use this one (e.g. modified) */
    const char *overrides;       /* how 'config' differs from the file, e.g. "sc_parallel=2";
                                    recorded in manifest.ini and checked on resume; NULL: none */
    const char *out_dir;         /* RUN */
    const char *cycle_path;      /* --cycle, or NULL */
    bool resume, verify_front, quiet;
    const char *pop_s, *gen_s, *seed_s, *threads_s; /* command-line overrides as text, or NULL */
} pmopt_optimize_request;

typedef struct pmopt_optimize_summary {
    bool complete;       /* all generations done (false: interrupted or failed) */
    size_t generation, evaluations, failures, front_size;
    double hv, wall_s;
    size_t knee_row;     /* front.csv row of the knee, SIZE_MAX if none */
} pmopt_optimize_summary;

/* Runs (or resumes) the campaign; returns the exit status of 'pmopt
 * optimize' (0 done, 1 interrupted or failed, 2 bad input) after printing
 * any error as one line on stderr. */
int pmopt_optimize_run(const pmopt_optimize_request *rq, pmopt_optimize_summary *sum);

#endif /* PMOPT_OPTIMIZE_RUN_H */
