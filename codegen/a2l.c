/*
 * a2l.c -- the A2L writer of a2l.h (ASAM MCD-2 MC 1.71).  Every value of
 * the file comes from pm_meta.h (names, units, offsets), the validator's
 * rules (cg_a2l_limits) and the options; numbers are printed with "%.17g"
 * (limits) and as hexadecimal addresses.
 */
#include "a2l.h"

#include <float.h>
#include <inttypes.h>
#include <math.h>
#include <string.h>

#include "codegen.h"
#include "codegen_internal.h"
#include "pmo_io.h"

#define A2L_TEXT_MAX 512


/* 'in' as the content of an A2L string: the header's comment sanitiser
 * (ASCII, no control characters, no comment delimiters, no backslash),
 * then double quotes replaced by single ones, so no escape is needed. */
static void a2l_string(const char *in, char *out, size_t n)
{
    cg_sanitize_comment(in, out, n);
    for (char *p = out; *p != '\0'; ++p) {
        if (*p == '"') {
            *p = '\'';
        }
    }
}

/* ---- fields ---- */

/* The six row members (pm_core.h PM_COL_*), in row order. */
static const char *const column_what[PM_ROW_WIDTH] = {
    "fuel-cell bus current target I_FCin, >= 0",
    "battery share of I_diff (Powersplit, fig 19)",
    "upper battery bus current limit I_Bat,max, >= i_bat_min_A",
    "lower battery bus current limit I_Bat,min, <= i_bat_max_A",
    "fuel-cell slope limit Ratelimit_FC, > 0",
    "battery slope limit Ratelimit_Bat, > 0",
};

/* The ten mode-independent fields from PM_FIELD_B_MIN on. */
static const char *const global_what[PM_N_FIELDS - PM_N_MODES * PM_ROW_WIDTH] = {
    "battery SoC boundary B_min, < b_max",
    "battery SoC boundary B_max, > b_min",
    "supercap SoC boundary SC_min (driving, braking), <= sc_opt_low",
    "supercap SoC boundary SC_max (driving, braking), >= sc_opt_high",
    "supercap optimal window, lower bound (standstill, braking), < sc_opt_high",
    "supercap optimal window, upper bound (standstill, braking), > sc_opt_low",
    "sample time (the controller's period), > 0; fixed setting",
    "standstill deadband of I_board, >= 0; fixed setting",
    "direction hysteresis, 0 .. i_deadband_A; fixed setting",
    "SoC hysteresis width h, 2 h below every window; fixed setting",
};

void cg_field_describe(size_t i, char *buf, size_t n)
{
    const pm_field_desc *fd = pm_field(i);
    if (fd == NULL) {
        snprintf(buf, n, "%s", "");
    } else if (fd->mode != PM_MODE_NONE) {
        const pm_mode_info *mi = pm_mode_describe(fd->mode);
        snprintf(buf, n, "mode %d %s (%s): %s", (int)fd->mode, mi->name, mi->condition,
                 column_what[i % PM_ROW_WIDTH]);
    } else {
        snprintf(buf, n, "%s", global_what[i - PM_FIELD_B_MIN]);
    }
}

bool cg_a2l_limits(size_t i, unsigned real_bits, double *lower, double *upper)
{
    if (i >= PM_N_FIELDS) {
        return false;
    }
    const double big = real_bits == 32u ? (double)FLT_MAX : DBL_MAX;
    double lo = -big, hi = big;
    if (i < (size_t)PM_N_MODES * PM_ROW_WIDTH) {
        switch (i % PM_ROW_WIDTH) {
        case PM_COL_I_FCIN:        /* i_fcin_A >= 0 */
        case PM_COL_RATELIMIT_FC:  /* > 0 */
        case PM_COL_RATELIMIT_BAT: /* > 0 */
            lo = 0.0;
            break;
        default: /* powersplit, the battery limits: any finite value */
            break;
        }
    } else if (i <= PM_FIELD_SC_OPT_HIGH) {
        lo = 0.0; /* SoC boundaries in [0, 1] */
        hi = 1.0;
    } else if (i == PM_FIELD_HYST_SOC) {
        lo = 0.0; /* 2 h < B_max - B_min <= 1 */
        hi = 0.5;
    } else {
        lo = 0.0; /* ts_s > 0, i_deadband_A >= 0, i_hyst_A >= 0 */
    }
    *lower = lo;
    *upper = hi;
    return true;
}

