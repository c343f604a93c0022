/*
 * test_util.h -- the helpers every test program shares, written once:
 * where the program under test and the build directory are, running shell
 * commands and the pmopt program with stdout, stderr and the exit status
 * captured, reading and writing whole files, scratch directories, the
 * one-line error shape, and whether an external tool is installed (tests
 * that need one call cmocka's skip() when it is not).
 *
 * Header-only (static inline) so that every test program stays one .c
 * file; include it after <cmocka.h>.  Test code, not library code: it
 * prints and asserts.
 */
#ifndef PMOPT_TEST_UTIL_H
#define PMOPT_TEST_UTIL_H

#include <math.h>
#include <stdarg.h>
#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>

#define TEST_OUT_CAP 65536

/* The flags a generated header must compile with: the host's strictest C99,
 * and the same for the Cortex-M4F target. */
#define STRICT_FLAGS                                                                        \
    "-std=c99 -pedantic -Wall -Wextra -Werror -Wconversion -Wdouble-promotion -Wshadow "   \
    "-Wundef -Wstrict-prototypes -Wmissing-prototypes -Wcast-qual -Wwrite-strings -O2"
#define ARM_FLAGS                                                                           \
    "-mcpu=cortex-m4 -mthumb -mfloat-abi=hard -mfpu=fpv4-sp-d16 -std=c99 -pedantic "       \
    "-Werror -Wall -Wextra -Wconversion -Wdouble-promotion -Wshadow -Wundef -O2"

/* The program under test: $PMOPT, else build/pmopt. */
static inline const char *pmopt(void)
{
    const char *p = getenv("PMOPT");
    return p != NULL && p[0] != '\0' ? p : "build/pmopt";
}

/* The build directory: $BUILD, else build. */
static inline const char *build_dir(void)
{
    const char *b = getenv("BUILD");
    return b != NULL && b[0] != '\0' ? b : "build";
}

/* Runs the formatted shell command; its exit status, or -1 when it did not
 * exit normally (a signal) or could not run. */
#if defined(__GNUC__)
__attribute__((format(printf, 1, 2)))
#endif
static inline int sh(const char *fmt, ...)
{
    char cmd[8192];
    va_list ap;
    va_start(ap, fmt);
    int n = vsnprintf(cmd, sizeof cmd, fmt, ap);
    va_end(ap);
    assert_true(n > 0 && (size_t)n < sizeof cmd);
    fflush(stdout);
    int r = system(cmd);
    if (r == -1 || !WIFEXITED(r)) {
        return -1;
    }
    return WEXITSTATUS(r);
}

/* The file's text into 'buf', cut at cap - 1 bytes; "" when it cannot be
 * read. */
static inline void read_into(const char *path, char *buf, size_t cap)
{
    buf[0] = '\0';
    FILE *fp = fopen(path, "rb");
    if (fp == NULL) {
        return;
    }
    size_t n = fread(buf, 1, cap - 1, fp);
    buf[n] = '\0';
    fclose(fp);
}

/* The whole file in a new NUL-terminated buffer (the caller frees it),
 * '*len' bytes (may be NULL); NULL when it cannot be read. */
static inline char *read_text(const char *path, size_t *len)
{
    FILE *fp = fopen(path, "rb");
    if (fp == NULL) {
        return NULL;
    }
    size_t cap = 4096, n = 0;
    char *buf = malloc(cap);
    size_t got;
    while (buf != NULL && (got = fread(buf + n, 1, cap - n - 1, fp)) > 0) {
        n += got;
        if (cap - n - 1 == 0) {
            char *bigger = realloc(buf, 2 * cap);
            if (bigger == NULL) {
                free(buf);
                buf = NULL;
                break;
            }
            buf = bigger;
            cap *= 2;
        }
    }
    fclose(fp);
    if (buf != NULL) {
        buf[n] = '\0';
        if (len != NULL) {
            *len = n;
        }
    }
    return buf;
}

/* Writes 'text' to 'path' (asserts success). */
static inline void write_text(const char *path, const char *text)
{
    FILE *fp = fopen(path, "wb");
    assert_non_null(fp);
    fputs(text, fp);
    assert_int_equal(fclose(fp), 0);
}

/* true when both files can be read and hold the same bytes. */
static inline bool same_file(const char *a, const char *b)
{
    size_t la = 0, lb = 0;
    char *x = read_text(a, &la);
    char *y = read_text(b, &lb);
    bool same = x != NULL && y != NULL && la == lb && memcmp(x, y, la) == 0;
    free(x);
    free(y);
    return same;
}

