/*
 * plot.c -- gnuplot scripts and their execution (see plot.h).  gnuplot runs
 * as a child process with the output directory as its working directory, so
 * scripts use plain file names and can be re-run by hand from that directory.
 */
#define _POSIX_C_SOURCE 200809L
#include "plot.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <fcntl.h>
#include <unistd.h>

#include "pmo_io.h"
#include "pmo_util.h"

bool pmopt_gnuplot_available(void)
{
    int rc = system("command -v gnuplot >/dev/null 2>&1");
    return rc != -1 && WIFEXITED(rc) && WEXITSTATUS(rc) == 0;
}

static bool file_exists(const char *dir, const char *name)
{
    char path[1200];
    struct stat st;
    snprintf(path, sizeof path, "%s/%s", dir, name);
    return stat(path, &st) == 0 && S_ISREG(st.st_mode);
}

#define PLOT_MAX_OUTPUTS 8

/* The render copy of 'script': every "set output 'X'" (or "X") writes to
 * "X.tmp.PID" instead, X noted in 'outs'.  Returns the number of outputs,
 * or -1 when the copy does not fit. */
static int render_script(const char *script, long pid, char *out, size_t cap,
                         char outs[PLOT_MAX_OUTPUTS][256])
{
    size_t w = 0;
    int n = 0;
    const char *p = script;
    while (*p != '\0') {
        const char *nl = strchr(p, '\n');
        size_t len = nl != NULL ? (size_t)(nl - p) : strlen(p);
        const char *key = "set output ";
        size_t kl = strlen(key);
        char q = len > kl ? p[kl] : '\0';
        const char *close = (q == '\'' || q == '"') && strncmp(p, key, kl) == 0
                                ? memchr(p + kl + 1, q, len - kl - 1)
                                : NULL;
        int m;
        if (close != NULL && n < PLOT_MAX_OUTPUTS && (size_t)(close - p - kl - 1) < 240) {
            int nm = (int)(close - p - kl - 1);
            snprintf(outs[n], 256, "%.*s", nm, p + kl + 1);
            m = snprintf(out + w, cap - w, "set output %c%s.tmp.%ld%c%.*s\n", q, outs[n], pid, q,
                         (int)(len - (size_t)(close - p) - 1), close + 1);
            ++n;
        } else {
            m = snprintf(out + w, cap - w, "%.*s\n", (int)len, p);
        }
        if (m < 0 || (size_t)m >= cap - w) {
            return -1;
        }
        w += (size_t)m;
        p += len + (nl != NULL ? 1 : 0);
    }
    return n;
}

bool pmopt_gnuplot(const char *dir, const char *name, const char *script, pmo_err *note)
{
    char path[1200];
    snprintf(path, sizeof path, "%s/%s.gp", dir, name);
    pmo_atomic_file f;
    pmo_err err;
    if (pmo_atomic_open(&f, path, &err) != PMO_OK) {
        pmo_fail(note, PMO_ERR_IO, "plot %s: %s", name, err.msg);
        return false;
    }
    fputs(script, f.fp);
    if (pmo_atomic_commit(&f, &err) != PMO_OK) {
        pmo_fail(note, PMO_ERR_IO, "plot %s: %s", name, err.msg);
        return false;
    }
    if (!pmopt_gnuplot_available()) {
        pmo_fail(note, PMO_ERR_IO, "plot %s: gnuplot not found, wrote %s only", name, path);
        return false;
    }
    /* gnuplot renders to temporary names (and its log too); they become the
     * real ones only when it succeeded, so that a failure or a full disk never
     * leaves a truncated picture under a final name */
    const long pid = (long)getpid();
    size_t cap = strlen(script) + 64 * PLOT_MAX_OUTPUTS + 64;
    char *render = malloc(cap);
    char outs[PLOT_MAX_OUTPUTS][256];
    int n_out = render != NULL ? render_script(script, pid, render, cap, outs) : -1;
    char run_name[320], log_tmp[330], log_name[310];
    snprintf(run_name, sizeof run_name, "%s.gp.tmp.%ld", name, pid);
    snprintf(log_name, sizeof log_name, "%s.log", name);
    snprintf(log_tmp, sizeof log_tmp, "%s.log.tmp.%ld", name, pid);
    char run_path[1600];
    snprintf(run_path, sizeof run_path, "%s/%s", dir, run_name);
    bool ok = n_out >= 0;
    if (ok) {
        FILE *fp = fopen(run_path, "wx");
        ok = fp != NULL && fputs(render, fp) >= 0;
        ok = fp != NULL && fclose(fp) == 0 && ok;
    }
    free(render);
    if (!ok) {
        unlink(run_path);
        pmo_fail(note, PMO_ERR_IO, "plot %s: cannot write its render script in %s", name, dir);
        return false;
    }
    pid_t child = fork();
    if (child < 0) {
        unlink(run_path);
        pmo_fail(note, PMO_ERR_IO, "plot %s: cannot start gnuplot", name);
        return false;
    }
    if (child == 0) {
        if (chdir(dir) != 0) {
            _exit(127);
        }
        /* gnuplot's own warnings (e.g. an empty axis range) go to NAME.log
         * next to the script, not into the command's output */
        int fd = open(log_tmp, O_WRONLY | O_CREAT | O_TRUNC, 0644);
        if (fd >= 0) {
            dup2(fd, STDERR_FILENO);
            close(fd);
        }
        execlp("gnuplot", "gnuplot", run_name, (char *)NULL);
        _exit(127);
    }
    int status = 0;
    bool ran = waitpid(child, &status, 0) >= 0 && WIFEXITED(status) && WEXITSTATUS(status) == 0;
    unlink(run_path);
    char from[1700], to[1700];
    for (int k = 0; k < n_out; ++k) {
        snprintf(from, sizeof from, "%s/%.255s.tmp.%ld", dir, outs[k], pid);
        struct stat st;
        /* an empty picture is a failure too (gnuplot may exit 0 after a
         * warning that left nothing drawn) */
        ran = ran && stat(from, &st) == 0 && S_ISREG(st.st_mode) && st.st_size > 0;
    }
    for (int k = 0; k < n_out; ++k) {
        snprintf(from, sizeof from, "%s/%.255s.tmp.%ld", dir, outs[k], pid);
        snprintf(to, sizeof to, "%s/%.255s", dir, outs[k]);
        if (!ran || pmo_output_check(to, &err) != PMO_OK || rename(from, to) != 0) {
            unlink(from);
            ran = false;
        }
    }
    snprintf(from, sizeof from, "%s/%s", dir, log_tmp);
    snprintf(to, sizeof to, "%s/%s", dir, log_name);
    if (pmo_output_check(to, &err) != PMO_OK || rename(from, to) != 0) {
        unlink(from);
    }
    if (!ran) {
        pmo_fail(note, PMO_ERR_IO, "plot %s: gnuplot failed on %s (see %s/%s.log)", name, path,
                 dir, name);
        return false;
    }
    return true;
}

