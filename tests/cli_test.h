/*
 * cli_test.h -- helpers shared by the tests that run the pmopt program:
 * run it with stdout, stderr and the exit status captured, read a file, find
 * a key=value in its output.  Header-only (static inline) so that every test
 * program stays one .c file; include it after <cmocka.h>.
 */
#ifndef PMOPT_CLI_TEST_H
#define PMOPT_CLI_TEST_H

#include <math.h>
#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>

#define CLI_TEST_OUT_CAP 65536

typedef struct run_result {
    int rc;
    char out[CLI_TEST_OUT_CAP];
    char err[CLI_TEST_OUT_CAP];
} run_result;

/* The program under test: $PMOPT, else build/pmopt. */
static inline const char *pmopt_path(void)
{
    const char *p = getenv("PMOPT");
    return p != NULL && p[0] != '\0' ? p : "build/pmopt";
}

/* The file's text, cut at cap - 1 bytes; "" when it cannot be read. */
static inline void read_all(const char *path, char *buf, size_t cap)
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

static inline bool exists(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0;
}

/* Runs "ENV $PMOPT ARGS" with stdout, stderr and the status captured in
 * files under 'scratch_dir'. */
static inline void run_pmopt_in(const char *scratch_dir, const char *env, const char *args,
                                run_result *r)
{
    char out_path[600], err_path[600], rc_path[600], cmd[4096];
    snprintf(out_path, sizeof out_path, "%s/cmd.out", scratch_dir);
    snprintf(err_path, sizeof err_path, "%s/cmd.err", scratch_dir);
    snprintf(rc_path, sizeof rc_path, "%s/cmd.rc", scratch_dir);
    snprintf(cmd, sizeof cmd, "%s \"%s\" %s >\"%s\" 2>\"%s\"; echo $? >\"%s\"", env, pmopt_path(),
             args, out_path, err_path, rc_path);
    assert_int_not_equal(system(cmd), -1);
    char rc_text[32];
    read_all(rc_path, rc_text, sizeof rc_text);
    r->rc = -1;
    assert_int_equal(sscanf(rc_text, "%d", &r->rc), 1);
    read_all(out_path, r->out, sizeof r->out);
    read_all(err_path, r->err, sizeof r->err);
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

static inline size_t count_lines(const char *s)
{
    size_t n = 0;
    for (; *s != '\0'; ++s) {
        n += *s == '\n';
    }
    return n;
}

/* A fresh scratch directory "$BUILD/NAME.TAG" (TAG from the stack address
 * and the time, so that concurrent runs differ); 0 on success. */
static inline int scratch_dir_create(char *dir, size_t cap, const char *name)
{
    const char *build = getenv("BUILD");
    int here = 0;
    unsigned long tag = (unsigned long)(uintptr_t)&here ^ (unsigned long)time(NULL);
    snprintf(dir, cap, "%s/%s.%lx", build != NULL && build[0] ? build : "build", name, tag);
    char cmd[1200];
    snprintf(cmd, sizeof cmd, "rm -rf %s && mkdir -p %s", dir, dir);
    return system(cmd) == 0 ? 0 : -1;
}

static inline int scratch_dir_remove(const char *dir)
{
    char cmd[700];
    snprintf(cmd, sizeof cmd, "rm -rf %s", dir);
    return system(cmd) == 0 ? 0 : -1;
}

#endif /* PMOPT_CLI_TEST_H */
