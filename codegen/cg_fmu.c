/*
 * cg_fmu.c -- the generated files of a controller FMU (cg_fmu.h): the
 * model description after FMI 2.0 section 2.2 / FMI 3.0 section 2.4, the
 * FMI 3 build description (section 2.5.1), the wrapper's model header.
 * Reals are printed with "%.17g" (start values round-trip; in the float
 * build a start is the binary32 value widened, which reads back to the
 * same binary32).
 */
#include "cg_fmu.h"

#include <math.h>
#include <string.h>

#include "a2l.h"
#include "codegen.h"
#include "codegen_internal.h"
#include "pmfmu_vars.h"
#include "pmo_util.h"

bool cg_fmu_identifier_valid(const char *s)
{
    return s != NULL && strlen(s) <= CG_FMU_ID_MAX && cg_symbol_valid(s);
}

/* FNV-1a 64 of 's' and its terminating NUL (a separator: "ab" + "c" is
 * not "a" + "bc"). */
static uint64_t fnv_text(uint64_t h, const char *s)
{
    return pmo_fnv1a64(h, s, strlen(s) + 1u);
}

void cg_fmu_make_token(cg_fmu_options *o, const pm_params *p)
{
    uint64_t a = o->n_sets > 1u ? o->multi_checksum : cg_checksum_real(p, o->real_bits);
    char v[64];
    snprintf(v, sizeof v, "fmi%u real%u kind%d config%016llx", o->fmi_version, o->real_bits,
             (int)o->kind, (unsigned long long)o->config_hash);
    a = fnv_text(a, v);
    a = fnv_text(a, o->model_identifier != NULL ? o->model_identifier : "");
    uint64_t b = fnv_text(PMO_FNV1A64_INIT, o->generator != NULL ? o->generator : "");
    b = fnv_text(b, v);
    b ^= a >> 7;
    snprintf(o->token, sizeof o->token, "{%08x-%04x-%04x-%04x-%012llx}",
             (unsigned)(a >> 32), (unsigned)((a >> 16) & 0xffffu), (unsigned)(a & 0xffffu),
             (unsigned)(b >> 48), (unsigned long long)(b & 0xffffffffffffull));
}

/* 's' as the content of an XML attribute value. */
static void xml_attr(cg_out *o, const char *s)
{
    for (const unsigned char *c = (const unsigned char *)(s != NULL ? s : ""); *c != '\0'; ++c) {
        switch (*c) {
        case '&': cg_emit(o, "&amp;"); break;
        case '<': cg_emit(o, "&lt;"); break;
        case '>': cg_emit(o, "&gt;"); break;
        case '"': cg_emit(o, "&quot;"); break;
        default:
            if (*c < 0x20u || *c == 0x7fu) {
                cg_emit(o, " ");
            } else if (*c >= 0x80u) {
                cg_emit(o, "?"); /* the file is declared UTF-8: keep it plain ASCII */
            } else {
                cg_emit(o, "%c", *c);
            }
            break;
        }
    }
}

/* The field's value as the build stores it (binary32 rounding in the float build). */
static double field_value(const pm_params *p, size_t i, unsigned real_bits)
{
    double v;
    memcpy(&v, (const char *)p + pm_field(i)->offset, sizeof v);
    return real_bits == 32u ? (double)(float)v : v;
}

static const char *field_unit(size_t i)
{
    const char *u = pm_field(i)->unit;
    return strcmp(u, "A") == 0 || strcmp(u, "A/s") == 0 || strcmp(u, "s") == 0 ? u : "";
}