static const char *unit_tag(const char *unit)
{
    if (strcmp(unit, "A") == 0) {
        return "A";
    }
    if (strcmp(unit, "A/s") == 0) {
        return "Aps";
    }
    if (strcmp(unit, "s") == 0) {
        return "s";
    }
    if (strcmp(unit, "soc") == 0) {
        return "soc";
    }
    return "1";
}

/* ---- the image ---- */

static double field_value(const pm_params *p, size_t i)
{
    double v;
    memcpy(&v, (const char *)p + pm_field(i)->offset, sizeof v);
    return v;
}

pmo_status cg_a2l_match_image(const pm_params *p, const cg_elf_object *obj, const char *elf_name,
                              const char *symbol, unsigned *real_bits, pmo_err *err)
{
    if (p == NULL || obj == NULL || real_bits == NULL) {
        return pmo_fail(err, PMO_ERR_ARG, "cg_a2l_match_image: NULL argument");
    }
    const char *name = elf_name != NULL ? elf_name : "(image)";
    const uint32_t size64 = (uint32_t)(PM_N_FIELDS * 8u), size32 = (uint32_t)(PM_N_FIELDS * 4u);
    unsigned bits;
    if (obj->size == size64) {
        bits = 64u;
    } else if (obj->size == size32) {
        bits = 32u;
    } else {
        return pmo_fail(err, PMO_ERR_PARSE,
                        "%s:0: '%s' has %" PRIu32 " bytes (expected %" PRIu32
                        " for the double build or %" PRIu32 " for the float build of pm_params)",
                        name, symbol, obj->size, size64, size32);
    }
    if (*real_bits != 0u && *real_bits != bits) {
        return pmo_fail(err, PMO_ERR_PARSE,
                        "%s:0: '%s' is the %s build's pm_params (expected the %s build, as "
                        "--real asks)",
                        name, symbol, bits == 64u ? "double" : "float",
                        *real_bits == 64u ? "double" : "float");
    }
    for (size_t i = 0; i < PM_N_FIELDS; ++i) {
        const pm_field_desc *fd = pm_field(i);
        const size_t at = fd->offset / 8u * (bits / 8u);
        const double want = field_value(p, i);
        bool same;
        double got;
        if (bits == 64u) {
            uint64_t u = 0, w;
            for (unsigned k = 0; k < 8u; ++k) {
                u |= (uint64_t)obj->bytes[at + k] << (8u * k);
            }
            memcpy(&got, &u, sizeof got);
            memcpy(&w, &want, sizeof w);
            same = u == w;
        } else {
            uint32_t u = 0, w;
            for (unsigned k = 0; k < 4u; ++k) {
                u |= (uint32_t)obj->bytes[at + k] << (8u * k);
            }
            float f, fw = (float)want;
            memcpy(&f, &u, sizeof f);
            memcpy(&w, &fw, sizeof w);
            got = (double)f;
            same = u == w;
        }
        if (!same) {
            return pmo_fail(err, PMO_ERR_PARSE,
                            "%s:0: the data of '%s' differ from the parameter file at %s: the "
                            "image holds %.17g, the file %.17g (expected an image built from "
                            "this parameter set's header)",
                            name, symbol, fd->name, got, want);
        }
    }
    *real_bits = bits;
    return PMO_OK;
}

/* ---- the file ---- */

