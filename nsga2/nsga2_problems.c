/*
 * nsga2_problems.c -- the test problems of nsga2_problems.h.
 *
 * ZDT (n variables in [0,1] except ZDT4), f1 and g as follows, f2 = g h:
 *   ZDT1 n=30: f1 = x1, g = 1 + 9 sum_{i>=2} x_i/(n-1), h = 1 - sqrt(f1/g)
 *   ZDT2 n=30: as ZDT1 with h = 1 - (f1/g)^2
 *   ZDT3 n=30: as ZDT1 with h = 1 - sqrt(f1/g) - (f1/g) sin(10 pi f1)
 *   ZDT4 n=10: x1 in [0,1], x2..10 in [-5,5],
 *              g = 1 + 10(n-1) + sum_{i>=2} (x_i^2 - 10 cos(4 pi x_i)), h as ZDT1
 *   ZDT6 n=10: f1 = 1 - exp(-4 x1) sin^6(6 pi x1),
 *              g = 1 + 9 (sum_{i>=2} x_i/(n-1))^0.25, h = 1 - (f1/g)^2
 *   Fronts at g = 1: f2 = 1 - sqrt(f1) (ZDT1/4), 1 - f1^2 (ZDT2, ZDT6 with
 *   f1 in [0.2807753191, 1]), the non-dominated part of
 *   1 - sqrt(f1) - f1 sin(10 pi f1) (ZDT3).
 * DTLZ2, M = 3, n = 12, x in [0,1], g = sum_{i>=3} (x_i - 0.5)^2:
 *   f1 = (1+g) cos(x1 pi/2) cos(x2 pi/2), f2 = (1+g) cos(x1 pi/2) sin(x2 pi/2),
 *   f3 = (1+g) sin(x1 pi/2); front: the unit sphere in the positive octant.
 * CONSTR: x1 in [0.1, 1], x2 in [0, 5], f1 = x1, f2 = (1 + x2)/x1,
 *   g1 = 6 - (x2 + 9 x1) <= 0, g2 = 1 - (9 x1 - x2) <= 0.
 *   Front (derived: for fixed x1, f2 is smallest at the smallest feasible x2 =
 *   max(0, 6 - 9 x1), and g2 needs x1 >= 7/18 there):
 *   f2 = 7/f1 - 9 for f1 in [7/18, 2/3], f2 = 1/f1 for f1 in [2/3, 1].
 * Hypervolume of the true fronts, reference 1.0: ZDT1/4 2/3, ZDT2 1/3,
 *   ZDT3 1.044426 (numerical), ZDT6 (1 - a^3)/3 = 0.325955 with a = 0.2807753191,
 *   DTLZ2 1 - pi/6 (cube minus the octant of the unit ball).  CONSTR's front
 *   lies outside that box (f2 >= 1): NaN.
 */
#include <ctype.h>
#include <math.h>

#include "nsga2_problems.h"

#define PI 3.14159265358979323846
#define ZDT6_F1_MIN 0.2807753191
/* Iterations of the busy loop of SLOW: about 1 ms on a 3 GHz core (a chain
 * of dependent multiply-adds, ~4 cycles each). */
#define SLOW_SPIN 700000u

static double zdt_g_linear(const double *x, size_t n)
{
    double s = 0.0;
    for (size_t i = 1; i < n; ++i) {
        s += x[i];
    }
    return 1.0 + 9.0 * s / (double)(n - 1);
}

static int eval_zdt1(const double *x, double *f, double *g, size_t thread, void *user)
{
    (void)g, (void)thread, (void)user;
    const double gg = zdt_g_linear(x, 30);
    f[0] = x[0];
    f[1] = gg * (1.0 - sqrt(x[0] / gg));
    return 0;
}

static int eval_zdt2(const double *x, double *f, double *g, size_t thread, void *user)
{
    (void)g, (void)thread, (void)user;
    const double gg = zdt_g_linear(x, 30);
    const double r = x[0] / gg;
    f[0] = x[0];
    f[1] = gg * (1.0 - r * r);
    return 0;
}

