/*
 * fmu_build.c -- staging directory and compiler run of an FMU build
 * (fmu_build.h).  POSIX (mkdtemp, fork/exec, waitpid, directory reading):
 * the one file of the workflow that needs it.
 */
#define _POSIX_C_SOURCE 200809L

#include "fmu_build.h"

#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include "pmo_io.h"

static int is_executable_file(const char *path)
{
    struct stat sb;
    return stat(path, &sb) == 0 && S_ISREG(sb.st_mode) && access(path, X_OK) == 0;
}

pmo_status fmu_find_compiler(char *path, size_t n, pmo_err *err)
{
    const char *cc = getenv("CC");
    const char *from = "CC";
    if (cc == NULL || cc[0] == '\0') {
        cc = "cc";
        from = "the default";
    }
    if (strchr(cc, '/') != NULL) {
        if (is_executable_file(cc) && strlen(cc) < n) {
            snprintf(path, n, "%s", cc);
            return PMO_OK;
        }
        return pmo_fail(err, PMO_ERR_ARG, "no C compiler: %s '%s' is not an executable file "
                                          "(expected CC to name a C99 compiler, e.g. cc or "
                                          "/usr/bin/gcc)",
                        from, cc);
    }
    const char *dirs = getenv("PATH");
    if (dirs == NULL || dirs[0] == '\0') {
        dirs = "/usr/bin:/bin";
    }
    const char *p = dirs;
    while (*p != '\0') {
        const char *end = strchr(p, ':');
        size_t len = end != NULL ? (size_t)(end - p) : strlen(p);
        char cand[FMU_PATH_MAX];
        int w = snprintf(cand, sizeof cand, "%.*s/%s", (int)len, len > 0 ? p : ".", cc);
        if (w > 0 && (size_t)w < sizeof cand && (size_t)w < n && is_executable_file(cand)) {
            snprintf(path, n, "%s", cand);
            return PMO_OK;
        }
        p += len;
        if (*p == ':') {
            ++p;
        }
    }
    return pmo_fail(err, PMO_ERR_ARG, "no C compiler: %s '%s' is not in PATH (expected a C99 "
                                      "compiler: install gcc, or set CC to one)",
                    from, cc);
}

pmo_status fmu_stage_create(char *dir, size_t n, pmo_err *err)
{
    const char *tmp = getenv("TMPDIR");
    if (tmp == NULL || tmp[0] == '\0') {
        tmp = "/tmp";
    }
    int w = snprintf(dir, n, "%s/pmopt-fmu.XXXXXX", tmp);
    if (w < 0 || (size_t)w >= n) {
        return pmo_fail(err, PMO_ERR_ARG, "TMPDIR '%s' is too long (expected a shorter path)", tmp);
    }
    if (mkdtemp(dir) == NULL) {
        int e = errno;
        return pmo_fail(err, pmo_path_error_status(e), "%s:0: cannot create a build directory: "
                                                       "%s (expected a writable TMPDIR)",
                        tmp, strerror(e));
    }
    return PMO_OK;
}

pmo_status fmu_stage_mkdir(const char *dir, const char *rel, pmo_err *err)
{
    char path[FMU_PATH_MAX];
    snprintf(path, sizeof path, "%s/%s", dir, rel);
    if (mkdir(path, 0700) != 0) {
        int e = errno;
        return pmo_fail(err, PMO_ERR_IO, "%s:0: cannot create: %s", path, strerror(e));
    }
    return PMO_OK;
}

pmo_status fmu_stage_write(const char *dir, const char *rel, const void *data, size_t len,
                           pmo_err *err)
{
    char path[FMU_PATH_MAX];
    snprintf(path, sizeof path, "%s/%s", dir, rel);
    FILE *fp = fopen(path, "wbx");
    if (fp == NULL) {
        int e = errno;
        return pmo_fail(err, PMO_ERR_IO, "%s:0: cannot write: %s", path, strerror(e));
    }
    bool ok = fwrite(data, 1, len, fp) == len;
    ok = fclose(fp) == 0 && ok;
    return ok ? PMO_OK : pmo_fail(err, PMO_ERR_IO, "%s:0: write failed", path);
}

static void remove_tree(const char *path, int depth)
{
    DIR *d = depth > 0 ? opendir(path) : NULL;
    if (d != NULL) {
        struct dirent *e;
        while ((e = readdir(d)) != NULL) {
            if (strcmp(e->d_name, ".") == 0 || strcmp(e->d_name, "..") == 0) {
                continue;
            }
            char sub[FMU_PATH_MAX];
            snprintf(sub, sizeof sub, "%s/%s", path, e->d_name);
            struct stat sb;
            if (lstat(sub, &sb) == 0 && S_ISDIR(sb.st_mode)) {
                remove_tree(sub, depth - 1);
            } else {
                (void)unlink(sub);
            }
        }
        closedir(d);
    }
    (void)rmdir(path);
}

void fmu_stage_remove(const char *dir)
{
    if (dir != NULL && dir[0] != '\0') {
        remove_tree(dir, 4);
    }
}

/* The first line of the file 'path' into 'line' ("" when there is none). */
static void first_line(const char *path, char *line, size_t n)
{
    line[0] = '\0';
    FILE *fp = fopen(path, "r");
    if (fp == NULL) {
        return;
    }
    if (fgets(line, (int)n, fp) != NULL) {
        line[strcspn(line, "\r\n")] = '\0';
    }
    fclose(fp);
}

pmo_status fmu_run(const char *cwd, char *const argv[], const char *log_path, pmo_err *err)
{
    int log_fd = open(log_path, O_WRONLY | O_CREAT | O_EXCL, 0600);
    if (log_fd < 0) {
        int e = errno;
        return pmo_fail(err, PMO_ERR_IO, "%s:0: cannot create: %s", log_path, strerror(e));
    }
    pid_t pid = fork();
    if (pid < 0) {
        int e = errno;
        close(log_fd);
        return pmo_fail(err, PMO_ERR_IO, "cannot start %s: %s", argv[0], strerror(e));
    }
    if (pid == 0) {
        /* the child: only async-signal-safe calls until exec; _exit is the
         * child's end, not the library's */
        int null_fd = open("/dev/null", O_RDONLY);
        if (chdir(cwd) != 0 || null_fd < 0 || dup2(null_fd, 0) < 0 || dup2(log_fd, 1) < 0 ||
            dup2(log_fd, 2) < 0) {
            _exit(126);
        }
        execv(argv[0], argv);
        _exit(127);
    }
    close(log_fd);
    int status = 0;
    while (waitpid(pid, &status, 0) < 0) {
        if (errno != EINTR) {
            int e = errno;
            return pmo_fail(err, PMO_ERR_IO, "waiting for %s: %s", argv[0], strerror(e));
        }
    }
    if (WIFEXITED(status) && WEXITSTATUS(status) == 0) {
        return PMO_OK;
    }
    char line[512];
    first_line(log_path, line, sizeof line);
    if (WIFEXITED(status)) {
        return pmo_fail(err, PMO_ERR_IO, "%s failed (exit %d): %s", argv[0], WEXITSTATUS(status),
                        line[0] != '\0' ? line : "no message");
    }
    return pmo_fail(err, PMO_ERR_IO, "%s failed (signal %d)", argv[0],
                    WIFSIGNALED(status) ? WTERMSIG(status) : 0);
}
