/*
 * rundir.h -- the run directory RUN of a campaign: the names of its files,
 * the lock that keeps one pmopt at a time on it, and the clean-up of the
 * temporaries a killed run leaves behind.
 *
 *   RUN/manifest.ini     what was run and how it ended (manifest.h)
 *   RUN/config.ini       a byte copy of the configuration
 *   RUN/checkpoint       NSGA-II state after the last generation
 *   RUN/front.csv        the feasible non-dominated rows (front_io.h)
 *   RUN/convergence.csv  one row per generation (convergence.h)
 *   RUN/report.md        what was run, the chosen rows, findings
 *   RUN/front.*, RUN/convergence.*   plots: .gp scripts, .png, .svg, .log
 *   RUN/lock             held (fcntl) while a pmopt works on RUN
 * Every file but the lock is written to "NAME.tmp.PID" and renamed
 * (common/pmo_io.h), so that a reader never sees a half-written file.
 *
 * Nothing here prints; reentrant.
 */
#ifndef PMOPT_RUNDIR_H
#define PMOPT_RUNDIR_H

#include <stdbool.h>
#include <stddef.h>

#include "pmo_status.h"

#define RUNDIR_PATH_LEN 1200

/* "DIR/NAME" into 'buf' of 'n' bytes; false when it does not fit. */
bool rundir_path(char *buf, size_t n, const char *dir, const char *name);

/* true when RUN holds a run (manifest.ini, checkpoint or front.csv). */
bool rundir_holds_run(const char *dir);

/* A new run may go into 'dir' when it does not exist or is an empty
 * directory: PMO_ERR_ARG "DIR:0: ..." otherwise (a file, or a directory that
 * holds anything, e.g. '/'). */
pmo_status rundir_check_new(const char *dir, pmo_err *err);

/* Locks RUN/lock (creating it) for the lifetime of the process or until
 * rundir_unlock; the kernel releases the lock when the process ends, SIGKILL
 * included.  PMO_ERR_ARG "RUN/lock:0: the run is in use by pmopt process N
 * (...)" when another process holds it; PMO_ERR_IO when the lock file cannot
 * be opened.  '*fd_out' keeps the lock. */
pmo_status rundir_lock(const char *dir, int *fd_out, pmo_err *err);
void rundir_unlock(int fd);

/* Removes the temporaries "NAME.tmp.PID" that a killed run left in RUN, for
 * the NAMEs above only (no other file is ever deleted).  Returns how many
 * were removed. */
size_t rundir_remove_temporaries(const char *dir);

/* Copies the file 'from' to 'to' atomically.  PMO_ERR_PARSE when 'from'
 * cannot be read (an input), PMO_ERR_IO when 'to' cannot be written. */
pmo_status rundir_copy_file(const char *from, const char *to, pmo_err *err);

#endif /* PMOPT_RUNDIR_H */
