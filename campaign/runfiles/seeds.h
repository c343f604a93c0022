/*
 * seeds.h -- RUN/seeds.csv, the initial population's seeds of a campaign
 * (optimize.h): a header 'row' and the DESIGN_N_VEC design columns of
 * design.h's vector (named as front.csv names them), one row per seed,
 * every value %.17g (front_io.h's writer and reader), so that a resume
 * starts from the same seeds.  Nothing here prints.
 */
#ifndef PMOPT_SEEDS_H
#define PMOPT_SEEDS_H

#include <stddef.h>

#include "design.h"
#include "pmo_status.h"

/* Writes seeds[0 .. n - 1] to 'path' atomically.  PMO_ERR_NOMEM, or
 * front_io's write errors. */
pmo_status seeds_write(const char *path, const design *seeds, size_t n, pmo_err *err);

/* Reads 'path' back: '*out' gets n designs (allocated, the caller frees
 * them; NULL and 0 on error), each 'base' (its fixed settings) with the
 * file's design columns.  A missing file (a run of an older pmopt) gives no
 * seeds and PMO_OK.  A file without one of the design columns:
 * PMO_ERR_PARSE "PATH:1: no column 'NAME' (expected ...)"; a file that does
 * not parse: front_io's message as an input error. */
pmo_status seeds_read(const char *path, const design *base, design **out, size_t *n,
                      pmo_err *err);

#endif /* PMOPT_SEEDS_H */