static void emit_description(cg_out *o, const cg_fmu_options *opt)
{
    char hash[32];
    snprintf(hash, sizeof hash, "%016llx", (unsigned long long)opt->params_hash);
    if (opt->kind == CG_FMU_LOOP) {
        cg_emit(o, "  description=\"pmopt closed-loop FMU: backward vehicle, the rule-based online "
                   "power management of Moulik and Soeffker (Energies 2016) and the fast plant "
                   "of configuration ");
        xml_attr(o, opt->config_name);
        cg_emit(o, " (FNV-1a 64 %016llx); parameter set ", (unsigned long long)opt->config_hash);
    } else if (opt->n_sets > 1u) {
        cg_emit(o, "  description=\"pmopt multi-set controller FMU: %zu parameter sets of the "
                   "rule-based online power management of Moulik and Soeffker (Energies 2016) and "
                   "the drive-pattern recognizer that chooses among them (input v_mps), "
                   "controller/ built with the generated header; %s build; multi-set file ",
                opt->n_sets, opt->real_bits == 32u ? "binary32 (float)" : "binary64 (double)");
    } else {
        cg_emit(o, "  description=\"pmopt controller FMU: the rule-based online power management "
                   "of Moulik and Soeffker (Energies 2016), controller/ built with the generated "
                   "header; %s build; parameter set ",
                opt->real_bits == 32u ? "binary32 (float)" : "binary64 (double)");
    }
    xml_attr(o, opt->params_name);
    cg_emit(o, " (FNV-1a 64 %s), provenance: ", hash);
    xml_attr(o, opt->provenance != NULL && opt->provenance[0] != '\0' ? opt->provenance
                                                                        : "(none)");
    cg_emit(o, "\"\n");
}

/* ---- variables ---- */

typedef struct fmu_var {
    unsigned vr;
    const char *name;
    int type;
    int causality;
    const char *unit;
    const char *desc;
} fmu_var;

#define CG_AS_FMU_VAR(id, vr, name, type, caus, unit, desc) {vr, name, type, caus, unit, desc},
static const fmu_var ctrl_vars[] = {PMFMU_CTRL_VARS(CG_AS_FMU_VAR)};
static const fmu_var loop_vars[] = {PMFMU_LOOP_VARS(CG_AS_FMU_VAR)};
static const fmu_var multi_vars[] = {PMFMU_CTRL_VARS(CG_AS_FMU_VAR) PMFMU_MULTI_VARS(CG_AS_FMU_VAR)};

/* The fixed variables of the model kind. */
static const fmu_var *kind_vars(const cg_fmu_options *o, size_t *n)
{
    if (o->kind == CG_FMU_LOOP) {
        *n = sizeof loop_vars / sizeof loop_vars[0];
        return loop_vars;
    }
    if (o->n_sets > 1u) {
        *n = sizeof multi_vars / sizeof multi_vars[0];
        return multi_vars;
    }
    *n = sizeof ctrl_vars / sizeof ctrl_vars[0];
    return ctrl_vars;
}

static const char *causality_name(int c)
{
    return c == PMFMU_C_INPUT ? "input" : c == PMFMU_C_OUTPUT ? "output" : "local";
}

static const char *const type2[] = {"Real", "Integer", "Boolean", "String"};
static const char *const type3[] = {"Float64", "Int32", "Boolean", "String"};

/* The start value of an input or output (FMI: inputs need one; outputs
 * are declared initial="exact" with pm_init's state). */
static void emit_start(cg_out *o, const cg_fmu_options *opt, const fmu_var *v)
{
    if (v->type == PMFMU_T_STRING) {
        return;
    }
    double start = 0.0;
    if (opt->kind == CG_FMU_LOOP) {
        if (v->vr == PMFMU_VR_L_SOC_BAT) {
            start = opt->soc_bat_start;
        } else if (v->vr == PMFMU_VR_L_SOC_SC) {
            start = opt->soc_sc_start;
        } else if (v->vr == PMFMU_VR_L_GRADE) {
            start = opt->grade_start;
        }
    } else if (v->vr == PMFMU_VR_SOC_BAT) {
        start = opt->soc_bat_start;
    } else if (v->vr == PMFMU_VR_SOC_SC) {
        start = opt->soc_sc_start;
    }
    if (opt->real_bits == 32u && opt->kind == CG_FMU_CTRL) {
        start = (double)(float)start;
    }
    if (v->type == PMFMU_T_BOOL) {
        cg_emit(o, " start=\"false\"");
    } else if (v->type == PMFMU_T_INT) {
        cg_emit(o, " start=\"0\"");
    } else {
        cg_emit(o, " start=\"%.17g\"", start);
    }
}