static void emit_compu(cg_out *o, const char *sym, const char *tag, const char *what,
                       const char *unit)
{
    cg_emit(o,
         "    /begin COMPU_METHOD CM_%s_%s \"%s\"\n"
         "      IDENTICAL \"%%12.6\" \"%s\"\n"
         "    /end COMPU_METHOD\n",
         sym, tag, what, unit);
}

static void emit_value(cg_out *o, const cg_a2l_options *opt, size_t i, const char *rl)
{
    const pm_field_desc *fd = pm_field(i);
    double lo = 0.0, hi = 0.0;
    (void)cg_a2l_limits(i, opt->real_bits, &lo, &hi);
    const uint32_t addr = opt->address + (uint32_t)(fd->offset / 8u * (opt->real_bits / 8u));
    char what[A2L_TEXT_MAX], raw[A2L_TEXT_MAX];
    cg_field_describe(i, raw, sizeof raw);
    a2l_string(raw, what, sizeof what);
    const char *unit = strcmp(fd->unit, "soc") == 0 ? "1" : fd->unit;
    cg_emit(o,
         "    /begin CHARACTERISTIC %s.%s \"%s\"\n"
         "      VALUE 0x%08" PRIX32 " %s 0 CM_%s_%s %.17g %.17g\n"
         "      PHYS_UNIT \"%s\"\n"
         "    /end CHARACTERISTIC\n",
         opt->symbol, fd->name, what, addr, rl, opt->symbol, unit_tag(fd->unit), lo, hi, unit);
}

static void emit_ref_list(cg_out *o, const char *sym, const size_t *idx, size_t n)
{
    cg_emit(o, "      /begin REF_CHARACTERISTIC\n");
    for (size_t k = 0; k < n; ++k) {
        cg_emit(o, "        %s.%s\n", sym, pm_field(idx[k])->name);
    }
    cg_emit(o, "      /end REF_CHARACTERISTIC\n");
}

