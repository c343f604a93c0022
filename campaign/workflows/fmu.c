/*
 * fmu.c -- a controller parameter file into an FMU (fmu.h): read and
 * check everything, stage the sources (embedded, fmu_sources.h), the
 * generated parameter header (codegen.h), the wrapper's model header and
 * the model and build descriptions (cg_fmu.h), compile the shared library
 * (fmu_build.h), zip it onto the out name atomically (fmu_zip.h), remove
 * the staging directory.
 */
#include "fmu.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cg_fmu.h"
#include "cg_multi.h"
#include "codegen.h"
#include "config.h"
#include "fmu_build.h"
#include "fmu_sources.h"
#include "fmu_zip.h"
#include "multiset.h"
#include "params_io.h"
#include "pmo_version.h"

/* The sources of an FMU: the firmware core (Makefile's CTRL_CORE_SRC for
 * one set) and the wrapper, C99; for the closed loop also the fast plant
 * and the vehicle with what they call of common/, C11; and the headers
 * they include. */
typedef struct fmu_src {
    const char *name;
    bool c11; /* compiled with -std=c11 (else -std=c99) */
} fmu_src;

static const fmu_src ctrl_sources[] = {
    {"pm_ctrl.c", false},    {"pm_modes.c", false},   {"pm_valid.c", false},
    {"pmfmu_base.c", false}, {"pmfmu_pset.c", false}, {"pmfmu_ctrl.c", false},
};
static const fmu_src multi_sources[] = {
    {"pm_ctrl.c", false},    {"pm_modes.c", false},   {"pm_valid.c", false},
    {"pm_multi.c", false},   {"pm_rec.c", false},     {"pmfmu_base.c", false},
    {"pmfmu_pset.c", false}, {"pmfmu_ctrl.c", false},
};
static const fmu_src loop_sources[] = {
    {"pm_ctrl.c", false},    {"pm_modes.c", false},   {"pm_valid.c", false},
    {"pmfmu_base.c", false}, {"pmfmu_pset.c", false}, {"pmfmu_loop.c", true},
    {"plant_fast.c", true},  {"plant_params.c", true}, {"battery.c", true},
    {"supercap.c", true},    {"fuelcell.c", true},    {"dcdc.c", true},
    {"rc_branch.c", true},   {"vehicle.c", true},     {"cycle.c", true},
    {"lut.c", true},         {"pmo_status.c", true},  {"pmo_io.c", true},
    {"pmo_util.c", true},
};
static const char *const ctrl_headers[] = {"pm.h",         "pm_core.h",    "pm_meta.h",
                                           "pm_multi.h",   "pmfmu.h",      "pmfmu_base.h",
                                           "pmfmu_pset.h", "pmfmu_vars.h"};
static const char *const loop_headers[] = {
    "plant_fast.h", "plant_params.h", "battery.h", "supercap.h",  "fuelcell.h", "dcdc.h",
    "rc_branch.h",  "vehicle.h",      "cycle.h",   "lut.h",       "pmo_status.h", "pmo_io.h",
    "pmo_util.h",   "cfg.h",          "units.h"};

#define FMU_PARAMS_HEADER "pmfmu_params.h"
#define FMU_MODEL_HEADER "pmfmu_model.h"
#define FMU_PLANT_HEADER "pmfmu_plant.h"
#define FMU_MAX_SOURCES 32
#define FMU_MAX_ENTRIES 64
#define FMU_MAX_ARGS 48

/* What one build stages and zips. */
typedef struct fmu_job {
    const fmu_request *rq;
    char id[CG_FMU_ID_MAX + 1];
    char compiler[FMU_PATH_MAX];
    char stage[FMU_PATH_MAX];
    pmopt_params_file pf;
    uint64_t params_hash;
    const char *sources[FMU_MAX_SOURCES]; /* the .c files compiled */
    bool source_c11[FMU_MAX_SOURCES];
    size_t n_sources;
    pmopt_config *cfg;                    /* the closed loop's configuration, or NULL */
    pmopt_multiset *ms;                   /* a multi-set file's sets and recognizer, or NULL */
    pm_multi_params mp;                   /* its parameters (pointing into ms) */
    const char *entries[FMU_MAX_ENTRIES]; /* the archive's files */
    char entry_text[FMU_MAX_ENTRIES][192];
    size_t n_entries;
    cg_fmu_options opt;
    char arg_text[FMU_MAX_ARGS][FMU_PATH_MAX + 128]; /* the compiler's argv, writable copies */
    char *argv[FMU_MAX_ARGS + 1];
    size_t argc;
} fmu_job;

