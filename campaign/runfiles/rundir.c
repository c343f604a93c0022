/*
 * rundir.c -- the run directory's lock, temporaries and config copy
 * (rundir.h).
 */
#define _POSIX_C_SOURCE 200809L
#include "rundir.h"

#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "pmo_io.h"

/* The files a campaign names in RUN (plots with every suffix it writes). */
static const char *const rundir_names[] = {
    "manifest.ini",    "config.ini",      "checkpoint",     "front.csv",     "convergence.csv",
    "report.md",       "front.gp",        "front.png",      "front.svg",     "convergence.gp",
    "convergence.png", "convergence.svg", "seeds.csv",      "front.log",     "convergence.log",
    "front.mat",       "convergence.mat"};

static bool is_our_temporary(const char *entry);

/* What a run killed before its manifest leaves: a new run may start there. */
static const char *const rundir_early[] = {"lock", "config.ini", "seeds.csv"};

bool rundir_path(char *buf, size_t n, const char *dir, const char *name)
{
    int w = snprintf(buf, n, "%s/%s", dir, name);
    return w >= 0 && (size_t)w < n;
}

static bool file_exists(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0;
}

bool rundir_holds_run(const char *dir)
{
    static const char *const marks[] = {"manifest.ini", "checkpoint", "front.csv"};
    for (size_t i = 0; i < sizeof marks / sizeof marks[0]; ++i) {
        char path[RUNDIR_PATH_LEN];
        if (rundir_path(path, sizeof path, dir, marks[i]) && file_exists(path)) {
            return true;
        }
    }
    return false;
}

pmo_status rundir_check_new(const char *dir, pmo_err *err)
{
    struct stat st;
    if (lstat(dir, &st) != 0) {
        return PMO_OK; /* created later */
    }
    if (!S_ISDIR(st.st_mode)) {
        return pmo_fail(err, PMO_ERR_ARG, "%s:0: exists and is not a directory (expected a new or "
                                          "empty directory for the run)",
                        dir);
    }
    DIR *d = opendir(dir);
    if (d == NULL) {
        return pmo_fail(err, PMO_ERR_ARG, "%s:0: cannot read the directory (expected a new or "
                                          "empty directory for the run)",
                        dir);
    }
    struct dirent *e;
    const char *first = NULL;
    char name[256] = "", any[256] = "";
    bool locked = false;
    while ((e = readdir(d)) != NULL) {
        if (strcmp(e->d_name, ".") == 0 || strcmp(e->d_name, "..") == 0) {
            continue;
        }
        bool early = is_our_temporary(e->d_name);
        for (size_t i = 0; i < sizeof rundir_early / sizeof rundir_early[0]; ++i) {
            early = early || strcmp(e->d_name, rundir_early[i]) == 0;
        }
        locked = locked || strcmp(e->d_name, "lock") == 0;
        if (any[0] == '\0') {
            snprintf(any, sizeof any, "%s", e->d_name);
        }
        if (!early && first == NULL) {
            snprintf(name, sizeof name, "%s", e->d_name);
            first = name;
        }
    }
    closedir(d);
    /* a run killed before its manifest (its lock, config copy and seeds)
     * may start again; anything else is not known to be ours */
    if (first == NULL && any[0] != '\0' && !locked) {
        first = any;
    }
    if (first != NULL) {
        return pmo_fail(err, PMO_ERR_ARG,
                        "%s:0: holds '%s' and is not a run (expected a new or empty directory; "
                        "pmopt writes nothing into a directory it did not make)",
                        dir, first);
    }
    return PMO_OK;
}

pmo_status rundir_lock(const char *dir, int *fd_out, pmo_err *err)
{
    char path[RUNDIR_PATH_LEN];
    if (!rundir_path(path, sizeof path, dir, "lock")) {
        return pmo_fail(err, PMO_ERR_ARG, "%.200s...: path too long", dir);
    }
    int fd = open(path, O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd < 0) {
        return pmo_fail(err, PMO_ERR_IO, "%s:0: cannot open: %s (expected a writable run "
                                         "directory)",
                        path, strerror(errno));
    }
    struct flock fl;
    memset(&fl, 0, sizeof fl);
    fl.l_type = F_WRLCK;
    fl.l_whence = SEEK_SET;
    if (fcntl(fd, F_SETLK, &fl) != 0) {
        long holder = -1;
        memset(&fl, 0, sizeof fl);
        fl.l_type = F_WRLCK;
        fl.l_whence = SEEK_SET;
        if (fcntl(fd, F_GETLK, &fl) == 0 && fl.l_type != F_UNLCK) {
            holder = (long)fl.l_pid;
        }
        close(fd);
        return pmo_fail(err, PMO_ERR_ARG, "%s:0: the run is in use by pmopt process %ld (expected "
                                          "it to have ended: wait for it, or stop it first)",
                        path, holder);
    }
    *fd_out = fd;
    return PMO_OK;
}

void rundir_unlock(int fd)
{
    if (fd >= 0) {
        close(fd);
    }
}

/* "NAME.tmp.DIGITS" for one of the run's names. */
static bool is_our_temporary(const char *entry)
{
    for (size_t i = 0; i < sizeof rundir_names / sizeof rundir_names[0]; ++i) {
        size_t n = strlen(rundir_names[i]);
        if (strncmp(entry, rundir_names[i], n) != 0 || strncmp(entry + n, ".tmp.", 5) != 0) {
            continue;
        }
        /* NAME.tmp.PID, NAME.tmp.PID.K (pmo_atomic_open), NAME.gp.tmp.PID (a
         * plot's render script) */
        const char *d = entry + n + 5;
        if (*d < '0' || *d > '9') {
            return false;
        }
        int dots = 0;
        for (; *d != '\0'; ++d) {
            if (*d == '.' && dots == 0 && d[1] >= '0' && d[1] <= '9') {
                ++dots;
            } else if (*d < '0' || *d > '9') {
                return false;
            }
        }
        return true;
    }
    return false;
}

size_t rundir_remove_temporaries(const char *dir)
{
    DIR *d = opendir(dir);
    if (d == NULL) {
        return 0;
    }
    size_t removed = 0;
    struct dirent *e;
    while ((e = readdir(d)) != NULL) {
        char path[RUNDIR_PATH_LEN];
        if (is_our_temporary(e->d_name) && rundir_path(path, sizeof path, dir, e->d_name) &&
            unlink(path) == 0) {
            ++removed;
        }
    }
    closedir(d);
    return removed;
}

pmo_status rundir_copy_file(const char *from, const char *to, pmo_err *err)
{
    FILE *in = NULL;
    pmo_status ist = pmo_open_input(from, "a readable file", &in, err);
    if (ist != PMO_OK) {
        return pmo_as_input_error(ist, err);
    }
    pmo_atomic_file f;
    pmo_status st = pmo_atomic_open(&f, to, err);
    if (st == PMO_OK) {
        char buf[8192];
        size_t n;
        bool ok = true;
        while (ok && (n = fread(buf, 1, sizeof buf, in)) > 0) {
            ok = fwrite(buf, 1, n, f.fp) == n;
        }
        if (!ok || ferror(in)) {
            pmo_atomic_abort(&f);
            st = pmo_fail(err, PMO_ERR_IO, "%s: copy from %s failed", to, from);
        } else {
            st = pmo_atomic_commit(&f, err);
        }
    }
    fclose(in);
    return st;
}
