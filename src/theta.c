/* The θg polynomial and its arc-length objective. */
#include <math.h>

#include "sm.h"

/* a1 = a2 = 0 and the conditions θ'(1) = θ''(1) = 0, θ(1) = θf fix a3..a5
 * once a6 is chosen (SPEC §3). */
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

static double slope(const sm_theta_poly *p, double r)
{
    double d1;
    sm_theta_g_eval(p, r, &d1, NULL);
    return d1;
}

static double gl_panel(const sm_theta_poly *p, double a, double b)
{
    double half = 0.5 * (b - a), mid = 0.5 * (a + b), sum = 0.0;
    for (int k = 0; k < 4; k++) {
        double u = slope(p, mid - half * gl_x[k]), v = slope(p, mid + half * gl_x[k]);
        sum += gl_w[k] * (sqrt(1.0 + u * u) + sqrt(1.0 + v * v));
    }
    return half * sum;
}

/* sqrt(1 + θ'^2) is analytic on the real line but, where θ' is steep, has
 * complex singularities (θ' = ±i) close to the zeros of θ': r = 0 and 1
 * (double zeros) and the third zero r*.  Panels graded geometrically toward
 * each zero keep every singularity a panel width away, so 8-point rules stay
 * accurate for every a6 in range. */
#define GRADING_LEVELS 5

static double graded_piece(const sm_theta_poly *p, double a, double b)
{
    double mid = 0.5 * (a + b), h = mid - a, sum = 0.0;
    double outer = h;
    for (int k = 0; k < GRADING_LEVELS; k++) {
        double inner = 0.5 * outer;
        sum += gl_panel(p, a + inner, a + outer) + gl_panel(p, b - outer, b - inner);
        outer = inner;
    }
    return sum + gl_panel(p, a, a + outer) + gl_panel(p, b - outer, b);
}

/* θ'(r) = r^2 (1 - r)^2 (6 a6 r + 5 a5 + 12 a6): the third zero is
 * r* = -(5 a5 + 12 a6) / (6 a6) (SPEC §6 gives the corrected form). */
double sm_theta_g_arc_length(const sm_theta_poly *p)
{
    double root = -1.0;
    if (p->a6 != 0.0)
        root = -(5.0 * p->a5 + 12.0 * p->a6) / (6.0 * p->a6);
    if (root > 0.0 && root < 1.0)
        return graded_piece(p, 0.0, root) + graded_piece(p, root, 1.0);
    return graded_piece(p, 0.0, 1.0);
}
