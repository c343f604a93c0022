/*
 * codegen_run.c -- the parameter file into a header and an A2L
 * (codegen_run.h).
 */
#include "codegen_run.h"

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "a2l.h"
#include "cg_multi.h"
#include "codegen.h"
#include "config.h"
#include "elf.h"
#include "multiset.h"
#include "params_io.h"
#include "pmo_version.h"

/* A multi-set file (multiset.h): its sets and recognizer as one header
 * (cg_multi.h); read and checked before anything is written. */
static pmo_status codegen_multiset(const codegen_request *rq, const char *symbol, pmo_err *err)
{
    if (rq->a2l_path != NULL || rq->out_path == NULL) {
        return pmo_fail(err, PMO_ERR_ARG, "%s:0: a multi-set file: --out NAME.h is required and "
                                          "--a2l is for one parameter set (expected --out "
                                          "without --a2l)",
                        rq->params_path);
    }
    if (strlen(symbol) > CG_MULTI_SYMBOL_MAX) {
        return pmo_fail(err, PMO_ERR_ARG, "symbol '%s' is longer than %d characters (expected a "
                                          "shorter --symbol for a multi-set header)",
                        symbol, CG_MULTI_SYMBOL_MAX);
    }
    pmopt_multiset *ms = calloc(1, sizeof *ms);
    if (ms == NULL) {
        return pmo_fail(err, PMO_ERR_NOMEM, "codegen: out of memory");
    }
    pmo_status st = multiset_read(rq->params_path, ms, err);
    if (st != PMO_OK) {
        st = pmo_as_input_error(st, err);
    } else {
        pm_multi_params mp;
        multiset_params(ms, &mp);
        const char *base = strrchr(rq->params_path, '/');
        cg_multi_options opt = {
            .symbol = symbol,
            .generator = "pmopt codegen " PMOPT_VERSION,
            .file_name = base != NULL ? base + 1 : rq->params_path,
            .has_hash = true,
            .hash = ms->file_hash,
            .provenance = ms->source,
            .real_bits = rq->real_bits == 0u ? 64u : rq->real_bits,
        };
        for (size_t c = 0; c < ms->n_classes; ++c) {
            opt.set_name[c] = ms->params[c];
            opt.set_hash[c] = ms->set_hash[c];
            opt.set_provenance[c] = ms->sets[c].provenance;
        }
        st = cg_write_multi_header_file(rq->out_path, &mp, &opt, err);
    }
    free(ms);
    return st;
}

pmo_status campaign_codegen(const codegen_request *rq, pmo_err *err)
{
    char derived[CG_SYMBOL_MAX + 1];
    const char *symbol = rq->symbol;
    pmo_status st;
    if (symbol == NULL) {
        st = cg_symbol_from_path(rq->out_path != NULL ? rq->out_path : rq->a2l_path, derived,
                                 sizeof derived, err);
        if (st != PMO_OK) {
            return pmo_as_input_error(st, err);
        }
        symbol = derived;
    }
    if (multiset_is_file(rq->params_path)) {
        return codegen_multiset(rq, symbol, err);
    }
    pmopt_params_file pf;
    if ((st = pmopt_params_read(rq->params_path, NULL, &pf, err)) != PMO_OK) {
        return pmo_as_input_error(st, err);
    }
    uint64_t hash = 0;
    if ((st = pmopt_config_file_hash(rq->params_path, &hash, err)) != PMO_OK) {
        return pmo_as_input_error(st, err);
    }
    const char *base = strrchr(rq->params_path, '/');
    cg_options opt = {
        .symbol = symbol,
        .generator = "pmopt codegen " PMOPT_VERSION,
        .params_name = base != NULL ? base + 1 : rq->params_path,
        .has_params_hash = true,
        .params_hash = hash,
        .provenance = pf.provenance,
        .has_init = true,
        .soc_bat_init = pf.design.soc_bat_init,
        .soc_sc_init = pf.design.soc_sc_init,
        .real_bits = rq->real_bits == 0u ? 64u : rq->real_bits,
    };
    /* everything is read and checked before anything is written */
    cg_a2l_options aopt;
    memset(&aopt, 0, sizeof aopt);
    if (rq->a2l_path != NULL) {
        cg_elf_object *obj = calloc(1, sizeof *obj); /* 4 KiB of bytes: not on the stack */
        if (obj == NULL) {
            return pmo_fail(err, PMO_ERR_NOMEM, "codegen: out of memory");
        }
        char params_symbol[CG_SYMBOL_MAX + 16];
        snprintf(params_symbol, sizeof params_symbol, "%s_params", symbol);
        unsigned bits = rq->real_bits;
        st = cg_elf_read_object(rq->elf_path, params_symbol, obj, err);
        if (st == PMO_OK) {
            st = cg_a2l_match_image(&pf.design.ctrl, obj, rq->elf_path, params_symbol, &bits,
                                    err);
        }
        aopt.address = obj->address;
        free(obj);
        if (st != PMO_OK) {
            return st == PMO_ERR_NOMEM ? st : pmo_as_input_error(st, err);
        }
        const char *ebase = strrchr(rq->elf_path, '/');
        aopt.symbol = symbol;
        aopt.generator = opt.generator;
        aopt.params_name = opt.params_name;
        aopt.elf_name = ebase != NULL ? ebase + 1 : rq->elf_path;
        aopt.real_bits = bits;
    }
    if (rq->out_path != NULL &&
        (st = cg_write_header_file(rq->out_path, &pf.design.ctrl, &opt, err)) != PMO_OK) {
        return st;
    }
    if (rq->a2l_path != NULL &&
        (st = cg_write_a2l_file(rq->a2l_path, &pf.design.ctrl, &aopt, err)) != PMO_OK) {
        return st;
    }
    return PMO_OK;
}
