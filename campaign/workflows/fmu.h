/*
 * fmu.h -- 'pmopt fmu' as a library: a controller parameter file into a
 * co-simulation Functional Mock-up Unit (FMI 2.0 or 3.0, Modelica
 * Association) whose binary is the firmware core of controller/ compiled
 * with the header that 'pmopt codegen' writes for the set -- the same
 * sources and the same build flags as the embedded build -- and the FMI
 * wrapper of fmu/.  The FMU (a zip archive) holds:
 *
 *   modelDescription.xml                    cg_fmu.h: variables, units, limits,
 *                                           the set's provenance
 *   binaries/linux64/ID.so (FMI 2)          the shared library
 *   binaries/x86_64-linux/ID.so (FMI 3)
 *   sources/                                the C sources it was built from,
 *                                           with buildDescription.xml (FMI 3)
 *
 * ID, the model identifier, is the out name's base name without ".fmu"
 * (characters other than letters, digits and '_' replaced by '_').
 *
 * A multi-set file (multiset.h, 'pmopt patterns') gives the multi-set
 * controller of controller/pm_multi.h: its N sets (parameters "setK.*")
 * and the drive-pattern recognizer, with the speed v_mps as a further
 * input and the set in use, active_set, as a further output.
 *
 * With a configuration (config_path) the FMU is the closed loop instead
 * (fmu/pmfmu_loop.c): the vehicle's speed and the road's grade in; the
 * backward vehicle, the controller with the set and the fast plant of the
 * configuration inside; SoCs, fuel, stored-energy change and the sources'
 * currents out.  Its controller part is compiled as above; the plant's
 * sources (plant/, common/) are C11 and compiled with -std=c11.  Only the
 * double build.
 *
 * The compiler: the program named by the CC environment variable (a name
 * looked up in PATH, or a path), else 'cc' from PATH, run as
 *   CC -std=c99 -O2 -fPIC -shared -fvisibility=hidden -DPM_FIRMWARE_ONLY
 *      [-DPM_REAL_FLOAT] -I. SOURCES -o ID.so
 * in a temporary directory (no -ffast-math; ISO C mode keeps GCC from
 * contracting into FMAs, as the embedded build).  None found: bad input,
 * nothing written.  The platform folder is the host's; only an x86-64
 * Linux host is known (another host: bad input).
 *
 * Output: the archive is written as a temporary file beside the out name
 * (libzip) and renamed onto it only when complete, so that a broken FMU is
 * never under the final name.  An existing out name is replaced only when
 * it is an FMU that pmopt wrote (its model description's generationTool
 * starts with "pmopt").  The bytes depend only on the inputs (no time
 * stamps: every entry is dated 2020-01-01 00:00), the compiler and
 * libraries.
 *
 * Errors: PMO_ERR_PARSE / PMO_ERR_ARG for bad input (parameter file, out
 * name, version, no compiler), nothing written; PMO_ERR_IO when a file
 * cannot be written or the compiler fails; PMO_ERR_NOMEM.  Nothing printed.
 */
#ifndef PMOPT_FMU_H
#define PMOPT_FMU_H

#include "pmo_status.h"

typedef struct fmu_request {
    const char *config_path; /* the closed loop's configuration (plant), or NULL */
    const char *params_path; /* the controller parameter file (NULL with a configuration:
                                the built-in non-optimal set) */
    const char *out_path;    /* NAME.fmu */
    unsigned fmi_version;    /* 2 or 3 */
    unsigned real_bits;      /* 64 (double, default) or 32 (float) */
    double stop_time_s;      /* the default experiment's stop time; <= 0: none */
    const char *const *sets; /* --set overrides of the configuration, n_sets of them */
    size_t n_sets;
} fmu_request;

typedef struct fmu_result {
    char kind[32];           /* "controller", "multi-set controller" or "closed loop" */
    char model_identifier[64];
    char token[64];
    char compiler[1024];     /* the compiler run */
    unsigned long long params_checksum; /* the set's checksum in its build (codegen.h) */
} fmu_result;

pmo_status campaign_fmu(const fmu_request *rq, fmu_result *out, pmo_err *err);

#endif /* PMOPT_FMU_H */