static int eval_zdt3(const double *x, double *f, double *g, size_t thread, void *user)
{
    (void)g, (void)thread, (void)user;
    const double gg = zdt_g_linear(x, 30);
    const double r = x[0] / gg;
    f[0] = x[0];
    f[1] = gg * (1.0 - sqrt(r) - r * sin(10.0 * PI * x[0]));
    return 0;
}

static int eval_zdt4(const double *x, double *f, double *g, size_t thread, void *user)
{
    (void)g, (void)thread, (void)user;
    double s = 0.0;
    for (size_t i = 1; i < 10; ++i) {
        s += x[i] * x[i] - 10.0 * cos(4.0 * PI * x[i]);
    }
    const double gg = 1.0 + 10.0 * 9.0 + s;
    f[0] = x[0];
    f[1] = gg * (1.0 - sqrt(x[0] / gg));
    return 0;
}

static int eval_zdt6(const double *x, double *f, double *g, size_t thread, void *user)
{
    (void)g, (void)thread, (void)user;
    double s = 0.0;
    for (size_t i = 1; i < 10; ++i) {
        s += x[i];
    }
    const double gg = 1.0 + 9.0 * pow(s / 9.0, 0.25);
    const double sn = sin(6.0 * PI * x[0]);
    const double s2 = sn * sn;
    const double f1 = 1.0 - exp(-4.0 * x[0]) * s2 * s2 * s2;
    const double r = f1 / gg;
    f[0] = f1;
    f[1] = gg * (1.0 - r * r);
    return 0;
}

static int eval_dtlz2(const double *x, double *f, double *g, size_t thread, void *user)
{
    (void)g, (void)thread, (void)user;
    double gg = 0.0;
    for (size_t i = 2; i < 12; ++i) {
        gg += (x[i] - 0.5) * (x[i] - 0.5);
    }
    const double a = x[0] * PI / 2.0;
    const double b = x[1] * PI / 2.0;
    f[0] = (1.0 + gg) * cos(a) * cos(b);
    f[1] = (1.0 + gg) * cos(a) * sin(b);
    f[2] = (1.0 + gg) * sin(a);
    return 0;
}

static int eval_constr(const double *x, double *f, double *g, size_t thread, void *user)
{
    (void)thread, (void)user;
    f[0] = x[0];
    f[1] = (1.0 + x[1]) / x[0];
    g[0] = 6.0 - (x[1] + 9.0 * x[0]);
    g[1] = 1.0 - (9.0 * x[0] - x[1]);
    return 0;
}

static int eval_slow(const double *x, double *f, double *g, size_t thread, void *user)
{
    double acc = x[0];
    for (unsigned i = 0; i < SLOW_SPIN; ++i) {
        acc = acc * 0.9999999 + 1.0e-7 * (double)(i & 7u);
    }
    const int st = eval_zdt1(x, f, g, thread, user);
    /* 0 * acc is +0 for the finite positive 'acc', so f is exactly ZDT1's,
     * but the compiler must compute 'acc' (0 * Inf would be NaN). */
    f[1] += 0.0 * acc;
    return st;
}

static const nsga2_testproblem problems[] = {
    {"ZDT1", 30, 2, 0, eval_zdt1, 2.0 / 3.0},
    {"ZDT2", 30, 2, 0, eval_zdt2, 1.0 / 3.0},
    {"ZDT3", 30, 2, 0, eval_zdt3, 1.044426},
    {"ZDT4", 10, 2, 0, eval_zdt4, 2.0 / 3.0},
    {"ZDT6", 10, 2, 0, eval_zdt6, 0.325955},
    {"DTLZ2", 12, 3, 0, eval_dtlz2, 1.0 - PI / 6.0},
    {"CONSTR", 2, 2, 2, eval_constr, NAN},
    {"SLOW", 30, 2, 0, eval_slow, 2.0 / 3.0},
};

