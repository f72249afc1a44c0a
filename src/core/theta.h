/* The Bézier curve (bezier.c) and the redundancy's polynomial in a6
 * (theta.c). */
#ifndef SM_THETA_H
#define SM_THETA_H

#include <selfmotion/selfmotion.h>

/* Bézier curve of degree n = count - 1 at r: position and first two
 * derivatives with respect to r (any of d1, d2 may be NULL). */
void sm_bezier_eval(const sm_vec2 *control, int count, double r, sm_vec2 *p, sm_vec2 *d1,
                    sm_vec2 *d2);

/* θg(r) = a6 r^6 + a5 r^5 + a4 r^4 + a3 r^3 + a0 */
typedef struct {
    double a0, a3, a4, a5, a6;
} sm_theta_poly;

sm_theta_poly sm_theta_g_coeffs(double a6, double theta_i, double theta_f);
/* Value and derivatives with respect to r (d1, d2 may be NULL). */
double sm_theta_g_eval(const sm_theta_poly *p, double r, double *d1, double *d2);
/* Arc length ∫0..1 sqrt(1 + θg'(r)^2) dr, by Gauss–Legendre quadrature. */
double sm_theta_g_arc_length(const sm_theta_poly *p);
/* The arc length and its first two derivatives with respect to a6. */
void sm_theta_g_arc_length_derivs(const sm_theta_poly *p, double *f, double *df, double *d2f);
/* The a6 in [lo, hi] of least arc length (the objective is convex in a6). */
double sm_theta_g_best_a6(double theta_i, double theta_f, double lo, double hi);
/* w(r) = r^3 (r - 1)^3, the weight of a6 in θg (and in the arm angle ψ):
 * θg(r) = b(r) + a6 w(r), so a6 moving by δ moves θg at r by |w(r)| δ. */
double sm_a6_weight(double r);

#endif /* SM_THETA_H */