/* Inputs are continuous-time signals that the controller samples at the
 * start of each step; outputs and locals change only in a step. */
static const char *variability_of(const fmu_var *v)
{
    return v->causality == PMFMU_C_INPUT && v->type == PMFMU_T_REAL ? "continuous" : "discrete";
}

static void emit_fixed_var(cg_out *o, const cg_fmu_options *opt, const fmu_var *v)
{
    const bool v3 = opt->fmi_version == 3u;
    const char *initial = v->causality == PMFMU_C_OUTPUT ? " initial=\"exact\"" : "";
    if (v3) {
        cg_emit(o, "    <%s name=\"%s\" valueReference=\"%u\" causality=\"%s\" "
                   "variability=\"%s\"%s",
                type3[v->type], v->name, v->vr, causality_name(v->causality), variability_of(v),
                initial);
        emit_start(o, opt, v);
        if (v->unit[0] != '\0' && strcmp(v->unit, "1") != 0) {
            cg_emit(o, " unit=\"%s\"", v->unit);
        }
        cg_emit(o, " description=\"");
        xml_attr(o, v->desc);
        cg_emit(o, "\"/>\n");
        return;
    }
    cg_emit(o, "    <ScalarVariable name=\"%s\" valueReference=\"%u\" description=\"", v->name,
            v->vr);
    xml_attr(o, v->desc);
    cg_emit(o, "\" causality=\"%s\" variability=\"%s\"%s>\n      <%s",
            causality_name(v->causality), variability_of(v), initial, type2[v->type]);
    emit_start(o, opt, v);
    if (v->unit[0] != '\0' && strcmp(v->unit, "1") != 0) {
        cg_emit(o, " unit=\"%s\"", v->unit);
    }
    cg_emit(o, "/>\n    </ScalarVariable>\n");
}

/* Field i of the set as a parameter (or, for ts_s, a constant). */
static void emit_param(cg_out *o, const cg_fmu_options *opt, const pm_params *p, size_t set,
                       size_t i)
{
    const pm_field_desc *fd = pm_field(i);
    char name[160];
    if (opt->n_sets > 1u) {
        snprintf(name, sizeof name, "set%zu.%s", set + 1u, fd->name);
    } else {
        snprintf(name, sizeof name, "%s", fd->name);
    }
    char desc[512];
    cg_field_describe(i, desc, sizeof desc);
    const bool is_ts = i == PM_FIELD_TS;
    const char *caus = is_ts ? "local" : "parameter";
    const char *var = is_ts ? "constant" : i < PM_N_VEC ? "tunable" : "fixed";
    const char *unit = field_unit(i);
    double lo = 0.0, hi = 0.0;
    (void)cg_a2l_limits(i, opt->real_bits, &lo, &hi);
    const double big = opt->real_bits == 32u ? 3.4028234663852886e38 : 1.7976931348623157e308;
    const unsigned vr = PMFMU_VR_SET(set) + (unsigned)i;
    if (opt->fmi_version == 3u) {
        cg_emit(o, "    <Float64 name=\"%s\" valueReference=\"%u\" causality=\"%s\" "
                   "variability=\"%s\" start=\"%.17g\"",
                name, vr, caus, var, field_value(p, i, opt->real_bits));
    } else {
        cg_emit(o, "    <ScalarVariable name=\"%s\" valueReference=\"%u\" causality=\"%s\" "
                   "variability=\"%s\" description=\"",
                name, vr, caus, var);
        xml_attr(o, desc);
        cg_emit(o, "\">\n      <Real start=\"%.17g\"", field_value(p, i, opt->real_bits));
    }
    if (unit[0] != '\0') {
        cg_emit(o, " unit=\"%s\"", unit);
    }
    if (!is_ts && lo > -big) {
        cg_emit(o, " min=\"%.17g\"", lo);
    }
    if (!is_ts && hi < big) {
        cg_emit(o, " max=\"%.17g\"", hi);
    }
    if (opt->fmi_version == 3u) {
        cg_emit(o, " description=\"");
        xml_attr(o, desc);
        cg_emit(o, "\"/>\n");
    } else {
        cg_emit(o, "/>\n    </ScalarVariable>\n");
    }
}