static inline bool exists(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0;
}

static inline size_t count_lines(const char *s)
{
    size_t n = 0;
    for (; *s != '\0'; ++s) {
        n += *s == '\n';
    }
    return n;
}

/* One line that reads "FILE:LINE: ..." (LINE digits) or starts with
 * 'prefix' (e.g. "pmopt pick: "; NULL: no such form). */
static inline bool one_line_shape(const char *msg, const char *prefix)
{
    const char *nl = strchr(msg, '\n');
    if (nl == NULL || nl[1] != '\0') {
        return false;
    }
    if (prefix != NULL && strncmp(msg, prefix, strlen(prefix)) == 0) {
        return true;
    }
    const char *c = strchr(msg, ':');
    if (c == NULL || c == msg || c[1] < '0' || c[1] > '9') {
        return false;
    }
    const char *d = c + 1;
    while (*d >= '0' && *d <= '9') {
        ++d;
    }
    return d[0] == ':' && d[1] == ' ';
}

/* true when 'tool' is a program on $PATH. */
static inline bool have_tool(const char *tool)
{
    return sh("command -v '%s' >/dev/null 2>&1", tool) == 0;
}

typedef struct run_result {
    int rc;
    char out[TEST_OUT_CAP];
    char err[TEST_OUT_CAP];
} run_result;

/* Runs "ENV $PMOPT ARGS" with stdout, stderr and the status captured in
 * files under 'scratch_dir'. */
static inline void run_pmopt_in(const char *scratch_dir, const char *env, const char *args,
                                run_result *r)
{
    char out_path[1200], err_path[1200];
    snprintf(out_path, sizeof out_path, "%s/cmd.out", scratch_dir);
    snprintf(err_path, sizeof err_path, "%s/cmd.err", scratch_dir);
    r->rc = sh("%s \"%s\" %s >\"%s\" 2>\"%s\"", env, pmopt(), args, out_path, err_path);
    assert_true(r->rc >= 0);
    read_into(out_path, r->out, sizeof r->out);
    read_into(err_path, r->err, sizeof r->err);
}

/* The number after "KEY=" at the start of a line of 'out'; NaN if absent. */
static inline double value_of(const char *out, const char *key)
{
    size_t kl = strlen(key);
    for (const char *p = out; p != NULL && *p != '\0';) {
        if (strncmp(p, key, kl) == 0 && p[kl] == '=') {
            return strtod(p + kl + 1, NULL);
        }
        p = strchr(p, '\n');
        if (p != NULL) {
            ++p;
        }
    }
    return NAN;
}

/* A fresh scratch directory "$BUILD/NAME.TAG" (TAG from the stack address
 * and the time, so that concurrent runs differ); 0 on success. */
static inline int scratch_dir_create(char *dir, size_t cap, const char *name)
{
    int here = 0;
    unsigned long tag = (unsigned long)(uintptr_t)&here ^ (unsigned long)time(NULL);
    snprintf(dir, cap, "%s/%s.%lx", build_dir(), name, tag);
    return sh("rm -rf '%s' && mkdir -p '%s'", dir, dir) == 0 ? 0 : -1;
}

static inline int scratch_dir_remove(const char *dir)
{
    return sh("rm -rf '%s'", dir) == 0 ? 0 : -1;
}

/* Compiles a test harness ('args': its -D options and source files) with
 * $PMOPT_CFLAGS (default -O2) against the library of the build under test
 * into 'exe'; the exit status of the compiler. */
static inline int link_harness(const char *args, const char *exe)
{
    const char *cflags = getenv("PMOPT_CFLAGS");
    return sh("cc -std=c11 %s -fopenmp -I. -Icommon -Iplant -Icontroller -Insga2 -Icodegen "
              "-Ibaselines -Icampaign/config -Icampaign/runfiles -Icampaign/sim "
              "-Icampaign/report -Icampaign/workflows %s %s/libpmopt.a -lsundials_cvode "
              "-lsundials_nvecserial -lsundials_sunmatrixdense -lsundials_sunlinsoldense -linih "
              "-lzip -lmatio -lm -o '%s'",
              cflags != NULL ? cflags : "-O2", args, build_dir(), exe);
}

#endif /* PMOPT_TEST_UTIL_H */
