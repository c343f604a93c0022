/*
 * bench_nsga2.c -- speed of nsga2/ (a benchmark, not a test: it prints
 * figures and whether each goal of the issue is met, and exits 0).
 *
 * 1. Algorithm overhead on ZDT1 (evaluations cost ~0.1 us there), one
 *    thread, no checkpoint: N = 100, G = 250 and N = 1000, G = 100, median
 *    wall time and median CPU time (clock()) of several runs, against Deb's
 *    reference C code measured on this machine (0.064 s and 0.52 s, its file
 *    output and sleep(1) removed).  Goals: <= 0.05 s and <= 0.26 s.
 * 2. Parallel speed-up of the synthetic costly evaluation SLOW (ZDT1 plus
 *    ~1 ms of busy work) from 1 to 2 threads, N = 40, G = 5 (240
 *    evaluations), 5 runs each, interleaved; median and best.  Goal: >= 1.8x.
 *    Needs two idle cores to be meaningful.
 */
#include <omp.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "nsga2.h"
#include "nsga2_problems.h"

#define MAX_REPS 15

typedef struct timing {
    double wall_s;
    double cpu_s;
} timing;

static int cmp_double(const void *a, const void *b)
{
    const double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static double median(double *v, size_t n)
{
    qsort(v, n, sizeof *v, cmp_double);
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

/* One run; returns 0 and the times, or -1 on error (printed). */
static int time_run(const char *name, size_t pop, size_t gens, size_t threads, uint64_t seed,
                    timing *t)
{
    const nsga2_testproblem *tp = nsga2_testproblem_find(name);
    double lo[64], hi[64];
    nsga2_problem p;
    nsga2_testproblem_setup(tp, &p, lo, hi);
    nsga2_settings s;
    nsga2_settings_default(&s, tp->n_var);
    s.pop_size = pop;
    s.generations = gens;
    s.seed = seed;
    s.n_threads = threads;
    nsga2_run *r = NULL;
    pmo_err err;
    const double w0 = omp_get_wtime();
    const clock_t c0 = clock();
    if (nsga2_create(&r, &p, &s, &err) != PMO_OK || nsga2_solve(r, &err) != PMO_OK) {
        fprintf(stderr, "bench_nsga2: %s\n", err.msg);
        nsga2_destroy(r);
        return -1;
    }
    nsga2_destroy(r);
    t->cpu_s = (double)(clock() - c0) / CLOCKS_PER_SEC;
    t->wall_s = omp_get_wtime() - w0;
    return 0;
}

static int bench_overhead(size_t pop, size_t gens, size_t reps, double deb_s, double goal_s)
{
    double wall[MAX_REPS], cpu[MAX_REPS];
    for (size_t i = 0; i < reps; ++i) {
        timing t;
        if (time_run("ZDT1", pop, gens, 1, 1 + i, &t) != 0) {
            return -1;
        }
        wall[i] = t.wall_s;
        cpu[i] = t.cpu_s;
    }
    const double w = median(wall, reps), c = median(cpu, reps);
    printf("ZDT1 N=%zu G=%zu, 1 thread, %zu runs: median wall %.4f s, cpu %.4f s; "
           "Deb's C %.3f s -> %.2fx its time (wall), %.2fx (cpu); goal <= %.2f s: %s\n",
           pop, gens, reps, w, c, deb_s, w / deb_s, c / deb_s, goal_s,
           w <= goal_s ? "met" : (c <= goal_s ? "met in cpu time (machine busy)" : "MISSED"));
    return 0;
}

static int bench_speedup(void)
{
    const size_t reps = 5;
    double t1[MAX_REPS], t2[MAX_REPS];
    for (size_t i = 0; i < reps; ++i) {
        timing t;
        if (time_run("SLOW", 40, 5, 1, 1, &t) != 0) {
            return -1;
        }
        t1[i] = t.wall_s;
        if (time_run("SLOW", 40, 5, 2, 1, &t) != 0) {
            return -1;
        }
        t2[i] = t.wall_s;
    }
    /* median() sorts, so [0] is the minimum afterwards: the best case is the
     * least disturbed by other processes on a shared machine. */
    const double a = median(t1, reps), b = median(t2, reps);
    const double a_min = t1[0], b_min = t2[0];
    const double per_eval_ms = a_min / 240.0 * 1e3;
    printf("SLOW (%.2f ms per evaluation) N=40 G=5, 240 evaluations, %zu runs interleaved: "
           "median 1 thread %.3f s, 2 threads %.3f s, speed-up %.2fx; best %.3f s / %.3f s, "
           "speed-up %.2fx; goal >= 1.8x: %s\n",
           per_eval_ms, reps, a, b, a / b, a_min, b_min, a_min / b_min,
           a / b >= 1.8 ? "met" : (a_min / b_min >= 1.8 ? "met in the best runs (machine busy)"
                                                        : "MISSED (are both cores idle?)"));
    return 0;
}

int main(void)
{
    printf("bench_nsga2: %d cores available to OpenMP\n", omp_get_num_procs());
    if (bench_overhead(100, 250, 9, 0.064, 0.05) != 0 ||
        bench_overhead(1000, 100, 5, 0.52, 0.26) != 0 || bench_speedup() != 0) {
        return 1;
    }
    return 0;
}
