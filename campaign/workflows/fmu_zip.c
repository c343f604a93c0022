/*
 * fmu_zip.c -- the FMU archive through libzip (fmu_zip.h).  The archive
 * is built in a libzip memory source and its bytes go to the out name with
 * pmo_atomic_open / pmo_atomic_commit, like every output of pmopt.
 */
#include "fmu_zip.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <zip.h>

#include "pmo_io.h"

/* MS-DOS date of 2020-01-01: (year - 1980) << 9 | month << 5 | day. */
#define FMU_ZIP_DOSDATE ((40u << 9) | (1u << 5) | 1u)
#define FMU_ZIP_DOSTIME 0u
#define FMU_ZIP_MD_MAX (4u << 20)

/* true when the archive at 'path' has a modelDescription.xml written by pmopt. */
static bool zip_is_pmopt_fmu(const char *path)
{
    int ze = 0;
    zip_t *za = zip_open(path, ZIP_RDONLY, &ze);
    if (za == NULL) {
        return false;
    }
    bool ours = false;
    zip_stat_t sb;
    zip_stat_init(&sb);
    if (zip_stat(za, "modelDescription.xml", 0, &sb) == 0 && (sb.valid & ZIP_STAT_SIZE) != 0 &&
        sb.size < FMU_ZIP_MD_MAX) {
        char *text = calloc(1, (size_t)sb.size + 1u);
        zip_file_t *zf = text != NULL ? zip_fopen(za, "modelDescription.xml", 0) : NULL;
        if (zf != NULL) {
            zip_int64_t got = zip_fread(zf, text, sb.size);
            ours = got == (zip_int64_t)sb.size && strstr(text, "generationTool=\"pmopt") != NULL;
            zip_fclose(zf);
        }
        free(text);
    }
    zip_discard(za);
    return ours;
}

pmo_status fmu_zip_check_replaceable(const char *path, pmo_err *err)
{
    FILE *probe = fopen(path, "rb");
    if (probe == NULL) {
        return pmo_output_check(path, err); /* absent (or not readable: the writer says why) */
    }
    fclose(probe);
    pmo_status st = pmo_output_check(path, err);
    if (st != PMO_OK) {
        return st;
    }
    if (!zip_is_pmopt_fmu(path)) {
        return pmo_fail(err, PMO_ERR_ARG, "%s:0: exists and is not an FMU that pmopt wrote "
                                          "(expected a new name, or pmopt's own FMU to replace)",
                        path);
    }
    return PMO_OK;
}

/* Adds DIR/ENTRY to the archive as ENTRY, dated FMU_ZIP_DOSDATE. */
static bool zip_add_file(zip_t *za, const char *dir, const char *entry)
{
    char path[2048];
    snprintf(path, sizeof path, "%s/%s", dir, entry);
    zip_source_t *src = zip_source_file(za, path, 0, -1);
    if (src == NULL) {
        return false;
    }
    zip_int64_t idx = zip_file_add(za, entry, src, ZIP_FL_ENC_UTF_8);
    if (idx < 0) {
        zip_source_free(src);
        return false;
    }
    return zip_set_file_compression(za, (zip_uint64_t)idx, ZIP_CM_DEFLATE, 9) == 0 &&
           zip_file_set_dostime(za, (zip_uint64_t)idx, FMU_ZIP_DOSTIME, FMU_ZIP_DOSDATE, 0) == 0;
}

/* The archive's bytes, from the memory source after zip_close, into 'fp'. */
static bool zip_copy_out(zip_source_t *mem, FILE *fp)
{
    if (zip_source_open(mem) != 0) {
        return false;
    }
    char buf[1 << 15];
    bool ok = true;
    zip_int64_t n;
    while (ok && (n = zip_source_read(mem, buf, sizeof buf)) > 0) {
        ok = fwrite(buf, 1, (size_t)n, fp) == (size_t)n;
    }
    ok = ok && n == 0;
    zip_source_close(mem);
    return ok;
}

pmo_status fmu_zip_write(const char *out_path, const char *dir, const char *const *entries,
                         size_t n, pmo_err *err)
{
    zip_error_t ze;
    zip_error_init(&ze);
    zip_source_t *mem = zip_source_buffer_create(NULL, 0, 0, &ze);
    if (mem == NULL) {
        zip_error_fini(&ze);
        return pmo_fail(err, PMO_ERR_NOMEM, "fmu: out of memory for the archive");
    }
    zip_source_keep(mem); /* it outlives the archive: its bytes are read after zip_close */
    zip_t *za = zip_open_from_source(mem, ZIP_TRUNCATE, &ze);
    bool ok = za != NULL;
    for (size_t i = 0; ok && i < n; ++i) {
        ok = zip_add_file(za, dir, entries[i]);
    }
    char why[256];
    snprintf(why, sizeof why, "%s",
             za != NULL ? zip_strerror(za) : zip_error_strerror(&ze));
    if (ok) {
        ok = zip_close(za) == 0;
        if (!ok) {
            snprintf(why, sizeof why, "%s", zip_strerror(za));
            zip_discard(za);
        }
    } else if (za != NULL) {
        zip_discard(za);
    }
    zip_error_fini(&ze);
    if (!ok) {
        zip_source_free(mem);
        return pmo_fail(err, PMO_ERR_IO, "%s:0: cannot build the archive: %s", out_path, why);
    }
    pmo_atomic_file f;
    pmo_status st = pmo_atomic_open(&f, out_path, err);
    if (st == PMO_OK) {
        if (zip_copy_out(mem, f.fp)) {
            st = pmo_atomic_commit(&f, err);
        } else {
            pmo_atomic_abort(&f);
            st = pmo_fail(err, PMO_ERR_IO, "%s:0: write failed (expected room on its device)",
                          out_path);
        }
    }
    zip_source_free(mem);
    return st;
}
