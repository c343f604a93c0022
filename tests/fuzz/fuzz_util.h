/*
 * fuzz_util.h -- helpers shared by the libFuzzer targets in tests/fuzz/
 * (header-only, static inline functions; built only by tests/fuzz/fuzz.mk).
 *
 * Readers that take a path (pmopt_config_load, pmopt_params_read) get the
 * fuzz input through a scratch file: /dev/shm/pmopt_fuzz_<tag>_<pid><ext>
 * when /dev/shm exists (tmpfs: no disk traffic), else the same name under
 * /tmp.  The pid keeps parallel fuzzers (-jobs/-workers) apart.  A property
 * that fails calls fuzz_fail(), which prints what broke and aborts, so
 * libFuzzer records the input as a crash.
 */
#ifndef PMOPT_FUZZ_UTIL_H
#define PMOPT_FUZZ_UTIL_H

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#define FUZZ_PATH_LEN 256

static inline void fuzz_fail(const char *what, const char *detail)
{
    fprintf(stderr, "fuzz property failed: %s: %s\n", what, detail != NULL ? detail : "");
    abort();
}

/* Scratch path for 'tag' with extension 'ext' (".ini", ".csv"). */
static inline void fuzz_scratch_path(char *path, size_t cap, const char *tag, const char *ext)
{
    struct stat st;
    const char *dir = stat("/dev/shm", &st) == 0 && S_ISDIR(st.st_mode) ? "/dev/shm" : "/tmp";
    snprintf(path, cap, "%s/pmopt_fuzz_%s_%ld%s", dir, tag, (long)getpid(), ext);
}

/* Writes data[0..size) to 'path'; false on any I/O failure (the input is
 * then skipped: a full disk is no finding). */
static inline int fuzz_write_file(const char *path, const uint8_t *data, size_t size)
{
    FILE *fp = fopen(path, "wb");
    if (fp == NULL) {
        return 0;
    }
    size_t put = size > 0 ? fwrite(data, 1, size, fp) : 0;
    int ok = put == size;
    ok = fclose(fp) == 0 && ok;
    return ok;
}

/* A NUL-terminated copy of the input (the caller frees it); NULL on OOM. */
static inline char *fuzz_cstring(const uint8_t *data, size_t size)
{
    char *s = malloc(size + 1);
    if (s != NULL) {
        if (size > 0) {
            memcpy(s, data, size);
        }
        s[size] = '\0';
    }
    return s;
}

/* An error message must be one line starting "NAME:LINE: ". */
static inline void fuzz_check_message(const char *msg, const char *name)
{
    size_t n = strlen(name);
    if (strncmp(msg, name, n) != 0 || msg[n] != ':') {
        fuzz_fail("message does not start with the file name", msg);
    }
    const char *p = msg + n + 1;
    if (*p < '0' || *p > '9') {
        fuzz_fail("message has no line number", msg);
    }
    while (*p >= '0' && *p <= '9') {
        ++p;
    }
    if (p[0] != ':' || p[1] != ' ') {
        fuzz_fail("line number not followed by ': '", msg);
    }
    if (strchr(msg, '\n') != NULL) {
        fuzz_fail("message spans lines", msg);
    }
}

#endif /* PMOPT_FUZZ_UTIL_H */
