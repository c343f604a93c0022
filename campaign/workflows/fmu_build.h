/*
 * fmu_build.h -- the system side of building an FMU (fmu.h): a private
 * staging directory, the C compiler found and run in it, the directory
 * removed afterwards.  Internal to campaign/workflows/.
 */
#ifndef PMOPT_FMU_BUILD_H
#define PMOPT_FMU_BUILD_H

#include <stddef.h>

#include "pmo_status.h"

#define FMU_PATH_MAX 1024

/* The compiler to run: $CC when set and not empty, else "cc"; a name
 * without '/' is looked up in PATH, a path must be an executable file.
 * '*path' receives the file run.  Not found: PMO_ERR_ARG "no C compiler:
 * ... (expected ...)". */
pmo_status fmu_find_compiler(char *path, size_t n, pmo_err *err);

/* A new directory of the user's own ("$TMPDIR/pmopt-fmu.XXXXXX", /tmp
 * without TMPDIR), mode 0700, into 'dir'. */
pmo_status fmu_stage_create(char *dir, size_t n, pmo_err *err);

/* Creates the directory DIR/REL (one level; its parent exists). */
pmo_status fmu_stage_mkdir(const char *dir, const char *rel, pmo_err *err);

/* Writes 'len' bytes to DIR/REL (a new file). */
pmo_status fmu_stage_write(const char *dir, const char *rel, const void *data, size_t len,
                           pmo_err *err);

/* Removes 'dir' and everything in it (files and directories three levels
 * deep at most, which is all a staging directory holds).  Accepts "". */
void fmu_stage_remove(const char *dir);

/* Runs argv[0] (a path) with the arguments argv[1..] (NULL-terminated) in
 * the directory 'cwd', its standard output and error into the file
 * 'log_path'; PMO_ERR_IO "COMPILER failed (exit N): FIRST LINE OF ITS
 * MESSAGES" unless it exits 0. */
pmo_status fmu_run(const char *cwd, char *const argv[], const char *log_path, pmo_err *err);

#endif /* PMOPT_FMU_BUILD_H */
