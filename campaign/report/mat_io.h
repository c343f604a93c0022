/*
 * mat_io.h -- MAT files (MATLAB level 5, as written by libmatio) of the
 * tables and traces pmopt writes as CSV, for the engineer who reads them
 * in MATLAB, Octave or Python (scipy.io.loadmat): '--format mat' on the
 * commands that write them.
 *
 * A MAT file holds the values of one CSV as it was written -- each field
 * read back with strtod, so that the MAT and the CSV hold the same numbers
 * -- and:
 *   one variable per column, named like the column: a column vector of
 *       doubles (n x 1), or of strings (an n x 1 cell array of char) when
 *       a field of the column is not a number; a name "A.B" (a mode's row
 *       field, "drive_normal.i_fcin_A") is field B of a struct A; characters
 *       a MATLAB name cannot hold become '_';
 *   'columns'  the CSV's column names as given (a cell array, in order);
 *   'units'    each column's unit from its name's suffix (_s s, _mps m/s,
 *       _A A, _Aps A/s, _V V, _W W, _J J, _kJ kJ, _g g, _kg kg, _Ohm Ohm,
 *       _frac and soc... 1; "" for counts and flags), in the same order;
 *   'source'   "pmopt VERSION: FILE.csv".
 * Bad input (PMO_ERR_PARSE, "FILE:LINE: ... (expected ...)"): a row with
 * another number of fields than the header, an empty header, two columns
 * that give the same variable, a column named like 'columns', 'units' or
 * 'source'.  Written atomically (pmo_io.h); nothing printed.
 */
#ifndef PMOPT_MAT_IO_H
#define PMOPT_MAT_IO_H

#include <stddef.h>

#include "pmo_status.h"

/* The MAT file 'mat_path' of the CSV file 'csv_path'. */
pmo_status mat_write_from_csv(const char *csv_path, const char *mat_path, pmo_err *err);

/* DIR/NAME.mat of every DIR/NAME.csv of 'names' (file names with ".csv"). */
pmo_status mat_write_beside(const char *dir, const char *const *names, size_t n, pmo_err *err);

/* The unit of a column from its name's suffix ("" when none applies). */
const char *mat_unit_of(const char *column);

#endif /* PMOPT_MAT_IO_H */
