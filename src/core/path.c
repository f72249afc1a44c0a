/* The path P(r), r in [0, 1]: a Bézier curve (bezier.c) or the C² cubic
 * spline through waypoints (docs/method.md §3).
 *
 * The spline is fixed so that any client can compute the same curve:
 * knots at the normalised cumulative chord lengths, natural ends (P'' = 0
 * at r = 0 and 1), as scipy's CubicSpline(u, W, bc_type="natural").  Each
 * piece is a cubic, so its P''' is a constant: the swept checks' bound on
 * |P'''| over a span is the largest of the pieces the span touches. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "core.h"
#include "path.h"
#include "theta.h"

static sm_vec2 sub(sm_vec2 a, sm_vec2 b) { return (sm_vec2){a.x - b.x, a.y - b.y}; }
static sm_vec2 scale(sm_vec2 a, double s) { return (sm_vec2){a.x * s, a.y * s}; }
static sm_vec2 add(sm_vec2 a, sm_vec2 b) { return (sm_vec2){a.x + b.x, a.y + b.y}; }

/* The knots: cumulative chord lengths over the total, the last exactly 1. */
static void chord_knots(const sm_vec2 *w, int count, double *knot)
{
    int m = count - 1;
    double total = 0.0;
    knot[0] = 0.0;
    for (int j = 1; j <= m; j++) {
        total += hypot(w[j].x - w[j - 1].x, w[j].y - w[j - 1].y);
        knot[j] = total;
    }
    for (int j = 1; j < m; j++)
        knot[j] /= total;
    knot[m] = 1.0;
}

int sm_waypoints_check(const sm_vec2 *w, int count, char *why, size_t len)
{
    double knot[SM_MAX_WAYPOINTS];
    if (count < 2 || count > SM_MAX_WAYPOINTS)
        return snprintf(why, len, "need 2 to %d points, got %d", SM_MAX_WAYPOINTS, count), -1;
    for (int k = 0; k < count; k++) {
        if (!isfinite(w[k].x) || !isfinite(w[k].y) || fabs(w[k].x) > 1e6 || fabs(w[k].y) > 1e6)
            return snprintf(why, len, "must be finite, at most 1e+06 in size"), k;
        if (k > 0 && w[k].x == w[k - 1].x && w[k].y == w[k - 1].y)
            return snprintf(why, len, "repeats the point before it (the chord-length knots need distinct points)"), k;
    }
    /* a chord below the rounding of the running total leaves two knots
     * equal, and a piece of length 0 */
    chord_knots(w, count, knot);
    for (int k = 1; k < count; k++)
        if (!(knot[k] > knot[k - 1]))
            return snprintf(why, len, "too close to the point before it: its chord-length knot rounds to the one "
                                      "before (%.17g)", knot[k - 1]), k;
    return -2;
}

/* Second derivatives at the knots of the natural spline: the tridiagonal
 * system h[j-1] M[j-1] + 2 (h[j-1] + h[j]) M[j] + h[j] M[j+1] = 6 (slope
 * change at j), M[0] = M[m] = 0, by the Thomas algorithm (diagonally
 * dominant, so stable without pivoting). */
static void natural_moments(const sm_vec2 *w, const double *u, int m, sm_vec2 *moment)
{
    double diag[SM_MAX_WAYPOINTS];
    sm_vec2 rhs[SM_MAX_WAYPOINTS];
    moment[0] = moment[m] = (sm_vec2){0.0, 0.0};
    for (int j = 1; j < m; j++) {
        double h0 = u[j] - u[j - 1], h1 = u[j + 1] - u[j];
        diag[j] = 2.0 * (h0 + h1);
        rhs[j] = scale(sub(scale(sub(w[j + 1], w[j]), 1.0 / h1), scale(sub(w[j], w[j - 1]), 1.0 / h0)), 6.0);
    }
    for (int j = 2; j < m; j++) { /* eliminate the sub-diagonal h[j-1] */
        double f = (u[j] - u[j - 1]) / diag[j - 1];
        diag[j] -= f * (u[j] - u[j - 1]);
        rhs[j] = sub(rhs[j], scale(rhs[j - 1], f));
    }
    for (int j = m - 1; j >= 1; j--)
        moment[j] = scale(sub(rhs[j], scale(moment[j + 1], u[j + 1] - u[j])), 1.0 / diag[j]);
}

