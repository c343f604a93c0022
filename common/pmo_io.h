/*
 * pmo_io.h -- crash-safe output files.  A writer opens "<path>.tmp.<pid>",
 * writes, then commits (fflush + fsync + fclose + rename onto 'path'), or
 * aborts (fclose + unlink).  A reader never sees a half-written 'path'.
 */
#ifndef PMO_IO_H
#define PMO_IO_H

#include <stdio.h>

#include "pmo_status.h"

typedef struct pmo_atomic_file {
    FILE *fp;             /* write here between open and commit/abort */
    char path[1024];      /* final name */
    char tmp_path[1100];  /* temporary name in the same directory */
} pmo_atomic_file;

/* Opens the temporary file for 'path'.  PMO_ERR_IO with "PATH: reason". */
pmo_status pmo_atomic_open(pmo_atomic_file *f, const char *path, pmo_err *err);

/* Flushes, syncs and renames onto the final path; on any failure removes the
 * temporary file and returns PMO_ERR_IO.  'f->fp' is closed either way. */
pmo_status pmo_atomic_commit(pmo_atomic_file *f, pmo_err *err);

/* Closes and removes the temporary file; the final path is untouched. */
void pmo_atomic_abort(pmo_atomic_file *f);

/* Creates directory 'path' (one level) if it does not exist. */
pmo_status pmo_mkdir(const char *path, pmo_err *err);

#endif /* PMO_IO_H */
