/*
 * fmu_zip.h -- the FMU archive (a zip file, FMI 2.0 section 2.3 / FMI 3.0
 * section 2.5) through libzip: written in memory, then onto the out name
 * through the project's atomic writer (pmo_io.h: temporary file, fsync,
 * rename), and the check that an existing out name is an FMU that pmopt
 * wrote.  Internal to campaign/workflows/.
 */
#ifndef PMOPT_FMU_ZIP_H
#define PMOPT_FMU_ZIP_H

#include <stdbool.h>
#include <stddef.h>

#include "pmo_status.h"

/* PMO_OK when 'path' does not exist, or is a regular file that is a zip
 * archive whose modelDescription.xml has generationTool="pmopt...";
 * otherwise PMO_ERR_ARG "PATH:0: exists and is not an FMU that pmopt
 * wrote (expected ...)". */
pmo_status fmu_zip_check_replaceable(const char *path, pmo_err *err);

/* Writes the archive 'out_path' of the files DIR/ENTRY for the 'n'
 * entries (relative paths with '/'), in that order, deflated, each dated
 * 2020-01-01 00:00 (MS-DOS time, no time zone) so that the bytes depend on
 * the contents only.  Nothing is left under 'out_path' or a temporary name
 * on an error. */
pmo_status fmu_zip_write(const char *out_path, const char *dir, const char *const *entries,
                         size_t n, pmo_err *err);

#endif /* PMOPT_FMU_ZIP_H */