/* The natural spline through w at knots s->knot. */
static void spline_at_knots(const sm_vec2 *w, int count, sm_spline *s)
{
    int m = count - 1;
    sm_vec2 moment[SM_MAX_WAYPOINTS];
    s->pieces = m;
    natural_moments(w, s->knot, m, moment);
    for (int j = 0; j < m; j++) { /* P = c0 + c1 d + c2 d^2 + c3 d^3, d = r - knot[j] */
        double h = s->knot[j + 1] - s->knot[j];
        s->coeff[j][0] = w[j];
        s->coeff[j][1] = sub(scale(sub(w[j + 1], w[j]), 1.0 / h), scale(add(scale(moment[j], 2.0), moment[j + 1]), h / 6.0));
        s->coeff[j][2] = scale(moment[j], 0.5);
        s->coeff[j][3] = scale(sub(moment[j + 1], moment[j]), 1.0 / (6.0 * h));
    }
}

void sm_spline_build(const sm_vec2 *w, int count, sm_spline *s)
{
    chord_knots(w, count, s->knot);
    spline_at_knots(w, count, s);
}

/* The piece holding r; the end pieces carry on past 0 and 1. */
static int piece_of(const sm_spline *s, double r)
{
    int lo = 0, hi = s->pieces - 1;
    while (lo < hi) {
        int mid = (lo + hi + 1) / 2;
        if (s->knot[mid] <= r)
            lo = mid;
        else
            hi = mid - 1;
    }
    return lo;
}

void sm_spline_eval(const sm_spline *s, double r, sm_vec2 *p, sm_vec2 *d1, sm_vec2 *d2)
{
    int j = piece_of(s, r);
    const sm_vec2 *c = s->coeff[j];
    double d = r - s->knot[j];
    if (p)
        *p = add(c[0], scale(add(c[1], scale(add(c[2], scale(c[3], d)), d)), d));
    if (d1)
        *d1 = add(c[1], scale(add(scale(c[2], 2.0), scale(c[3], 3.0 * d)), d));
    if (d2)
        *d2 = add(scale(c[2], 2.0), scale(c[3], 6.0 * d));
}

void sm_path_init(sm_path *path, const sm_request *req)
{
    path->kind = req->path_kind;
    if (req->path_kind == SM_PATH_SPLINE) {
        sm_spline_build(req->waypoints, req->num_waypoints, &path->spline);
        return;
    }
    path->num_control_points = req->num_control_points;
    memcpy(path->control_points, req->control_points, sizeof path->control_points);
}

void sm_path_eval(const sm_path *path, double r, sm_vec2 *p, sm_vec2 *d1, sm_vec2 *d2)
{
    if (path->kind == SM_PATH_SPLINE)
        sm_spline_eval(&path->spline, r, p, d1, d2);
    else
        sm_bezier_eval(path->control_points, path->num_control_points, r, p, d1, d2);
}

/* A quadratic's values on [0, h] stay in the hull of its Bernstein
 * coefficients Q(0), Q(0) + h Q'(0) / 2, Q(h). */
static double piece_speed_bound(const sm_vec2 *c, double h)
{
    sm_vec2 q0 = c[1], q1 = add(c[1], scale(c[2], h)), q2 = add(c[1], scale(add(scale(c[2], 2.0), scale(c[3], 3.0 * h)), h));
    return fmax(hypot(q0.x, q0.y), fmax(hypot(q1.x, q1.y), hypot(q2.x, q2.y)));
}

/* Bounds over [0, 1] on |P'| and |P'''|: for a Bézier curve from the
 * hodographs' control points (it stays in their convex hull), for the
 * spline piece by piece; a little slack for rounding. */
void sm_path_bounds(const sm_path *path, double *dp_bound, double *dddp_bound, double *d4p_bound)
{
    double d1 = 0.0, d3 = 0.0, d4 = 0.0;
    if (path->kind == SM_PATH_SPLINE) {
        const sm_spline *s = &path->spline;
        for (int j = 0; j < s->pieces; j++) {
            d1 = fmax(d1, piece_speed_bound(s->coeff[j], s->knot[j + 1] - s->knot[j]));
            d3 = fmax(d3, 6.0 * hypot(s->coeff[j][3].x, s->coeff[j][3].y));
        }
        *dp_bound = SM_BOUND_SLACK * d1;
        *dddp_bound = SM_BOUND_SLACK * d3;
        *d4p_bound = 0.0; /* within a piece; sm_path_d4_over says where that holds */
        return;
    }
    const sm_vec2 *b = path->control_points;
    int n = path->num_control_points - 1;
    for (int k = 0; k < n; k++)
        d1 = fmax(d1, hypot(b[k + 1].x - b[k].x, b[k + 1].y - b[k].y));
    for (int k = 0; k + 2 < n; k++)
        d3 = fmax(d3, hypot(b[k + 3].x - 3.0 * b[k + 2].x + 3.0 * b[k + 1].x - b[k].x,
                            b[k + 3].y - 3.0 * b[k + 2].y + 3.0 * b[k + 1].y - b[k].y));
    for (int k = 0; k + 3 < n; k++) /* the fourth differences: 1, -4, 6, -4, 1 */
        d4 = fmax(d4, hypot(b[k + 4].x - 4.0 * b[k + 3].x + 6.0 * b[k + 2].x - 4.0 * b[k + 1].x + b[k].x,
                            b[k + 4].y - 4.0 * b[k + 3].y + 6.0 * b[k + 2].y - 4.0 * b[k + 1].y + b[k].y));
    *dp_bound = SM_BOUND_SLACK * n * d1;
    *dddp_bound = SM_BOUND_SLACK * n * (n - 1) * (n - 2) * d3;
    *d4p_bound = SM_BOUND_SLACK * n * (n - 1) * (n - 2) * (n - 3) * d4;
}

