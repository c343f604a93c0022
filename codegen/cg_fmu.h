/*
 * cg_fmu.h -- the generated files of a controller FMU (FMI 2.0 or 3.0
 * co-simulation, Modelica Association): its modelDescription.xml, the FMI 3
 * sources/buildDescription.xml, and pmfmu_model.h, the header that binds
 * the FMU's wrapper (fmu/pmfmu_ctrl.c) to the parameter header of
 * codegen.h.  The variables come from fmu/pmfmu_vars.h, the same list the
 * wrapper answers by, and from pm_meta.h's field table:
 *
 *   inputs   i_board_A [A], soc_bat, soc_sc [1]          (discrete)
 *   outputs  i_fc_A, i_bat_A, i_sc_A [A], mode, status, bat_saturated
 *   locals   exact.i_fc_A, exact.i_bat_A, exact.i_sc_A   (C99 "%a" strings)
 *   parameters  the PM_N_VEC LUT values and SoC boundaries (tunable), the
 *            deadband and hystereses (fixed), each with its unit, the
 *            validator's limits as min / max (cg_a2l_limits: a strict
 *            bound such as a rate limit > 0 is written as the closed 0; the
 *            cross-field rules are in the description); ts_s a constant
 *   (FMI 3 also declares 'time', the independent variable)
 *
 * The co-simulation has a fixed step, the set's ts_s
 * (canHandleVariableCommunicationStepSize false; FMI 3 fixedInternalStepSize),
 * the default experiment's stepSize.  The model description's
 * 'description' carries the parameter set's provenance (file, its FNV-1a
 * 64 hash, the [provenance] text: run, row, config hash); 'generationTool'
 * starts with "pmopt" (pmopt recognises its own FMUs by it).  No time
 * stamps: the same inputs give the same bytes.  Strings are escaped for
 * XML attributes (& < > " and control characters).
 *
 * Reentrant; nothing printed.
 */
#ifndef CG_FMU_H
#define CG_FMU_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#include "pm.h"
#include "pm_multi.h"
#include "pmo_status.h"

/* Longest model identifier: it is also the codegen symbol (CG_SYMBOL_MAX). */
#define CG_FMU_ID_MAX 48
#define CG_FMU_TOKEN_LEN 39 /* "{8-4-4-4-12}" */

/* The model inside: the controller alone, or the closed loop (vehicle,
 * controller, fast plant: the variables of PMFMU_LOOP_VARS and the initial
 * SoCs as fixed parameters). */
typedef enum cg_fmu_kind { CG_FMU_CTRL = 0, CG_FMU_LOOP = 1 } cg_fmu_kind;

typedef struct cg_fmu_options {
    cg_fmu_kind kind;
    const char *model_identifier; /* C identifier: the binary's name and the codegen symbol */
    unsigned fmi_version;         /* 2 or 3 */
    unsigned real_bits;           /* 64 (double build) or 32 (float build) */
    const char *generator;        /* "pmopt fmu VERSION" */
    const char *params_name;      /* the parameter file's name (no directory) */
    uint64_t params_hash;         /* FNV-1a 64 of its bytes */
    const char *provenance;       /* its [provenance] source ("" if none) */
    double soc_bat_start;         /* start values of the SoC inputs (the set's [init]) */
    double soc_sc_start;
    double stop_time_s;           /* default experiment's stop time; <= 0: none */
    double step_s;                /* the communication step: the set's ts_s (binary64) */
    const char *config_name;      /* CG_FMU_LOOP: the configuration's name and hash */
    uint64_t config_hash;
    double grade_start;           /* CG_FMU_LOOP: the grade input's start (the config's) */
    size_t n_sets;                /* CG_FMU_CTRL: 0 or 1 one set; 2 .. PM_MULTI_MAX_SETS the
                                     multi-set controller with its recognizer (sets[]) */
    const pm_params *sets[PM_MULTI_MAX_SETS];
    uint64_t multi_checksum;      /* cg_multi_checksum of the multi-set parameters */
    const char *const *sources;   /* the files in sources/ that are compiled, in order */
    const bool *source_c11;       /* each one's language: C11 (true) or C99 */
    size_t n_sources;
    char token[CG_FMU_TOKEN_LEN + 1]; /* filled by cg_fmu_make_token */
} cg_fmu_options;

/* true when 's' can be a model identifier: cg_symbol_valid and at most
 * CG_FMU_ID_MAX characters. */
bool cg_fmu_identifier_valid(const char *s);

/* The instantiation token (FMI 2 'guid'), a GUID-shaped hex string derived
 * from what makes the FMU (the set's checksum in its build, the model
 * identifier, the FMI version, the generator): the same inputs give the
 * same token, a different set another one. */
void cg_fmu_make_token(cg_fmu_options *o, const pm_params *p);

/* modelDescription.xml for '*p' (validated: PMO_ERR_RANGE naming the
 * field).  PMO_ERR_ARG for a NULL pointer, a bad identifier or version,
 * PMO_ERR_IO when a write fails. */
pmo_status cg_fmu_write_model_description(FILE *fp, const pm_params *p, const cg_fmu_options *o,
                                          pmo_err *err);

/* sources/buildDescription.xml (FMI 3.0 section 2.5.1): one
 * BuildConfiguration with a SourceFileSet per language (the C99 sources,
 * and the closed loop's C11 ones), each with the preprocessor definitions
 * of the build (PM_FIRMWARE_ONLY, and PM_REAL_FLOAT for the float build). */
pmo_status cg_fmu_write_build_description(FILE *fp, const cg_fmu_options *o, pmo_err *err);

/* pmfmu_model.h: includes 'params_header' (the codegen.h header written
 * with symbol o->model_identifier and o->real_bits) and defines
 * PMFMU_MODEL_IDENTIFIER, PMFMU_TOKEN, PMFMU_PARAMS, the start SoCs, the
 * communication step PMFMU_STEP_S (o->step_s) and
 * PMFMU_FIELD_NAME_LIST (the field names, for the wrapper's messages). */
pmo_status cg_fmu_write_model_header(FILE *fp, const cg_fmu_options *o, const char *params_header,
                                     pmo_err *err);

/* One struct as bytes, for the closed loop's pmfmu_plant.h. */
typedef struct cg_fmu_image {
    const char *type;   /* its C type, e.g. "plant_params" */
    const char *name;   /* the array's name */
    const void *bytes;
    size_t size;        /* sizeof the type */
} cg_fmu_image;

/* pmfmu_plant.h: each image as 'static const unsigned char NAME[SIZE]',
 * with a static assertion of the type's size and an '#error' on another
 * platform than x86-64 Linux (the layout the bytes are in). */
pmo_status cg_fmu_write_plant_header(FILE *fp, const cg_fmu_image *images, size_t n,
                                     pmo_err *err);

#endif /* CG_FMU_H */