/* The platform folder of binaries/ for this host (FMI 2.0 section 2.3;
 * FMI 3.0 section 2.5.1.1, the platform tuple). */
static pmo_status fmu_platform(unsigned fmi_version, const char **dir, pmo_err *err)
{
#if defined(__x86_64__) && defined(__linux__)
    (void)err;
    *dir = fmi_version == 3u ? "x86_64-linux" : "linux64";
    return PMO_OK;
#else
    (void)fmi_version;
    *dir = NULL;
    return pmo_fail(err, PMO_ERR_ARG, "fmu: this host is not x86-64 Linux (expected the only "
                                      "platform pmopt names its FMU binaries for)");
#endif
}

static void add_entry(fmu_job *j, const char *fmt, const char *a, const char *b)
{
    snprintf(j->entry_text[j->n_entries], sizeof j->entry_text[0], fmt, a, b);
    j->entries[j->n_entries] = j->entry_text[j->n_entries];
    j->n_entries++;
}

/* A multi-set file (multiset.h): its sets and recognizer; the first set
 * stands for the fixed settings and the start SoCs. */
static pmo_status fmu_read_multiset(fmu_job *j, pmo_err *err)
{
    if (strlen(j->id) > CG_MULTI_SYMBOL_MAX) {
        return pmo_fail(err, PMO_ERR_ARG, "--out: model identifier '%s' is longer than %d "
                                          "characters (expected a shorter name for a multi-set "
                                          "FMU)",
                        j->id, CG_MULTI_SYMBOL_MAX);
    }
    j->ms = calloc(1, sizeof *j->ms);
    if (j->ms == NULL) {
        return pmo_fail(err, PMO_ERR_NOMEM, "fmu: out of memory");
    }
    pmo_status st = multiset_read(j->rq->params_path, j->ms, err);
    if (st != PMO_OK) {
        return pmo_as_input_error(st, err);
    }
    multiset_params(j->ms, &j->mp);
    j->pf = j->ms->sets[0];
    snprintf(j->pf.provenance, sizeof j->pf.provenance, "%s", j->ms->source);
    j->params_hash = j->ms->file_hash;
    for (size_t k = 0; j->rq->real_bits == 32u && k < j->ms->n_classes; ++k) {
        size_t bad = 0;
        if (!cg_float_ok(&j->ms->sets[k].design.ctrl, &bad)) {
            const pm_field_desc *fd = pm_field(bad);
            return pmo_fail(err, PMO_ERR_PARSE, "%s:0: class %zu: parameter %s is not valid when "
                                                "rounded to binary32 (expected sets the float "
                                                "build can hold)",
                            j->rq->params_path, k + 1u, fd != NULL ? fd->name : "?");
        }
    }
    return PMO_OK;
}

/* The parameter set (and for the closed loop the configuration), read
 * and checked. */
static pmo_status fmu_read_set(fmu_job *j, pmo_err *err)
{
    const fmu_request *rq = j->rq;
    pmo_status st;
    if (rq->config_path == NULL && multiset_is_file(rq->params_path)) {
        return fmu_read_multiset(j, err);
    }
    if (rq->config_path != NULL && rq->params_path != NULL && multiset_is_file(rq->params_path)) {
        return pmo_fail(err, PMO_ERR_ARG, "%s:0: a multi-set file (expected one parameter set "
                                          "for the closed loop of --plant)",
                        rq->params_path);
    }
    if (rq->config_path == NULL) {
        if ((st = pmopt_params_read(rq->params_path, NULL, &j->pf, err)) != PMO_OK ||
            (st = pmopt_config_file_hash(rq->params_path, &j->params_hash, err)) != PMO_OK) {
            return pmo_as_input_error(st, err);
        }
        return PMO_OK;
    }
    if (rq->real_bits != 64u) {
        return pmo_fail(err, PMO_ERR_ARG, "--plant: the closed loop has the double build only "
                                          "(expected no --real float)");
    }
    j->cfg = calloc(1, sizeof *j->cfg);
    if (j->cfg == NULL) {
        return pmo_fail(err, PMO_ERR_NOMEM, "fmu: out of memory");
    }
    if ((st = pmopt_config_load_set(rq->config_path, rq->sets, rq->n_sets, j->cfg, err)) !=
            PMO_OK ||
        (st = pmopt_params_load_for(rq->params_path, j->cfg->sim.ts_s, &j->pf, err)) != PMO_OK) {
        return pmo_as_input_error(st, err);
    }
    j->params_hash = 0;
    if (rq->params_path != NULL &&
        (st = pmopt_config_file_hash(rq->params_path, &j->params_hash, err)) != PMO_OK) {
        return pmo_as_input_error(st, err);
    }
    return PMO_OK;
}