static void emit_a2l(cg_out *o, const cg_a2l_options *opt)
{
    const char *S = opt->symbol;
    const bool f32 = opt->real_bits == 32u;
    const char *dtype = f32 ? "FLOAT32_IEEE" : "FLOAT64_IEEE";
    char rl[CG_SYMBOL_MAX + 32];
    snprintf(rl, sizeof rl, "RL_%s_%s", S, f32 ? "FLOAT32" : "FLOAT64");
    char gen[A2L_TEXT_MAX], pname[A2L_TEXT_MAX], ename[A2L_TEXT_MAX];
    a2l_string(opt->generator != NULL ? opt->generator : "pmopt codegen", gen, sizeof gen);
    a2l_string(opt->params_name != NULL ? opt->params_name : "(none)", pname, sizeof pname);
    a2l_string(opt->elf_name != NULL ? opt->elf_name : "(none)", ename, sizeof ename);
    const unsigned size = (unsigned)(PM_N_FIELDS * (opt->real_bits / 8u));
    const double big = f32 ? (double)FLT_MAX : DBL_MAX;

    cg_emit(o, "/* ASAM MCD-2 MC (ASAP2 1.71) description of %s_params, the controller\n"
            " * parameter set of controller/pm_core.h (struct pm_params, %s build).\n"
            " *   image:          %s, %s_params at 0x%08" PRIX32 "\n"
            " *   parameter file: %s\n"
            " *   generator:      %s\n"
            " * Do not edit: regenerate it with 'pmopt codegen --a2l FILE --elf IMAGE'\n"
            " * after each build of the image. */\n",
         S, f32 ? "float" : "double", ename, S, opt->address, pname, gen);
    cg_emit(o, "ASAP2_VERSION 1 71\n");
    cg_emit(o, "/begin PROJECT pmopt \"power-management controller parameters (pmopt)\"\n");
    cg_emit(o,
         "  /begin HEADER \"%s_params from %s\"\n"
         "    VERSION \"controller interface %d.%d.%d, pm_params layout %d\"\n"
         "    PROJECT_NO pmopt\n"
         "  /end HEADER\n",
         S, pname, PM_VERSION_MAJOR, PM_VERSION_MINOR, PM_VERSION_PATCH,
         PM_PARAMS_LAYOUT_VERSION);
    cg_emit(o, "  /begin MODULE %s \"online power management of Moulik and Soeffker 2016, "
            "section 6.1: %d modes, LUT rows, boundaries, settings\"\n",
         S, PM_N_MODES);
    cg_emit(o,
         "    /begin MOD_PAR \"%s\"\n"
         "      VERSION \"pm_params layout %d, %s\"\n"
         "      CPU_TYPE \"ARM Cortex-M4F\"\n"
         "      /begin MEMORY_SEGMENT %s_params \"struct pm_params, %u bytes, constant data of the "
         "image\"\n"
         "        DATA FLASH INTERN 0x%08" PRIX32 " 0x%X -1 -1 -1 -1 -1\n"
         "      /end MEMORY_SEGMENT\n"
         "    /end MOD_PAR\n",
         ename, PM_PARAMS_LAYOUT_VERSION, f32 ? "float build (binary32)" : "double build (binary64)",
         S, size, opt->address, size);
    cg_emit(o, "    /begin MOD_COMMON \"little-endian, IEEE 754 floating point, ARM AAPCS alignment\"\n"
            "      BYTE_ORDER MSB_LAST\n"
            "      ALIGNMENT_BYTE 1\n"
            "      ALIGNMENT_WORD 2\n"
            "      ALIGNMENT_LONG 4\n"
            "      ALIGNMENT_FLOAT32_IEEE 4\n"
            "      ALIGNMENT_FLOAT64_IEEE 8\n"
            "      DEPOSIT ABSOLUTE\n"
            "    /end MOD_COMMON\n");
    cg_emit(o,
         "    /begin RECORD_LAYOUT %s\n"
         "      FNC_VALUES 1 %s ROW_DIR DIRECT\n"
         "    /end RECORD_LAYOUT\n",
         rl, dtype);
    emit_compu(o, S, "A", "current, bus side", "A");
    emit_compu(o, S, "Aps", "current slope", "A/s");
    emit_compu(o, S, "1", "dimensionless", "1");
    emit_compu(o, S, "soc", "state of charge, fraction", "1");
    emit_compu(o, S, "s", "time", "s");
    cg_emit(o,
         "    /begin COMPU_METHOD CM_%s_mode \"mode number of the mode table (fig 16)\"\n"
         "      TAB_VERB \"%%2.0\" \"\"\n"
         "      COMPU_TAB_REF CV_%s_mode\n"
         "    /end COMPU_METHOD\n",
         S, S);
    cg_emit(o, "    /begin COMPU_VTAB CV_%s_mode \"mode names\"\n      TAB_VERB %d\n", S, PM_N_MODES);
    for (int m = 1; m <= PM_N_MODES; ++m) {
        cg_emit(o, "      %d \"%s\"\n", m, pm_mode_describe((pm_mode)m)->name);
    }
    cg_emit(o, "    /end COMPU_VTAB\n");
    cg_emit(o,
         "    /begin COMPU_METHOD CM_%s_column \"column of a LUT row (fig 17)\"\n"
         "      TAB_VERB \"%%1.0\" \"\"\n"
         "      COMPU_TAB_REF CV_%s_column\n"
         "    /end COMPU_METHOD\n",
         S, S);
    cg_emit(o, "    /begin COMPU_VTAB CV_%s_column \"row members\"\n      TAB_VERB %d\n", S,
         PM_ROW_WIDTH);
    for (size_t j = 0; j < PM_ROW_WIDTH; ++j) {
        cg_emit(o, "      %zu \"%s\"\n", j, pm_field(j)->key);
    }
    cg_emit(o, "    /end COMPU_VTAB\n");

    for (size_t i = 0; i < PM_N_FIELDS; ++i) {
        emit_value(o, opt, i, rl);
    }
    cg_emit(o,
         "    /begin CHARACTERISTIC %s.lut \"the LUT block (fig 17): %d mode rows of %d columns, "
         "rows one after the other; read-only overview, calibrate the VALUEs\"\n"
         "      MAP 0x%08" PRIX32 " %s 0 NO_COMPU_METHOD %.17g %.17g\n"
         "      READ_ONLY\n"
         "      /begin AXIS_DESCR\n"
         "        FIX_AXIS NO_INPUT_QUANTITY CM_%s_column %d 0 %d\n"
         "        FIX_AXIS_PAR_DIST 0 1 %d\n"
         "      /end AXIS_DESCR\n"
         "      /begin AXIS_DESCR\n"
         "        FIX_AXIS NO_INPUT_QUANTITY CM_%s_mode %d 1 %d\n"
         "        FIX_AXIS_PAR_DIST 1 1 %d\n"
         "      /end AXIS_DESCR\n"
         "    /end CHARACTERISTIC\n",
         S, PM_N_MODES, PM_ROW_WIDTH, opt->address, rl, -big, big, S, PM_ROW_WIDTH,
         PM_ROW_WIDTH - 1, PM_ROW_WIDTH, S, PM_N_MODES, PM_N_MODES, PM_N_MODES);

    /* groups */
    cg_emit(o,
         "    /begin GROUP %s.all \"all parameters of %s_params\"\n"
         "      ROOT\n"
         "      /begin SUB_GROUP\n"
         "        %s.rows %s.columns %s.bounds %s.settings\n"
         "      /end SUB_GROUP\n"
         "      /begin REF_CHARACTERISTIC\n"
         "        %s.lut\n"
         "      /end REF_CHARACTERISTIC\n"
         "    /end GROUP\n",
         S, S, S, S, S, S, S);
    cg_emit(o, "    /begin GROUP %s.rows \"the LUT rows, one group per mode\"\n"
            "      /begin SUB_GROUP\n",
         S);
    for (int m = 1; m <= PM_N_MODES; ++m) {
        cg_emit(o, "        %s.row.%s\n", S, pm_mode_describe((pm_mode)m)->name);
    }
    cg_emit(o, "      /end SUB_GROUP\n    /end GROUP\n");
    size_t idx[PM_N_MODES];
    for (int m = 1; m <= PM_N_MODES; ++m) {
        const pm_mode_info *mi = pm_mode_describe((pm_mode)m);
        char what[A2L_TEXT_MAX], raw[A2L_TEXT_MAX];
        snprintf(raw, sizeof raw, "mode %d %s (%s): %s", m, mi->name, mi->condition, mi->intent);
        a2l_string(raw, what, sizeof what);
        cg_emit(o, "    /begin GROUP %s.row.%s \"%s\"\n", S, mi->name, what);
        for (size_t j = 0; j < PM_ROW_WIDTH; ++j) {
            idx[j] = (size_t)(m - 1) * PM_ROW_WIDTH + j;
        }
        emit_ref_list(o, S, idx, PM_ROW_WIDTH);
        cg_emit(o, "    /end GROUP\n");
    }
    cg_emit(o, "    /begin GROUP %s.columns \"the LUT columns, each over the %d modes\"\n"
            "      /begin SUB_GROUP\n",
         S, PM_N_MODES);
    for (size_t j = 0; j < PM_ROW_WIDTH; ++j) {
        cg_emit(o, "        %s.column.%s\n", S, pm_field(j)->key);
    }
    cg_emit(o, "      /end SUB_GROUP\n    /end GROUP\n");
    for (size_t j = 0; j < PM_ROW_WIDTH; ++j) {
        char what[A2L_TEXT_MAX], raw[A2L_TEXT_MAX];
        snprintf(raw, sizeof raw, "%s over the modes 1 .. %d, in mode order: %s", pm_field(j)->key,
                 PM_N_MODES, column_what[j]);
        a2l_string(raw, what, sizeof what);
        cg_emit(o, "    /begin GROUP %s.column.%s \"%s\"\n", S, pm_field(j)->key, what);
        for (size_t m = 0; m < PM_N_MODES; ++m) {
            idx[m] = m * PM_ROW_WIDTH + j;
        }
        emit_ref_list(o, S, idx, PM_N_MODES);
        cg_emit(o, "    /end GROUP\n");
    }
    size_t g[PM_N_GLOBAL];
    for (size_t k = 0; k < PM_N_GLOBAL; ++k) {
        g[k] = PM_FIELD_B_MIN + k;
    }
    cg_emit(o, "    /begin GROUP %s.bounds \"mode-independent SoC boundaries (decision variables)\"\n",
         S);
    emit_ref_list(o, S, g, PM_N_GLOBAL);
    cg_emit(o, "    /end GROUP\n");
    for (size_t k = 0; k < PM_N_SETTINGS; ++k) {
        g[k] = PM_FIELD_TS + k;
    }
    cg_emit(o, "    /begin GROUP %s.settings \"fixed settings (not decision variables)\"\n", S);
    emit_ref_list(o, S, g, PM_N_SETTINGS);
    cg_emit(o, "    /end GROUP\n");
    cg_emit(o, "  /end MODULE\n/end PROJECT\n");
}