/* An initial SoC of the closed loop: a fixed parameter in [0, 1]. */
static void emit_soc0(cg_out *o, const cg_fmu_options *opt, unsigned vr, const char *name,
                      double start, const char *desc)
{
    if (opt->fmi_version == 3u) {
        cg_emit(o, "    <Float64 name=\"%s\" valueReference=\"%u\" causality=\"parameter\" "
                   "variability=\"fixed\" start=\"%.17g\" min=\"0\" max=\"1\" "
                   "description=\"%s\"/>\n",
                name, vr, start, desc);
        return;
    }
    cg_emit(o, "    <ScalarVariable name=\"%s\" valueReference=\"%u\" causality=\"parameter\" "
               "variability=\"fixed\" description=\"%s\">\n      <Real start=\"%.17g\" "
               "min=\"0\" max=\"1\"/>\n    </ScalarVariable>\n",
            name, vr, desc, start);
}

static void emit_units(cg_out *o)
{
    cg_emit(o, "  <UnitDefinitions>\n"
               "    <Unit name=\"A\"><BaseUnit A=\"1\"/></Unit>\n"
               "    <Unit name=\"A/s\"><BaseUnit s=\"-1\" A=\"1\"/></Unit>\n"
               "    <Unit name=\"m/s\"><BaseUnit m=\"1\" s=\"-1\"/></Unit>\n"
               "    <Unit name=\"s\"><BaseUnit s=\"1\"/></Unit>\n"
               "    <Unit name=\"kJ\"><BaseUnit kg=\"1\" m=\"2\" s=\"-2\" factor=\"1000\"/></Unit>\n"
               "    <Unit name=\"g\"><BaseUnit kg=\"1\" factor=\"0.001\"/></Unit>\n"
               "  </UnitDefinitions>\n");
}

static void emit_cosimulation(cg_out *o, const cg_fmu_options *opt, double ts_s)
{
    if (opt->fmi_version == 3u) {
        cg_emit(o, "  <CoSimulation modelIdentifier=\"%s\" "
                   "canHandleVariableCommunicationStepSize=\"false\" "
                   "fixedInternalStepSize=\"%.17g\" canBeInstantiatedOnlyOncePerProcess=\"false\" "
                   "canGetAndSetFMUState=\"true\" canSerializeFMUState=\"true\" "
                   "providesDirectionalDerivatives=\"false\" providesAdjointDerivatives=\"false\" "
                   "hasEventMode=\"false\" providesIntermediateUpdate=\"false\"/>\n",
                opt->model_identifier, ts_s);
        return;
    }
    cg_emit(o, "  <CoSimulation modelIdentifier=\"%s\" needsExecutionTool=\"false\" "
               "canHandleVariableCommunicationStepSize=\"false\" canInterpolateInputs=\"false\" "
               "maxOutputDerivativeOrder=\"0\" canRunAsynchronuously=\"false\" "
               "canBeInstantiatedOnlyOncePerProcess=\"false\" "
               "canNotUseMemoryManagementFunctions=\"true\" canGetAndSetFMUstate=\"true\" "
               "canSerializeFMUstate=\"true\" providesDirectionalDerivative=\"false\">\n"
               "    <SourceFiles>\n",
            opt->model_identifier);
    for (size_t k = 0; k < opt->n_sources; ++k) {
        cg_emit(o, "      <File name=\"%s\"/>\n", opt->sources[k]);
    }
    cg_emit(o, "    </SourceFiles>\n  </CoSimulation>\n");
}