/* Everything read and checked: nothing is written before this succeeds. */
static pmo_status fmu_check_inputs(fmu_job *j, pmo_err *err)
{
    const fmu_request *rq = j->rq;
    if (rq->fmi_version != 2u && rq->fmi_version != 3u) {
        return pmo_fail(err, PMO_ERR_ARG, "--fmi %u (expected 2 or 3)", rq->fmi_version);
    }
    if (rq->real_bits != 32u && rq->real_bits != 64u) {
        return pmo_fail(err, PMO_ERR_ARG, "--real: %u-bit (expected double or float)",
                        rq->real_bits);
    }
    size_t len = strlen(rq->out_path);
    if (len < 5 || strcmp(rq->out_path + len - 4, ".fmu") != 0) {
        return pmo_fail(err, PMO_ERR_ARG, "--out '%s' (expected a file name ending in .fmu)",
                        rq->out_path);
    }
    pmo_status st = cg_symbol_from_path(rq->out_path, j->id, sizeof j->id, err);
    if (st != PMO_OK || !cg_fmu_identifier_valid(j->id)) {
        return pmo_fail(err, PMO_ERR_ARG, "--out '%s': its base name gives no model identifier "
                                          "(expected a letter, then at most %d letters, digits "
                                          "or '_'; not 'pm')",
                        rq->out_path, CG_FMU_ID_MAX - 1);
    }
    if ((st = fmu_read_set(j, err)) != PMO_OK) {
        return st;
    }
    size_t bad = 0;
    if (rq->real_bits == 32u && !cg_float_ok(&j->pf.design.ctrl, &bad)) {
        const pm_field_desc *fd = pm_field(bad);
        return pmo_fail(err, PMO_ERR_PARSE, "%s:0: parameter %s is not valid when rounded to "
                                            "binary32 (expected a set the float build can hold)",
                        rq->params_path, fd != NULL ? fd->name : "?");
    }
    const char *plat = NULL;
    if ((st = fmu_platform(rq->fmi_version, &plat, err)) != PMO_OK ||
        (st = fmu_zip_check_replaceable(rq->out_path, err)) != PMO_OK) {
        return st;
    }
    return fmu_find_compiler(j->compiler, sizeof j->compiler, err);
}

typedef pmo_status (*fmu_emit_fn)(FILE *fp, const fmu_job *j, pmo_err *err);

/* Writes the staged file REL with 'emit'. */
static pmo_status stage_text(const fmu_job *j, const char *rel, fmu_emit_fn emit, pmo_err *err)
{
    char path[FMU_PATH_MAX + 64];
    snprintf(path, sizeof path, "%s/%s", j->stage, rel);
    FILE *fp = fopen(path, "wbx");
    if (fp == NULL) {
        return pmo_fail(err, PMO_ERR_IO, "%s:0: cannot write", path);
    }
    pmo_status st = emit(fp, j, err);
    if (fclose(fp) != 0 && st == PMO_OK) {
        st = pmo_fail(err, PMO_ERR_IO, "%s:0: write failed (expected room on its device)", path);
    }
    return st;
}