static pmo_status check(const pm_params *p, const cg_a2l_options *o, pmo_err *err)
{
    if (p == NULL || o == NULL) {
        return pmo_fail(err, PMO_ERR_ARG, "cg_write_a2l: NULL argument");
    }
    if (!cg_symbol_valid(o->symbol)) {
        return pmo_fail(err, PMO_ERR_ARG, "cg_write_a2l: symbol '%s' is not a usable prefix",
                        o->symbol != NULL ? o->symbol : "(null)");
    }
    if (o->real_bits != 32u && o->real_bits != 64u) {
        return pmo_fail(err, PMO_ERR_ARG, "cg_write_a2l: real_bits %u (expected 32 or 64)",
                        o->real_bits);
    }
    size_t bad = PM_N_FIELDS;
    pm_status ps = pm_params_validate(p, &bad);
    if (ps != PM_OK) {
        const pm_field_desc *fd = pm_field(bad);
        return pmo_fail(err, PMO_ERR_RANGE, "cg_write_a2l: %s: %s", fd != NULL ? fd->name : "?",
                        pm_status_str(ps));
    }
    const uint64_t end = (uint64_t)o->address + PM_N_FIELDS * (o->real_bits / 8u);
    if (end > UINT64_C(0x100000000)) {
        return pmo_fail(err, PMO_ERR_ARG,
                        "cg_write_a2l: address 0x%08" PRIX32 " leaves no room for the set", o->address);
    }
    return PMO_OK;
}

pmo_status cg_write_a2l(FILE *fp, const pm_params *p, const cg_a2l_options *o, pmo_err *err)
{
    if (fp == NULL) {
        return pmo_fail(err, PMO_ERR_ARG, "cg_write_a2l: NULL stream");
    }
    pmo_status st = check(p, o, err);
    if (st != PMO_OK) {
        return st;
    }
    cg_out out = {fp, false};
    emit_a2l(&out, o);
    if (out.failed || ferror(fp)) {
        return pmo_fail(err, PMO_ERR_IO, "cg_write_a2l: write failed");
    }
    return PMO_OK;
}

typedef struct a2l_job {
    const pm_params *p;
    const cg_a2l_options *o;
} a2l_job;

static pmo_status emit_a2l_job(FILE *fp, const void *ctx, pmo_err *err)
{
    const a2l_job *j = ctx;
    return cg_write_a2l(fp, j->p, j->o, err);
}

pmo_status cg_write_a2l_file(const char *path, const pm_params *p, const cg_a2l_options *o,
                             pmo_err *err)
{
    pmo_status st = check(p, o, err);
    if (st != PMO_OK) {
        return st;
    }
    a2l_job j = {p, o};
    return pmo_write_file(path, emit_a2l_job, &j, err);
}
