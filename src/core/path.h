/* The end effector's path: Bézier or natural cubic spline, in 2-D and
 * in 3-D (path.c). */
#ifndef SM_PATH_H
#define SM_PATH_H

#include <selfmotion/selfmotion.h>

/* The natural cubic spline through waypoints, piece j on [knot[j],
 * knot[j+1]] as coeff[j][0] + coeff[j][1] d + coeff[j][2] d^2 + coeff[j][3] d^3,
 * d = r - knot[j]. */
typedef struct {
    int pieces;
    double knot[SM_MAX_WAYPOINTS];
    sm_vec2 coeff[SM_MAX_WAYPOINTS - 1][4];
} sm_spline;

typedef struct {
    sm_path_kind kind;
    int num_control_points; /* Bézier */
    sm_vec2 control_points[SM_MAX_CONTROL_POINTS];
    sm_spline spline;
} sm_path;

/* Which waypoint is bad (-1: the count; -2: none), why in why. */
int sm_waypoints_check(const sm_vec2 *w, int count, char *why, size_t len);
/* The spline through count checked waypoints. */
void sm_spline_build(const sm_vec2 *w, int count, sm_spline *s);
void sm_spline_eval(const sm_spline *s, double r, sm_vec2 *p, sm_vec2 *d1, sm_vec2 *d2);
void sm_path_init(sm_path *path, const sm_request *req);
/* P(r) and its first two r-derivatives (d1, d2 may be NULL). */
void sm_path_eval(const sm_path *path, double r, sm_vec2 *p, sm_vec2 *d1, sm_vec2 *d2);
/* Bounds over [0, 1] on |P'|, |P'''| and |P''''|. */
void sm_path_bounds(const sm_path *path, double *dp_bound, double *dddp_bound, double *d4p_bound);
/* A bound on |P'''| over [a, b]: the spline's pieces there, else global. */
double sm_path_dddp_over(const sm_path *path, double global, double a, double b);
/* A bound on |P''''| over [a, b]: global for a Bézier, 0 within one spline
 * piece, INFINITY across a knot (where P''' jumps). */
double sm_path_d4_over(const sm_path *path, double global, double a, double b);

/* A 3-D path: the curves of (x, y) and of (z, 0) in one parameter, a
 * spline's over the knots of the 3-D chord lengths. */
typedef struct {
    sm_path xy, z;
} sm_path3;

/* Which 3-D waypoint is bad, as sm_waypoints_check. */
int sm_waypoints3_check(const sm_vec3 *w, int count, char *why, size_t len);
void sm_path3_init(sm_path3 *path, sm_path_kind kind, const sm_vec3 *points, int count);
sm_vec3 sm_path3_eval(const sm_path3 *path, double r);

#endif /* SM_PATH_H */