/* The multi-set header of cg_multi.h (symbol: the model identifier). */
static pmo_status emit_multi_header(FILE *fp, const fmu_job *j, pmo_err *err)
{
    const char *base = strrchr(j->rq->params_path, '/');
    cg_multi_options o = {
        .symbol = j->id,
        .generator = j->opt.generator,
        .file_name = base != NULL ? base + 1 : j->rq->params_path,
        .has_hash = true,
        .hash = j->ms->file_hash,
        .provenance = j->ms->source,
        .real_bits = j->rq->real_bits,
    };
    for (size_t k = 0; k < j->ms->n_classes; ++k) {
        o.set_name[k] = j->ms->params[k];
        o.set_hash[k] = j->ms->set_hash[k];
        o.set_provenance[k] = j->ms->sets[k].provenance;
    }
    return cg_write_multi_header(fp, &j->mp, &o, err);
}

static pmo_status emit_params_header(FILE *fp, const fmu_job *j, pmo_err *err)
{
    if (j->ms != NULL) {
        return emit_multi_header(fp, j, err);
    }
    const char *pname = j->rq->params_path != NULL ? j->rq->params_path : "nonoptimal";
    const char *base = strrchr(pname, '/');
    cg_options o = {
        .symbol = j->id,
        .generator = j->opt.generator,
        .params_name = base != NULL ? base + 1 : pname,
        .has_params_hash = j->rq->params_path != NULL,
        .params_hash = j->params_hash,
        .provenance = j->pf.provenance,
        .has_init = true,
        .soc_bat_init = j->pf.design.soc_bat_init,
        .soc_sc_init = j->pf.design.soc_sc_init,
        .real_bits = j->rq->real_bits,
    };
    return cg_write_header(fp, &j->pf.design.ctrl, &o, err);
}

static pmo_status emit_model_header(FILE *fp, const fmu_job *j, pmo_err *err)
{
    return cg_fmu_write_model_header(fp, &j->opt, FMU_PARAMS_HEADER, err);
}

static pmo_status emit_model_description(FILE *fp, const fmu_job *j, pmo_err *err)
{
    return cg_fmu_write_model_description(fp, &j->pf.design.ctrl, &j->opt, err);
}

static pmo_status emit_plant_header(FILE *fp, const fmu_job *j, pmo_err *err)
{
    const cg_fmu_image images[] = {
        {"plant_params", "pmfmu_plant_image", &j->cfg->plant, sizeof j->cfg->plant},
        {"veh_params", "pmfmu_veh_image", &j->cfg->veh, sizeof j->cfg->veh},
    };
    return cg_fmu_write_plant_header(fp, images, sizeof images / sizeof images[0], err);
}

static pmo_status emit_build_description(FILE *fp, const fmu_job *j, pmo_err *err)
{
    return cg_fmu_write_build_description(fp, &j->opt, err);
}

/* The embedded file NAME into sources/. */
static pmo_status stage_source(fmu_job *j, const char *name, pmo_err *err)
{
    const fmu_source_file *f = fmu_source_find(name);
    if (f == NULL) {
        return pmo_fail(err, PMO_ERR_IO, "fmu: source %s is not embedded in this pmopt", name);
    }
    char rel[128];
    snprintf(rel, sizeof rel, "sources/%s", name);
    add_entry(j, "%s%s", "sources/", name);
    return fmu_stage_write(j->stage, rel, f->data, f->len, err);
}

/* The staging directory: sources, generated headers, descriptions. */
static pmo_status fmu_stage(fmu_job *j, pmo_err *err)
{
    const bool v3 = j->rq->fmi_version == 3u;
    pmo_status st = fmu_stage_mkdir(j->stage, "sources", err);
    add_entry(j, "%s%s", "modelDescription.xml", "");
    if (st == PMO_OK) {
        st = stage_text(j, "modelDescription.xml", emit_model_description, err);
    }
    for (size_t k = 0; st == PMO_OK && k < j->n_sources; ++k) {
        st = stage_source(j, j->sources[k], err);
    }
    for (size_t k = 0; st == PMO_OK && k < sizeof ctrl_headers / sizeof ctrl_headers[0]; ++k) {
        st = stage_source(j, ctrl_headers[k], err);
    }
    for (size_t k = 0;
         st == PMO_OK && j->cfg != NULL && k < sizeof loop_headers / sizeof loop_headers[0]; ++k) {
        st = stage_source(j, loop_headers[k], err);
    }
    if (st == PMO_OK && j->cfg != NULL) {
        add_entry(j, "%s%s", "sources/", FMU_PLANT_HEADER);
        st = stage_text(j, "sources/" FMU_PLANT_HEADER, emit_plant_header, err);
    }
    if (st == PMO_OK) {
        add_entry(j, "%s%s", "sources/", FMU_PARAMS_HEADER);
        st = stage_text(j, "sources/" FMU_PARAMS_HEADER, emit_params_header, err);
    }
    if (st == PMO_OK) {
        add_entry(j, "%s%s", "sources/", FMU_MODEL_HEADER);
        st = stage_text(j, "sources/" FMU_MODEL_HEADER, emit_model_header, err);
    }
    if (st == PMO_OK && v3) {
        add_entry(j, "%s%s", "sources/", "buildDescription.xml");
        st = stage_text(j, "sources/buildDescription.xml", emit_build_description, err);
    }
    return st;
}