/* One plot per CSV: the columns named in 'using' come from the check's trace. */
typedef struct verify_plot {
    const char *csv;
    const char *name;
    const char *script;
} verify_plot;

static const verify_plot verify_plots[] = {
    {"battery_pulse.csv", "fig09_battery_voltage",
     "set terminal pngcairo size 1000,600\nset output 'fig09_battery_voltage.png'\n"
     "set datafile separator ','\nset key autotitle columnhead\nset grid\n"
     "set xlabel 'time [h]'\nset ylabel 'battery voltage [V]'\n"
     "plot 'battery_pulse.csv' using ($1/3600):3 with lines lw 2 title 'U_{bat}'\n"},
    {"battery_pulse.csv", "fig10_battery_soc",
     "set terminal pngcairo size 1000,600\nset output 'fig10_battery_soc.png'\n"
     "set datafile separator ','\nset grid\nset xlabel 'time [h]'\nset ylabel 'SoC [-]'\n"
     "plot 'battery_pulse.csv' using ($1/3600):4 with lines lw 2 title 'SoC_b'\n"},
    {"supercap_charge.csv", "fig11_supercap_voltage",
     "set terminal pngcairo size 1000,600\nset output 'fig11_supercap_voltage.png'\n"
     "set datafile separator ','\nset grid\nset xlabel 'time [s]'\nset ylabel 'module voltage [V]'\n"
     "plot 'supercap_charge.csv' using 1:3 with lines lw 2 title 'U_{SC}'\n"},
    {"dcdc_step.csv", "fig12_dcdc_bus_voltage",
     "set terminal pngcairo size 1000,600\nset output 'fig12_dcdc_bus_voltage.png'\n"
     "set datafile separator ','\nset grid\nset xlabel 'time [s]'\nset ylabel 'bus voltage -U_{C2} [V]'\n"
     "plot 'dcdc_step.csv' using 1:3 with lines lw 2 title 'output voltage'\n"},
    {"dcdc_step.csv", "fig13_dcdc_source_current",
     "set terminal pngcairo size 1000,600\nset output 'fig13_dcdc_source_current.png'\n"
     "set datafile separator ','\nset grid\nset xlabel 'time [s]'\nset ylabel 'I_{L1} [A]'\n"
     "plot 'dcdc_step.csv' using 1:4 with lines lw 2 title 'source current'\n"},
};

bool pmopt_plot_verify(const char *dir, pmo_err *note)
{
    bool all = true;
    for (size_t i = 0; i < sizeof verify_plots / sizeof verify_plots[0]; ++i) {
        if (file_exists(dir, verify_plots[i].csv)) {
            all = pmopt_gnuplot(dir, verify_plots[i].name, verify_plots[i].script, note) && all;
        }
    }
    return all;
}

bool pmopt_gnuplot_png_svg(const char *dir, const char *name, int width, int height,
                           const char *body, pmo_err *note)
{
    size_t cap = 2 * strlen(body) + 512;
    char *script = malloc(cap);
    if (script == NULL) {
        return false;
    }
    size_t len = 0;
    bool ok = pmo_appendf(script, cap, &len,
                            "# %s: written by pmopt; re-run with 'gnuplot %s.gp' in this "
                            "directory\nset datafile separator ','\n"
                            "set terminal pngcairo size %d,%d\nset output '%s.png'\n%s"
                            "set terminal svg size %d,%d dynamic enhanced\nset output '%s.svg'\n"
                            "%sunset output\n",
                            name, name, width, height, name, body, width, height, name, body);
    bool made = ok && pmopt_gnuplot(dir, name, script, note);
    free(script);
    return made;
}
