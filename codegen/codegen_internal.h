/*
 * codegen_internal.h -- what the writers of codegen/ share (codegen.c
 * defines it): formatted output into one FILE with one sticky error flag,
 * so that a writer checks once, at the end, whether every byte went out;
 * and the provenance comment wrapped at blanks.  Not for use outside
 * codegen/.
 */
#ifndef PMOPT_CODEGEN_INTERNAL_H
#define PMOPT_CODEGEN_INTERNAL_H

#include <stdbool.h>
#include <stddef.h>
#include <stdio.h>

typedef struct cg_out {
    FILE *fp;
    bool failed; /* set by the first failed write; later writes are skipped */
} cg_out;

#if defined(__GNUC__)
__attribute__((format(printf, 2, 3)))
#endif
void cg_emit(cg_out *o, const char *fmt, ...);

/* " *   LABEL TEXT" wrapped at blanks to lines of at most 64 characters of
 * text, the continuation lines indented under the text; 'raw' is
 * sanitised (cg_sanitize_comment), "(none)" when it is empty. */
void cg_emit_wrapped(cg_out *o, const char *label, const char *raw);

/* What field 'i' of pm_core.h's flat view is (the A2L's long identifier,
 * the FMU's variable description): "mode M NAME (CONDITION): MEMBER" for a
 * row field, the boundary's or setting's meaning otherwise; "" for a bad
 * index.  Defined in a2l.c. */
void cg_field_describe(size_t i, char *buf, size_t n);

#endif /* PMOPT_CODEGEN_INTERNAL_H */