static pmo_status check_options(const pm_params *p, const cg_fmu_options *o, pmo_err *err)
{
    if (p == NULL || o == NULL) {
        return pmo_fail(err, PMO_ERR_ARG, "cg_fmu: NULL argument");
    }
    if (!cg_fmu_identifier_valid(o->model_identifier)) {
        return pmo_fail(err, PMO_ERR_ARG, "model identifier '%s' is not a usable C identifier "
                                          "(expected a letter, then at most %d letters, digits "
                                          "or '_'; not 'pm')",
                        o->model_identifier != NULL ? o->model_identifier : "", CG_FMU_ID_MAX - 1);
    }
    if ((o->fmi_version != 2u && o->fmi_version != 3u) ||
        (o->real_bits != 32u && o->real_bits != 64u)) {
        return pmo_fail(err, PMO_ERR_ARG, "cg_fmu: FMI %u, %u-bit reals (expected FMI 2 or 3, "
                                          "32 or 64)",
                        o->fmi_version, o->real_bits);
    }
    size_t bad = 0;
    bool ok = o->real_bits == 32u ? cg_float_ok(p, &bad) : pm_params_validate(p, &bad) == PM_OK;
    if (!ok) {
        const pm_field_desc *fd = pm_field(bad);
        return pmo_fail(err, PMO_ERR_RANGE, "parameter %s is not valid%s (expected a set that "
                                            "pm_params_validate accepts)",
                        fd != NULL ? fd->name : "?",
                        o->real_bits == 32u ? " in binary32" : "");
    }
    return PMO_OK;
}

pmo_status cg_fmu_write_model_description(FILE *fp, const pm_params *p, const cg_fmu_options *opt,
                                          pmo_err *err)
{
    pmo_status st = check_options(p, opt, err);
    if (st != PMO_OK) {
        return st;
    }
    cg_out o = {fp, false};
    const bool v3 = opt->fmi_version == 3u;
    /* the communication step is the file's ts_s in both builds: the master's
     * clock is binary64 (the float build's controller multiplies its rate
     * limits by the binary32 rounding, its own business) */
    const double ts_s = p->ts_s;
    cg_emit(&o, "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<fmiModelDescription\n"
                "  fmiVersion=\"%s\"\n  modelName=\"%s\"\n  %s=\"%s\"\n",
            v3 ? "3.0" : "2.0", opt->model_identifier, v3 ? "instantiationToken" : "guid",
            opt->token);
    emit_description(&o, opt);
    cg_emit(&o, "  generationTool=\"");
    xml_attr(&o, opt->generator);
    cg_emit(&o, "\"\n  variableNamingConvention=\"structured\"%s>\n",
            v3 ? "" : "\n  numberOfEventIndicators=\"0\"");
    emit_cosimulation(&o, opt, ts_s);
    emit_units(&o);
    if (opt->stop_time_s > 0.0) {
        cg_emit(&o, "  <DefaultExperiment startTime=\"0\" stopTime=\"%.17g\" stepSize=\"%.17g\"/>\n",
                opt->stop_time_s, ts_s);
    } else {
        cg_emit(&o, "  <DefaultExperiment startTime=\"0\" stepSize=\"%.17g\"/>\n", ts_s);
    }
    cg_emit(&o, "  <ModelVariables>\n");
    if (v3) {
        cg_emit(&o, "    <Float64 name=\"time\" valueReference=\"%u\" causality=\"independent\" "
                    "variability=\"continuous\" unit=\"s\" description=\"simulation time\"/>\n",
                PMFMU_VR_TIME);
    }
    size_t n_vars = 0;
    const fmu_var *vars = kind_vars(opt, &n_vars);
    for (size_t k = 0; k < n_vars; ++k) {
        emit_fixed_var(&o, opt, &vars[k]);
    }
    const size_t n_sets = opt->n_sets > 1u ? opt->n_sets : 1u;
    for (size_t k = 0; k < n_sets; ++k) {
        const pm_params *pk = opt->n_sets > 1u ? opt->sets[k] : p;
        for (size_t i = 0; i < PM_N_FIELDS; ++i) {
            emit_param(&o, opt, pk, k, i);
        }
    }
    if (opt->kind == CG_FMU_LOOP) {
        emit_soc0(&o, opt, PMFMU_VR_L_SOC_BAT0, "soc_bat_init", opt->soc_bat_start,
                  "battery state of charge at the start, fraction");
        emit_soc0(&o, opt, PMFMU_VR_L_SOC_SC0, "soc_sc_init", opt->soc_sc_start,
                  "supercapacitor state of charge at the start, fraction");
    }
    cg_emit(&o, "  </ModelVariables>\n  <ModelStructure>\n%s", v3 ? "" : "    <Outputs>\n");
    /* outputs change only in a step: no direct feedthrough at a communication point */
    for (size_t k = 0; k < n_vars; ++k) {
        if (vars[k].causality != PMFMU_C_OUTPUT) {
            continue;
        }
        if (v3) {
            cg_emit(&o, "    <Output valueReference=\"%u\" dependencies=\"\"/>\n", vars[k].vr);
        } else {
            cg_emit(&o, "      <Unknown index=\"%zu\" dependencies=\"\"/>\n", k + 1u);
        }
    }
    cg_emit(&o, "%s  </ModelStructure>\n</fmiModelDescription>\n", v3 ? "" : "    </Outputs>\n");
    return o.failed ? pmo_fail(err, PMO_ERR_IO, "model description: write failed") : PMO_OK;
}

