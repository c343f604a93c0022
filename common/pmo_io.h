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

/* Reads the whole file 'path' into a new buffer '*data' (NUL-terminated,
 * '*len' bytes without the NUL; the caller frees it).  At most 'max_bytes'.
 * 'what' names the expected content in messages ("an INI file").  Errors,
 * '*data' NULL: PMO_ERR_IO "PATH:0: cannot open: REASON (expected WHAT)" or
 * "PATH:0: read error ...", PMO_ERR_PARSE "PATH:0: file too large ...",
 * PMO_ERR_NOMEM. */
pmo_status pmo_read_file(const char *path, size_t max_bytes, const char *what, char **data,
                         size_t *len, pmo_err *err);

/* Creates directory 'path' (one level) if it does not exist. */
pmo_status pmo_mkdir(const char *path, pmo_err *err);

#endif /* PMO_IO_H */
