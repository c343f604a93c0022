/*
 * cli_common.h -- option-table entries that several commands share (the
 * ones that load a configuration): CONFIG, --set, --cycle.  Each macro
 * takes the command's arguments struct 'args_t' and the member its value goes
 * to.
 */
#ifndef PMOPT_CLI_COMMON_H
#define PMOPT_CLI_COMMON_H

#include <stddef.h>

#include "cli_options.h"
#include "config.h"

/* CONFIG: the first argument (a pmopt_config file, config.h). */
#define PMOPT_CLI_CONFIG_ARG(args_t, member)                                                       \
    {.name = "CONFIG", .type = PMOPT_OPT_PATH, .flags = PMOPT_OPT_REQUIRED,                     \
     .offset = offsetof(args_t, member),                                                          \
     .help = "the configuration file (configs/reference.ini is the paper's set-up)"}

/* --set SECTION.KEY=VALUE into the pmopt_cli_list 'member', at most
 * PMOPT_MAX_SETS (the configuration's own limit). */
#define PMOPT_CLI_SET_OPTION(args_t, member)                                                       \
    {.name = "--set", .arg = "SECTION.KEY=VALUE", .type = PMOPT_OPT_STRING,                     \
     .flags = PMOPT_OPT_REPEAT, .offset = offsetof(args_t, member), .max = PMOPT_MAX_SETS,        \
     .help = "overrides one key of CONFIG after the file is read, checked as the file is (the "  \
             "section is the longest prefix that names one)"}

/* --cycle FILE.csv into the path 'member'. */
#define PMOPT_CLI_CYCLE_OPTION(args_t, member)                                                     \
    {.name = "--cycle", .arg = "FILE.csv", .type = PMOPT_OPT_PATH,                              \
     .offset = offsetof(args_t, member),                                                          \
     .help = "replaces the configured drive cycle (used as is, without idle_lead_s)"}

/* --format csv|mat into the string 'member' (NULL: csv); mat: a MAT file
 * beside every CSV the command writes (campaign/mat_io.h). */
extern const char *const pmopt_cli_formats[];
#define PMOPT_CLI_FORMAT_OPTION(args_t, member)                                                    \
    {.name = "--format", .type = PMOPT_OPT_ENUM, .offset = offsetof(args_t, member),             \
     .choices = pmopt_cli_formats, .default_text = "csv",                                         \
     .help = "mat: also a MAT file (MATLAB level 5) beside every CSV written, the same values, "  \
             "a variable per column with its unit"}

/* true when a --format value asks for MAT files. */
#define PMOPT_CLI_WANTS_MAT(value) ((value) != NULL && (value)[0] == 'm')

#endif /* PMOPT_CLI_COMMON_H */
