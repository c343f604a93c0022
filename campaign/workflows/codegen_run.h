/*
 * codegen_run.h -- 'pmopt codegen' as a library: a controller parameter
 * file (params_io.h) into the C99 header of controller/pm.h (codegen.h:
 * layout, checksum, provenance) and/or an A2L description at the address
 * the set has in a firmware image (a2l.h, elf.h).  The provenance records
 * the file's name without its directory (so the bytes do not depend on
 * where it is built), the FNV-1a 64 hash of its bytes and its [provenance]
 * source.  A multi-set file (multiset.h, from 'pmopt patterns') becomes
 * one header of its N sets and the recognizer (cg_multi.h); it needs
 * out_path and takes no A2L.  Everything is read and checked before the
 * first write.
 *
 * Errors: PMO_ERR_PARSE / PMO_ERR_ARG for bad input (the parameter file, a
 * symbol that cannot be derived, an image that is not a 32-bit
 * little-endian ARM ELF, lacks the symbol or holds other values), nothing
 * written; PMO_ERR_NOMEM, PMO_ERR_IO (a write failed).  Nothing printed.
 */
#ifndef PMOPT_CODEGEN_RUN_H
#define PMOPT_CODEGEN_RUN_H

#include "pmo_status.h"

typedef struct codegen_request {
    const char *params_path;  /* the parameter file */
    const char *out_path;     /* NAME.h, or NULL */
    const char *a2l_path;     /* FILE.a2l, or NULL (then elf_path is NULL too) */
    const char *elf_path;     /* FIRMWARE.elf with a2l_path */
    const char *symbol;       /* C prefix, or NULL: derived from out_path (else a2l_path) */
    unsigned real_bits;       /* 64 or 32; 0: double for the header, the image's for the A2L */
} codegen_request;

pmo_status campaign_codegen(const codegen_request *rq, pmo_err *err);

#endif /* PMOPT_CODEGEN_RUN_H */