#define N_PROBLEMS (sizeof problems / sizeof problems[0])

static bool same_name(const char *a, const char *b)
{
    for (; *a != '\0' && *b != '\0'; ++a, ++b) {
        if (toupper((unsigned char)*a) != toupper((unsigned char)*b)) {
            return false;
        }
    }
    return *a == *b;
}

const nsga2_testproblem *nsga2_testproblem_find(const char *name)
{
    for (size_t i = 0; name != NULL && i < N_PROBLEMS; ++i) {
        if (same_name(name, problems[i].name)) {
            return &problems[i];
        }
    }
    return NULL;
}

size_t nsga2_testproblem_count(void)
{
    return N_PROBLEMS;
}

const nsga2_testproblem *nsga2_testproblem_at(size_t i)
{
    return i < N_PROBLEMS ? &problems[i] : NULL;
}

void nsga2_testproblem_bounds(const nsga2_testproblem *tp, double *lower, double *upper)
{
    for (size_t k = 0; k < tp->n_var; ++k) {
        lower[k] = 0.0;
        upper[k] = 1.0;
    }
    if (tp->eval == eval_zdt4) {
        for (size_t k = 1; k < tp->n_var; ++k) {
            lower[k] = -5.0;
            upper[k] = 5.0;
        }
    } else if (tp->eval == eval_constr) {
        lower[0] = 0.1;
        upper[1] = 5.0;
    }
}

void nsga2_testproblem_setup(const nsga2_testproblem *tp, nsga2_problem *p, double *lower,
                             double *upper)
{
    nsga2_testproblem_bounds(tp, lower, upper);
    p->n_var = tp->n_var;
    p->n_obj = tp->n_obj;
    p->n_con = tp->n_con;
    p->lower = lower;
    p->upper = upper;
    p->eval = tp->eval;
    p->user = NULL;
    p->name = tp->name;
}

size_t nsga2_testproblem_front(const nsga2_testproblem *tp, size_t n, double *front)
{
    if (n < 2) {
        return 0;
    }
    if (tp->eval == eval_dtlz2) {
        size_t k = 1;
        while ((k + 1) * (k + 1) <= n) {
            ++k;
        }
        size_t w = 0;
        for (size_t i = 0; i < k; ++i) {
            for (size_t j = 0; j < k; ++j) {
                const double a = (double)i / (double)(k - 1) * PI / 2.0;
                const double b = (double)j / (double)(k - 1) * PI / 2.0;
                front[3 * w] = cos(a) * cos(b);
                front[3 * w + 1] = cos(a) * sin(b);
                front[3 * w + 2] = sin(a);
                ++w;
            }
        }
        return w;
    }
    size_t w = 0;
    double best_f2 = INFINITY;
    for (size_t i = 0; i < n; ++i) {
        const double t = (double)i / (double)(n - 1);
        double f1, f2;
        if (tp->eval == eval_zdt2) {
            f1 = t;
            f2 = 1.0 - t * t;
        } else if (tp->eval == eval_zdt3) {
            f1 = t;
            f2 = 1.0 - sqrt(t) - t * sin(10.0 * PI * t);
        } else if (tp->eval == eval_zdt6) {
            f1 = ZDT6_F1_MIN + (1.0 - ZDT6_F1_MIN) * t;
            f2 = 1.0 - f1 * f1;
        } else if (tp->eval == eval_constr) {
            f1 = 7.0 / 18.0 + (1.0 - 7.0 / 18.0) * t;
            f2 = f1 <= 2.0 / 3.0 ? 7.0 / f1 - 9.0 : 1.0 / f1;
        } else {
            f1 = t;
            f2 = 1.0 - sqrt(t);
        }
        /* f1 increases: keep a point only if it improves f2 (non-dominated). */
        if (f2 < best_f2) {
            front[2 * w] = f1;
            front[2 * w + 1] = f2;
            best_f2 = f2;
            ++w;
        }
    }
    return w;
}