/* Appends one argument of the compiler's command line. */
static void add_arg(fmu_job *j, const char *a)
{
    snprintf(j->arg_text[j->argc], sizeof j->arg_text[0], "%s", a);
    j->argv[j->argc] = j->arg_text[j->argc];
    j->argc++;
}

/* The shared library: each source compiled in sources/ into obj/, then
 * linked into binaries/PLATFORM/ID.so (-z defs: every symbol resolved). */
static pmo_status fmu_compile(fmu_job *j, pmo_err *err)
{
    const char *plat = NULL;
    pmo_status st = fmu_platform(j->rq->fmi_version, &plat, err);
    if (st == PMO_OK && (st = fmu_stage_mkdir(j->stage, "binaries", err)) == PMO_OK &&
        (st = fmu_stage_mkdir(j->stage, "obj", err)) == PMO_OK) {
        char rel[128];
        snprintf(rel, sizeof rel, "binaries/%s", plat);
        st = fmu_stage_mkdir(j->stage, rel, err);
    }
    if (st != PMO_OK) {
        return st;
    }
    char out[FMU_PATH_MAX + 128], src_dir[FMU_PATH_MAX + 16], log[FMU_PATH_MAX + 32];
    snprintf(out, sizeof out, "%s/binaries/%s/%s.so", j->stage, plat, j->id);
    snprintf(src_dir, sizeof src_dir, "%s/sources", j->stage);
    static const char *const flags[] = {"-O2", "-fPIC", "-fvisibility=hidden",
                                        "-DPM_FIRMWARE_ONLY", "-I."};
    for (size_t k = 0; st == PMO_OK && k < j->n_sources; ++k) {
        char obj[FMU_PATH_MAX + 128];
        snprintf(obj, sizeof obj, "%s/obj/%s.o", j->stage, j->sources[k]);
        snprintf(log, sizeof log, "%s/cc_%zu.log", j->stage, k);
        j->argc = 0;
        add_arg(j, j->compiler);
        add_arg(j, j->source_c11[k] ? "-std=c11" : "-std=c99");
        for (size_t f = 0; f < sizeof flags / sizeof flags[0]; ++f) {
            add_arg(j, flags[f]);
        }
        if (j->rq->real_bits == 32u) {
            add_arg(j, "-DPM_REAL_FLOAT");
        }
        add_arg(j, "-c");
        add_arg(j, j->sources[k]);
        add_arg(j, "-o");
        add_arg(j, obj);
        j->argv[j->argc] = NULL;
        st = fmu_run(src_dir, j->argv, log, err);
    }
    if (st != PMO_OK) {
        return st;
    }
    j->argc = 0;
    add_arg(j, j->compiler);
    add_arg(j, "-shared");
    add_arg(j, "-Wl,-z,defs");
    for (size_t k = 0; k < j->n_sources; ++k) {
        char obj[FMU_PATH_MAX + 128];
        snprintf(obj, sizeof obj, "%s/obj/%s.o", j->stage, j->sources[k]);
        add_arg(j, obj);
    }
    add_arg(j, "-lm");
    add_arg(j, "-o");
    add_arg(j, out);
    j->argv[j->argc] = NULL;
    snprintf(log, sizeof log, "%s/ld.log", j->stage);
    if ((st = fmu_run(src_dir, j->argv, log, err)) != PMO_OK) {
        return st;
    }
    char entry[64];
    snprintf(entry, sizeof entry, "binaries/%s/", plat);
    add_entry(j, "%s%s.so", entry, j->id);
    return PMO_OK;
}