double sm_path_d4_over(const sm_path *path, double global, double a, double b)
{
    if (path->kind != SM_PATH_SPLINE)
        return global;
    int j = piece_of(&path->spline, a);
    return j + 1 >= path->spline.pieces || b <= path->spline.knot[j + 1] ? 0.0 : INFINITY;
}

double sm_path_dddp_over(const sm_path *path, double global, double a, double b)
{
    if (path->kind != SM_PATH_SPLINE)
        return global;
    const sm_spline *s = &path->spline;
    double d3 = 0.0;
    for (int j = piece_of(s, a), last = piece_of(s, b); j <= last; j++)
        d3 = fmax(d3, 6.0 * hypot(s->coeff[j][3].x, s->coeff[j][3].y));
    return SM_BOUND_SLACK * d3;
}

/* ---- 3-D paths, for the seven-joint arm ---- */

static double chord3(sm_vec3 a, sm_vec3 b) { return sqrt((b.x - a.x) * (b.x - a.x) + (b.y - a.y) * (b.y - a.y) + (b.z - a.z) * (b.z - a.z)); }

static void chord_knots3(const sm_vec3 *w, int count, double *knot)
{
    int m = count - 1;
    double total = 0.0;
    knot[0] = 0.0;
    for (int j = 1; j <= m; j++)
        knot[j] = total += chord3(w[j - 1], w[j]);
    for (int j = 1; j < m; j++)
        knot[j] /= total;
    knot[m] = 1.0;
}

int sm_waypoints3_check(const sm_vec3 *w, int count, char *why, size_t len)
{
    double knot[SM_MAX_WAYPOINTS];
    for (int k = 0; k < count; k++) {
        if (!(fabs(w[k].x) <= 1e6 && fabs(w[k].y) <= 1e6 && fabs(w[k].z) <= 1e6))
            return snprintf(why, len, "must be finite, at most 1e+06 in size"), k;
        if (k > 0 && chord3(w[k - 1], w[k]) == 0.0)
            return snprintf(why, len, "repeats the point before it (the chord-length knots need distinct points)"), k;
    }
    chord_knots3(w, count, knot);
    for (int k = 1; k < count; k++)
        if (!(knot[k] > knot[k - 1]))
            return snprintf(why, len, "too close to the point before it: its chord-length knot rounds to the one "
                                      "before (%.17g)", knot[k - 1]), k;
    return -2;
}

/* The x-y curve and the z-0 curve share the parameter: one Bézier's
 * control points split, or one spline's knots (those of the 3-D chords). */
void sm_path3_init(sm_path3 *path, sm_path_kind kind, const sm_vec3 *points, int count)
{
    sm_vec2 xy[SM_MAX_WAYPOINTS], z[SM_MAX_WAYPOINTS];
    for (int k = 0; k < count; k++) {
        xy[k] = (sm_vec2){points[k].x, points[k].y};
        z[k] = (sm_vec2){points[k].z, 0.0};
    }
    path->xy.kind = path->z.kind = kind;
    if (kind == SM_PATH_SPLINE) {
        chord_knots3(points, count, path->xy.spline.knot);
        memcpy(path->z.spline.knot, path->xy.spline.knot, sizeof path->z.spline.knot);
        spline_at_knots(xy, count, &path->xy.spline);
        spline_at_knots(z, count, &path->z.spline);
        return;
    }
    path->xy.num_control_points = path->z.num_control_points = count;
    memcpy(path->xy.control_points, xy, sizeof xy[0] * (size_t)count);
    memcpy(path->z.control_points, z, sizeof z[0] * (size_t)count);
}

sm_vec3 sm_path3_eval(const sm_path3 *path, double r)
{
    sm_vec2 xy, z;
    sm_path_eval(&path->xy, r, &xy, NULL, NULL);
    sm_path_eval(&path->z, r, &z, NULL, NULL);
    return (sm_vec3){xy.x, xy.y, z.x};
}
