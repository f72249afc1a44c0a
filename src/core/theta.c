/* The θg polynomial and its arc-length objective. */
#include <math.h>

#include "theta.h"

/* a1 = a2 = 0 and the conditions θ'(1) = θ''(1) = 0, θ(1) = θf fix a3..a5
 * once a6 is chosen (docs/method.md §4). */
sm_theta_poly sm_theta_g_coeffs(double a6, double theta_i, double theta_f)
{
    double d = theta_f - theta_i;
    sm_theta_poly p;
    p.a0 = theta_i;
    p.a6 = a6;
    p.a5 = -3.0 * a6 + 6.0 * d;
    p.a4 = (-9.0 * a6 - 5.0 * p.a5) / 2.0;
    p.a3 = d - a6 - p.a5 - p.a4;
    return p;
}

double sm_theta_g_eval(const sm_theta_poly *p, double r, double *d1, double *d2)
{
    double r2 = r * r;
    if (d1)
        *d1 = r2 * (3.0 * p->a3 + r * (4.0 * p->a4 + r * (5.0 * p->a5 + r * 6.0 * p->a6)));
    if (d2)
        *d2 = r * (6.0 * p->a3 + r * (12.0 * p->a4 + r * (20.0 * p->a5 + r * 30.0 * p->a6)));
    return p->a0 + r2 * r * (p->a3 + r * (p->a4 + r * (p->a5 + r * p->a6)));
}

/* 8-point Gauss–Legendre nodes and weights on [-1, 1] (positive half). */
static const double gl_x[4] = {0.1834346424956498, 0.5255324099163290, 0.7966664774136267,
                               0.9602898564975363};
static const double gl_w[4] = {0.3626837833783620, 0.3137066458778873, 0.2223810344533745,
                               0.1012285362903763};

/* Accumulates, with weight w at r: the integrand sqrt(1 + θ'^2) and, when
 * derivs, its first two derivatives in a6.  θ' is linear in a6 with
 * ∂θ'/∂a6 = 3 r^2 (r - 1)^2 (2 r - 1). */
static void integrand(const sm_theta_poly *p, double r, double w, int derivs, double acc[3])
{
    /* θ' alone, as sm_theta_g_eval computes it (the same bits) */
    double u = r * r * (3.0 * p->a3 + r * (4.0 * p->a4 + r * (5.0 * p->a5 + r * 6.0 * p->a6)));
    double s = sqrt(1.0 + u * u);
    acc[0] += w * s;
    if (derivs) {
        double h = 3.0 * r * r * (r - 1.0) * (r - 1.0) * (2.0 * r - 1.0);
        acc[1] += w * u * h / s;
        acc[2] += w * h * h / (s * s * s);
    }
}

static void gl_panel(const sm_theta_poly *p, double a, double b, int derivs, double acc[3])
{
    double half = 0.5 * (b - a), mid = 0.5 * (a + b);
    for (int k = 0; k < 4; k++) {
        integrand(p, mid - half * gl_x[k], half * gl_w[k], derivs, acc);
        integrand(p, mid + half * gl_x[k], half * gl_w[k], derivs, acc);
    }
}

/* sqrt(1 + θ'^2) is analytic on the real line but, where θ' is steep, has
 * complex singularities (θ' = ±i) close to the zeros of θ': r = 0 and 1
 * (double zeros) and the third zero r*.  Panels graded geometrically toward
 * each zero keep every singularity a panel width away, so 8-point rules stay
 * accurate for every a6 in range.  The derivatives' integrands share those
 * singularities. */
#define GRADING_LEVELS 5

static void graded_piece(const sm_theta_poly *p, double a, double b, int derivs, double acc[3])
{
    double outer = 0.5 * (b - a);
    for (int k = 0; k < GRADING_LEVELS; k++) {
        double inner = 0.5 * outer;
        gl_panel(p, a + inner, a + outer, derivs, acc);
        gl_panel(p, b - outer, b - inner, derivs, acc);
        outer = inner;
    }
    gl_panel(p, a, a + outer, derivs, acc);
    gl_panel(p, b - outer, b, derivs, acc);
}

/* θ'(r) = r^2 (1 - r)^2 (6 a6 r + 5 a5 + 12 a6): the third zero is
 * r* = -(5 a5 + 12 a6) / (6 a6) (the paper misprints it: docs/method.md §13). */
static void arc_length_integrals(const sm_theta_poly *p, int derivs, double acc[3])
{
    double root = -1.0;
    acc[0] = acc[1] = acc[2] = 0.0;
    if (p->a6 != 0.0)
        root = -(5.0 * p->a5 + 12.0 * p->a6) / (6.0 * p->a6);
    if (root > 0.0 && root < 1.0) {
        graded_piece(p, 0.0, root, derivs, acc);
        graded_piece(p, root, 1.0, derivs, acc);
    } else {
        graded_piece(p, 0.0, 1.0, derivs, acc);
    }
}

double sm_theta_g_arc_length(const sm_theta_poly *p)
{
    double acc[3];
    arc_length_integrals(p, 0, acc);
    return acc[0];
}

void sm_theta_g_arc_length_derivs(const sm_theta_poly *p, double *f, double *df, double *d2f)
{
    double acc[3];
    arc_length_integrals(p, 1, acc);
    *f = acc[0];
    *df = acc[1];
    *d2f = acc[2];
}

/* f is convex (f'' > 0), so f' is increasing: Newton's method on f', kept
 * inside a bracket where f' changes sign, falling back to bisection when a
 * step would leave it. */
double sm_theta_g_best_a6(double theta_i, double theta_f, double lo, double hi)
{
    double f, d1, d2;
    sm_theta_poly p = sm_theta_g_coeffs(lo, theta_i, theta_f);
    sm_theta_g_arc_length_derivs(&p, &f, &d1, &d2);
    if (d1 >= 0.0)
        return lo;
    p = sm_theta_g_coeffs(hi, theta_i, theta_f);
    sm_theta_g_arc_length_derivs(&p, &f, &d1, &d2);
    if (d1 <= 0.0)
        return hi;
    double x = lo < 0.0 && hi > 0.0 ? 0.0 : 0.5 * (lo + hi);
    for (int it = 0; it < 200; it++) {
        p = sm_theta_g_coeffs(x, theta_i, theta_f);
        sm_theta_g_arc_length_derivs(&p, &f, &d1, &d2);
        if (d1 == 0.0)
            return x;
        if (d1 < 0.0)
            lo = x;
        else
            hi = x;
        double next = x - d1 / d2;
        if (!(next > lo && next < hi))
            next = 0.5 * (lo + hi);
        if (fabs(next - x) <= 1e-14 * (1.0 + fabs(x)) || hi - lo <= 1e-14 * (1.0 + fabs(x)))
            return next;
        x = next;
    }
    return x;
}

double sm_a6_weight(double r)
{
    double u = r * (r - 1.0);
    return u * u * u;
}