/* The sources of the job's kind, and the FMI adapter of its version. */
static void fmu_pick_sources(fmu_job *j)
{
    const fmu_src *src = j->cfg != NULL  ? loop_sources
                         : j->ms != NULL ? multi_sources
                                         : ctrl_sources;
    size_t n = j->cfg != NULL  ? sizeof loop_sources / sizeof loop_sources[0]
               : j->ms != NULL ? sizeof multi_sources / sizeof multi_sources[0]
                               : sizeof ctrl_sources / sizeof ctrl_sources[0];
    j->n_sources = 0;
    for (size_t k = 0; k < n; ++k) {
        j->source_c11[j->n_sources] = src[k].c11;
        j->sources[j->n_sources++] = src[k].name;
    }
    j->source_c11[j->n_sources] = false;
    j->sources[j->n_sources++] = j->rq->fmi_version == 3u ? "pmfmu_fmi3.c" : "pmfmu_fmi2.c";
}

pmo_status campaign_fmu(const fmu_request *rq, fmu_result *res, pmo_err *err)
{
    fmu_job *j = calloc(1, sizeof *j);
    if (j == NULL) {
        return pmo_fail(err, PMO_ERR_NOMEM, "fmu: out of memory");
    }
    j->rq = rq;
    pmo_status st = fmu_check_inputs(j, err);
    if (st == PMO_OK) {
        const char *pname = rq->params_path != NULL ? rq->params_path : "(built-in non-optimal set)";
        const char *base = strrchr(pname, '/');
        fmu_pick_sources(j);
        j->opt = (cg_fmu_options){
            .kind = j->cfg != NULL ? CG_FMU_LOOP : CG_FMU_CTRL,
            .model_identifier = j->id,
            .fmi_version = rq->fmi_version,
            .real_bits = rq->real_bits,
            .generator = "pmopt fmu " PMOPT_VERSION,
            .params_name = base != NULL ? base + 1 : pname,
            .params_hash = j->params_hash,
            .provenance = j->pf.provenance,
            .config_name = j->cfg != NULL ? j->cfg->meta.name : NULL,
            .config_hash = j->cfg != NULL ? j->cfg->content_hash : 0u,
            .grade_start = j->cfg != NULL ? j->cfg->veh.grade_frac : 0.0,
            .soc_bat_start = j->pf.design.soc_bat_init,
            .soc_sc_start = j->pf.design.soc_sc_init,
            .stop_time_s = rq->stop_time_s,
            .step_s = j->pf.design.ctrl.ts_s,
            .sources = j->sources,
            .source_c11 = j->source_c11,
            .n_sources = j->n_sources,
            .n_sets = j->ms != NULL ? j->ms->n_classes : 1u,
        };
        if (j->ms != NULL) {
            for (size_t k = 0; k < j->ms->n_classes; ++k) {
                j->opt.sets[k] = j->mp.sets[k];
            }
            j->opt.multi_checksum = cg_multi_checksum(&j->mp, rq->real_bits);
        }
        cg_fmu_make_token(&j->opt, &j->pf.design.ctrl);
        st = fmu_stage_create(j->stage, sizeof j->stage, err);
    }
    if (st == PMO_OK && (st = fmu_stage(j, err)) == PMO_OK &&
        (st = fmu_compile(j, err)) == PMO_OK) {
        st = fmu_zip_write(rq->out_path, j->stage, j->entries, j->n_entries, err);
    }
    if (st == PMO_OK && res != NULL) {
        snprintf(res->kind, sizeof res->kind, "%s",
                 j->cfg != NULL  ? "closed loop"
                 : j->ms != NULL ? "multi-set controller"
                                 : "controller");
        snprintf(res->model_identifier, sizeof res->model_identifier, "%s", j->id);
        snprintf(res->token, sizeof res->token, "%s", j->opt.token);
        snprintf(res->compiler, sizeof res->compiler, "%s", j->compiler);
        res->params_checksum =
            (unsigned long long)(j->ms != NULL ? j->opt.multi_checksum
                                               : cg_checksum_real(&j->pf.design.ctrl,
                                                                  rq->real_bits));
    }
    fmu_stage_remove(j->stage);
    free(j->cfg);
    free(j->ms);
    free(j);
    return st;
}
