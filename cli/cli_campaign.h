/*
 * cli_campaign.h -- what the campaign commands ('pmopt optimize', 'pmopt
 * sweep', and pmopt-mpi around them) share on the command line: the budget
 * options (entries of their option tables), SIGINT/SIGTERM, the process-wide
 * evaluator, the progress display of a campaign on stderr, and the key=value
 * summary of one campaign on stdout.
 */
#ifndef PMOPT_CLI_CAMPAIGN_H
#define PMOPT_CLI_CAMPAIGN_H

#include <signal.h>
#include <stdbool.h>
#include <stddef.h>

#include "cli_options.h"
#include "optimize.h"

/* --pop, --generations, --seed, --threads as entries of the option table of
 * the command whose arguments struct is 'args_t': each fills the request at
 * member path 'rq' (optimize_request and sweep_request name them alike:
 * pop/has_pop, ...).  Their ranges and meanings are the [optimize] keys'
 * (config.h), their defaults those keys of CONFIG; --pop is even. */
#define PMOPT_CLI_BUDGET_OPTIONS(args_t, rq)                                                   \
    {.name = "--pop", .arg = "N", .type = PMOPT_OPT_SIZE,                                      \
     .flags = PMOPT_OPT_EVEN | PMOPT_OPT_GIVEN, .offset = offsetof(args_t, rq.pop),            \
     .given_offset = offsetof(args_t, rq.has_pop), .config_key = "optimize.pop",              \
     .help = "population size"},                                                               \
    {.name = "--generations", .arg = "G", .type = PMOPT_OPT_SIZE, .flags = PMOPT_OPT_GIVEN,    \
     .offset = offsetof(args_t, rq.generations),                                               \
     .given_offset = offsetof(args_t, rq.has_generations),                                     \
     .config_key = "optimize.generations"},                                                    \
    {.name = "--seed", .arg = "S", .type = PMOPT_OPT_SIZE, .flags = PMOPT_OPT_GIVEN,           \
     .offset = offsetof(args_t, rq.seed), .given_offset = offsetof(args_t, rq.has_seed),       \
     .config_key = "optimize.seed"},                                                           \
    {.name = "--threads", .arg = "T", .type = PMOPT_OPT_SIZE, .flags = PMOPT_OPT_GIVEN,        \
     .offset = offsetof(args_t, rq.threads), .given_offset = offsetof(args_t, rq.has_threads), \
     .config_key = "optimize.threads"}

/* How progress is shown: nothing when quiet, a bar on a terminal, one line
 * per generation otherwise; warnings are "pmopt CMD: ..." lines. */
typedef struct optimize_view {
    bool quiet, tty;
    const char *cmd;
} optimize_view;

/* SIGINT/SIGTERM for a campaign command: the first asks for a stop after
 * the current generation (the flag below becomes nonzero), a second ends
 * the process at once (every file of a run is complete at any instant, so
 * nothing is lost but the generation in progress).  The handlers are
 * installed by _install and the previous ones put back by _restore. */
void pmopt_cli_signals_install(void);
void pmopt_cli_signals_restore(void);
/* The flag the handlers set (process state of the CLI, the only one). */
const volatile sig_atomic_t *pmopt_cli_stop_flag(void);

/* The evaluator every campaign of this process hands its individuals to
 * (pmopt-mpi's ranks; NULL, the default: the process's own threads);
 * 'evaluator' must outlive the commands. */
void pmopt_cli_set_evaluator(const optimize_evaluator *evaluator);

/* The view of command 'cmd' (quiet or not; a bar when stderr is a
 * terminal), and hooks that print for it, stop on the flag above and
 * evaluate through the evaluator set above ('view' must outlive them). */
void pmopt_cli_optimize_view(const char *cmd, bool quiet, optimize_view *view);
void pmopt_cli_optimize_hooks(optimize_view *view, optimize_hooks *hooks);

/* run=, status=, generation=, ... report= lines of one campaign. */
void pmopt_cli_print_optimize_summary(const optimize_request *rq, const optimize_summary *sum);

#endif /* PMOPT_CLI_CAMPAIGN_H */