pmo_status cg_fmu_write_build_description(FILE *fp, const cg_fmu_options *opt, pmo_err *err)
{
    if (fp == NULL || opt == NULL || !cg_fmu_identifier_valid(opt->model_identifier)) {
        return pmo_fail(err, PMO_ERR_ARG, "build description: bad arguments");
    }
    cg_out o = {fp, false};
    cg_emit(&o, "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
                "<fmiBuildDescription fmiVersion=\"3.0\">\n"
                "  <BuildConfiguration modelIdentifier=\"%s\" description=\"%s, no "
                "-ffast-math\">\n",
                opt->model_identifier,
                opt->kind == CG_FMU_LOOP ? "the controller's firmware core (C99), the vehicle "
                                           "and fast plant (C11) and the FMI wrapper"
                                         : "the controller's firmware core and the FMI wrapper, "
                                           "C99");
    for (int c11 = 0; c11 <= 1; ++c11) {
        bool any = false;
        for (size_t k = 0; k < opt->n_sources; ++k) {
            bool is_c11 = opt->source_c11 != NULL && opt->source_c11[k];
            if (is_c11 != (c11 == 1)) {
                continue;
            }
            if (!any) {
                cg_emit(&o, "    <SourceFileSet language=\"%s\">\n", c11 ? "C11" : "C99");
                any = true;
            }
            cg_emit(&o, "      <SourceFile name=\"%s\"/>\n", opt->sources[k]);
        }
        if (!any) {
            continue;
        }
        cg_emit(&o, "      <PreprocessorDefinition name=\"PM_FIRMWARE_ONLY\"/>\n");
        if (opt->real_bits == 32u) {
            cg_emit(&o, "      <PreprocessorDefinition name=\"PM_REAL_FLOAT\"/>\n");
        }
        cg_emit(&o, "      <IncludeDirectory name=\".\"/>\n    </SourceFileSet>\n");
    }
    cg_emit(&o, "  </BuildConfiguration>\n</fmiBuildDescription>\n");
    return o.failed ? pmo_fail(err, PMO_ERR_IO, "build description: write failed") : PMO_OK;
}

pmo_status cg_fmu_write_model_header(FILE *fp, const cg_fmu_options *opt, const char *params_header,
                                     pmo_err *err)
{
    if (fp == NULL || opt == NULL || params_header == NULL ||
        !cg_fmu_identifier_valid(opt->model_identifier)) {
        return pmo_fail(err, PMO_ERR_ARG, "model header: bad arguments");
    }
    cg_out o = {fp, false};
    const char *id = opt->model_identifier;
    cg_emit(&o, "/*\n * pmfmu_model.h -- the model of this FMU for the wrapper (pmfmu_ctrl.c):\n"
                " * the parameter set of %s and what the model description\n"
                " * declares.  Written by %s; do not edit.\n */\n"
                "#ifndef PMFMU_MODEL_H\n#define PMFMU_MODEL_H\n\n#include \"%s\"\n\n",
            params_header, opt->generator != NULL ? opt->generator : "pmopt fmu", params_header);
    cg_emit(&o, "#define PMFMU_MODEL_IDENTIFIER \"%s\"\n#define PMFMU_TOKEN \"%s\"\n", id,
            opt->token);
    if (opt->n_sets > 1u) {
        cg_emit(&o, "#define PMFMU_MULTI 1\n#define PMFMU_N_SETS %zu\n"
                    "#define PMFMU_MULTI_PARAMS %s_multi\n#define PMFMU_PARAMS %s_set_1\n",
                opt->n_sets, id, id);
    } else {
        cg_emit(&o, "#define PMFMU_N_SETS 1\n#define PMFMU_PARAMS %s_params\n", id);
    }
    cg_emit(&o, "#define PMFMU_SOC_BAT_START %a\n#define PMFMU_SOC_SC_START %a\n",
            opt->soc_bat_start, opt->soc_sc_start);
    cg_emit(&o, "#define PMFMU_STEP_S %a /* the communication step, binary64 */\n",
            opt->step_s);
    cg_emit(&o, "#define PMFMU_FIELD_NAME_LIST");
    for (size_t i = 0; i < PM_N_FIELDS; ++i) {
        cg_emit(&o, " \\\n    \"%s\"%s", pm_field(i)->name, i + 1 < PM_N_FIELDS ? "," : "");
    }
    cg_emit(&o, "\n\n#endif /* PMFMU_MODEL_H */\n");
    return o.failed ? pmo_fail(err, PMO_ERR_IO, "model header: write failed") : PMO_OK;
}

pmo_status cg_fmu_write_plant_header(FILE *fp, const cg_fmu_image *images, size_t n,
                                     pmo_err *err)
{
    if (fp == NULL || images == NULL) {
        return pmo_fail(err, PMO_ERR_ARG, "plant header: bad arguments");
    }
    cg_out o = {fp, false};
    cg_emit(&o, "/*\n * pmfmu_plant.h -- the closed loop's plant and vehicle parameters as the\n"
                " * bytes of their structs, as pmopt validated them (x86-64 layout).  Written\n"
                " * by pmopt fmu; do not edit.\n */\n#ifndef PMFMU_PLANT_H\n#define PMFMU_PLANT_H\n\n"
                "#include \"plant_params.h\"\n#include \"vehicle.h\"\n\n"
                "#if !(defined(__x86_64__) && defined(__linux__))\n"
                "#error \"the parameter images are in the x86-64 Linux layout (expected that "
                "platform)\"\n#endif\n\n");
    for (size_t k = 0; k < n; ++k) {
        const cg_fmu_image *im = &images[k];
        cg_emit(&o, "_Static_assert(sizeof(%s) == %zuu, \"%s: another layout than pmopt's\");\n",
                im->type, im->size, im->type);
        cg_emit(&o, "static const unsigned char %s[%zu] = {", im->name, im->size);
        const unsigned char *b = im->bytes;
        for (size_t i = 0; i < im->size; ++i) {
            cg_emit(&o, "%s0x%02x,", i % 16u == 0u ? "\n    " : " ", b[i]);
        }
        cg_emit(&o, "\n};\n\n");
    }
    cg_emit(&o, "#endif /* PMFMU_PLANT_H */\n");
    return o.failed ? pmo_fail(err, PMO_ERR_IO, "plant header: write failed") : PMO_OK;
}
