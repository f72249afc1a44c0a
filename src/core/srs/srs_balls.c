/* The seven-joint arm's balls of a6, the map's proofs (map.c).
 *
 * psi(r; a6) = b(r) + a6 phi(r), phi(r) = r^3 (r - 1)^3: within rho of a6,
 * psi at r moves by |phi(r)| rho at most (dpsi), the elbow, and so every
 * point of the upper arm and the forearm, by at most rho_e dpsi, rho_e
 * the radius of the elbow's circle about the shoulder-wrist axis; cos q2
 * and cos q6 by their sinusoids' amplitudes times dpsi.  A check proven
 * with its links grown by that (and a margin above rounding), with those
 * margins to the singular guard, and psi's interval inside one of the
 * limits' intervals, holds for every a6 of the ball. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "arm.h"
#include "collision3.h"
#include "core.h"
#include "map.h"
#include "srs_model.h"
#include "theta.h"
#include "vec3.h"


static double elbow_circle(const sm_srs_pose *ps)
{
    return SM_BALL_SLACK * sqrt(fmax(sm_v3_dot(ps->elbow[0], ps->elbow[0]), sm_v3_dot(ps->elbow[1], ps->elbow[1])));
}

/* The psi of [w - d, w + d] (w in [-pi, pi]) all within one interval, or
 * two that meet at +-pi. */
static int interval_holds(const sm_srs_problem *sp, const sm_srs_pose *ps, double lo, double hi)
{
    if (lo < -SM_PI)
        return interval_holds(sp, ps, lo + SM_TWO_PI, SM_PI) && interval_holds(sp, ps, -SM_PI, hi);
    if (hi > SM_PI)
        return interval_holds(sp, ps, lo, SM_PI) && interval_holds(sp, ps, -SM_PI, hi - SM_TWO_PI);
    const sm_interval *v = sp->intervals + ps->first_interval;
    for (int k = 0; k < ps->num_intervals; k++)
        if (lo >= v[k].lo && hi <= v[k].hi)
            return 1;
    return 0;
}

/* How far psi may move before the singular guard (cos q2 or cos q6 up to
 * cos 1e-3): each a sinusoid, so at most its amplitude per radian. */
static double singular_margin(const sm_srs_problem *sp, const sm_srs_pose *ps, double s, double c)
{
    const double guard = SM_SRS_SINGULAR_COS;
    double v2 = (ps->elbow[0].z * s + ps->elbow[1].z * c + ps->elbow[2].z - sp->shoulder.z) / sp->arm.d_se;
    double v6 = ps->cos_q6[0] * s + ps->cos_q6[1] * c + ps->cos_q6[2];
    double m2 = ps->amp_q2 > 0.0 ? (guard - v2) / ps->amp_q2 : (v2 <= guard ? INFINITY : -1.0);
    double m6 = ps->amp_q6 > 0.0 ? (guard - v6) / ps->amp_q6 : (v6 <= guard ? INFINITY : -1.0);
    return fmin(m2, m6);
}

/* A pose's checks over psi +- dpsi; its links (when collide) grown by how
 * far they can move. */
static int pose_ball(const sm_problem *pb, const sm_srs_pose *ps, double psi, double dpsi, int collide)
{
    const sm_srs_problem *sp = sm_srs_of(pb);
    if (ps->fixed)
        return 0;
    double s = sin(psi), c = cos(psi), w = sm_srs_wrapped(psi);
    if (!(singular_margin(sp, ps, s, c) >= dpsi))
        return 0;
    if (pb->has_joint_limits && !interval_holds(sp, ps, w - dpsi, w + dpsi))
        return 0;
    if (!collide || sp->num_obstacles == 0)
        return 1;
    sm_vec3 e = sm_srs_elbow_at(ps, s, c);
    double grow = dpsi > 0.0 ? elbow_circle(ps) * dpsi + SM_BALL_MARGIN * sp->reach : 0.0;
    sm_capsule3 upper = {sp->shoulder, e, sp->radius[1] + grow}, fore = {e, ps->wrist, sp->radius[2] + grow};
    return !sm_srs_link_hits(sp, &upper) && !sm_srs_link_hits(sp, &fore);
}

/* |sm_a6_weight(r)|, with the factors rounded in another order: kept, for
 * the seven-joint map's radii and so exact's answers are those of this
 * order to the bit (sm_a6_weight's moves srs-elbow-obstacle's exact a6 by
 * 1.3e-13, within SM_BOUNDARY_TOL). */
static double phi_of(double r) { return fabs(r * r * r * (r - 1.0) * (r - 1.0) * (r - 1.0)); }

/* How far psi at r moves within rho of a6, with an absolute margin above
 * psi's own rounding, which a relative slack alone misses for small balls. */
static double swing(double r, double rho) { return rho > 0.0 ? SM_BALL_SLACK * phi_of(r) * rho + 1e-12 : 0.0; }

int sm_srs_sample_ball(const sm_problem *pb, int i, double a6, double rho)
{
    sm_theta_poly poly = sm_theta_g_coeffs(a6, pb->theta_i, pb->theta_f);
    double r = pb->r[i];
    return pose_ball(pb, &sm_srs_of(pb)->pose[i], sm_theta_g_eval(&poly, r, NULL, NULL), swing(r, rho), 1);
}

/* A span over the ball: its ends' and middle's own checks, and the sweeps
 * grown by how far the ends' links and the middle's deviation can move. */
int sm_srs_span_ball(const sm_problem *pb, int i, double a6, double rho)
{
    const sm_srs_problem *sp = sm_srs_of(pb);
    int n = pb->num_samples, sweeps = sm_srs_sweeps_run(pb, i);
    const sm_srs_pose *a = &sp->pose[i], *b = &sp->pose[i + 1], *m = &sp->pose[n + i];
    sm_theta_poly poly = sm_theta_g_coeffs(a6, pb->theta_i, pb->theta_f);
    double r[3] = {pb->r[i], 0.5 * (pb->r[i] + pb->r[i + 1]), pb->r[i + 1]}, psi[3], d[3];
    for (int k = 0; k < 3; k++) {
        psi[k] = sm_theta_g_eval(&poly, r[k], NULL, NULL);
        d[k] = swing(r[k], rho);
    }
    if (!pose_ball(pb, a, psi[0], d[0], !sweeps) || !pose_ball(pb, b, psi[2], d[2], !sweeps) ||
        !pose_ball(pb, m, psi[1], d[1], !sweeps))
        return 0;
    if (!sweeps)
        return 1;
    sm_vec3 ea = sm_srs_elbow_at(a, sin(psi[0]), cos(psi[0])), eb = sm_srs_elbow_at(b, sin(psi[2]), cos(psi[2]));
    sm_vec3 em = sm_srs_elbow_at(m, sin(psi[1]), cos(psi[1]));
    double circle = fmax(elbow_circle(a), fmax(elbow_circle(b), elbow_circle(m)));
    double move = rho > 0.0 ? circle * fmax(d[0], d[2]) + SM_BALL_MARGIN * sp->reach : 0.0;
    double drift = circle * (d[1] + 0.5 * (d[0] + d[2]));
    sm_vec3 de = sm_v3_sub(em, sm_v3_midpoint(ea, eb)), dw = sm_v3_sub(m->wrist, sm_v3_midpoint(a->wrist, b->wrist));
    double dev_e = sqrt(sm_v3_dot(de, de)) + drift, dev_w = sqrt(sm_v3_dot(dw, dw));
    sm_capsule3 upper_a = {sp->shoulder, ea, sp->radius[1]}, upper_b = {sp->shoulder, eb, sp->radius[1]};
    sm_capsule3 fore_a = {ea, a->wrist, sp->radius[2]}, fore_b = {eb, b->wrist, sp->radius[2]};
    return !sm_srs_sweep_hits(sp, upper_a, upper_b, 2.0 * dev_e + move) &&
           !sm_srs_sweep_hits(sp, fore_a, fore_b, 2.0 * fmax(dev_e, dev_w) + move);
}

/* How far w may move within its limit interval, which goes on past +-pi
 * when the first starts at -pi and the last ends at pi (a whole turn
 * allowed: no end). */
static double interval_room(const sm_srs_problem *sp, const sm_srs_pose *ps, double w)
{
    const sm_interval *v = sp->intervals + ps->first_interval;
    int n = ps->num_intervals, wraps = n > 0 && v[0].lo == -SM_PI && v[n - 1].hi == SM_PI;
    if (wraps && n == 1)
        return INFINITY;
    for (int k = 0; k < n; k++)
        if (w >= v[k].lo && w <= v[k].hi) {
            double below = w - v[k].lo, above = v[k].hi - w;
            if (wraps && k == 0)
                below += v[n - 1].hi - v[n - 1].lo;
            if (wraps && k == n - 1)
                above += v[0].hi - v[0].lo;
            return fmin(below, above);
        }
    return 0.0;
}

/* How far psi may move at a pose before a sphere meets a moving link, the
 * guard or a limit: the start of the search for the largest ball. */
static double pose_room(const sm_problem *pb, const sm_srs_pose *ps, double psi)
{
    const sm_srs_problem *sp = sm_srs_of(pb);
    double s = sin(psi), c = cos(psi), w = sm_srs_wrapped(psi), room = singular_margin(sp, ps, s, c);
    if (pb->has_joint_limits)
        room = fmin(room, interval_room(sp, ps, w));
    sm_vec3 e = sm_srs_elbow_at(ps, s, c);
    sm_capsule3 upper = {sp->shoulder, e, sp->radius[1]}, fore = {e, ps->wrist, sp->radius[2]};
    for (int j = 0; j < sp->num_obstacles; j++)
        if (sp->obstacles[j].kind == SM_SHAPE3_SPHERE)
            room = fmin(room, fmin(sm_capsule3_sphere_gap(&upper, &sp->obstacles[j]),
                                   sm_capsule3_sphere_gap(&fore, &sp->obstacles[j])) / elbow_circle(ps));
    return room;
}

/* The largest ball a check's test proves, at most rho_max: half what the
 * room allows, then halvings (the sweeps' growth being some five times
 * the ends' moves), as the planar arm's. */
static double largest(const sm_problem *pb, int i, double a6, double rho, int span)
{
    for (int tries = 0; tries < 6 && rho >= SM_BOUNDARY_TOL; tries++, rho *= 0.5)
        if (span ? sm_srs_span_ball(pb, i, a6, rho) : sm_srs_sample_ball(pb, i, a6, rho))
            return rho;
    return 0.0;
}

double sm_srs_sample_radius(const sm_problem *pb, int i, double a6, double rho_max)
{
    sm_theta_poly poly = sm_theta_g_coeffs(a6, pb->theta_i, pb->theta_f);
    double r = pb->r[i], phi = phi_of(r), psi = sm_theta_g_eval(&poly, r, NULL, NULL);
    if (!sm_srs_sample_ball(pb, i, a6, 0.0))
        return 0.0;
    if (phi == 0.0) /* the ends: psi does not depend on a6 */
        return rho_max;
    return largest(pb, i, a6, fmin(rho_max, 0.5 * pose_room(pb, &sm_srs_of(pb)->pose[i], psi) / phi), 0);
}

double sm_srs_span_radius(const sm_problem *pb, int i, double a6, double rho_max)
{
    const sm_srs_problem *sp = sm_srs_of(pb);
    sm_theta_poly poly = sm_theta_g_coeffs(a6, pb->theta_i, pb->theta_f);
    double r[3] = {pb->r[i], 0.5 * (pb->r[i] + pb->r[i + 1]), pb->r[i + 1]}, rho = rho_max;
    const sm_srs_pose *ps[3] = {&sp->pose[i], &sp->pose[pb->num_samples + i], &sp->pose[i + 1]};
    if (!sm_srs_span_ball(pb, i, a6, 0.0))
        return 0.0;
    for (int k = 0; k < 3; k++)
        if (phi_of(r[k]) > 0.0)
            rho = fmin(rho, pose_room(pb, ps[k], sm_theta_g_eval(&poly, r[k], NULL, NULL)) / (5.0 * phi_of(r[k])));
    return largest(pb, i, a6, rho, 1);
}

/* A radius within which a pose at r stays flagged: what does not depend
 * on psi for ever, psi outside every limit interval until it reaches one,
 * a moving link in a sphere until it has moved by its depth. */
static double pose_blocked(const sm_problem *pb, const sm_srs_pose *ps, double r, const sm_theta_poly *poly)
{
    const sm_srs_problem *sp = sm_srs_of(pb);
    double phi = SM_BALL_SLACK * phi_of(r), psi = sm_theta_g_eval(poly, r, NULL, NULL);
    if (ps->fixed)
        return INFINITY;
    double stuck = 0.0; /* in psi */
    if (pb->has_joint_limits && !sm_srs_psi_allowed(sp, ps, psi))
        stuck = sm_srs_psi_excess(sp, ps, psi) / SM_BALL_SLACK;
    sm_vec3 e = sm_srs_elbow_at(ps, sin(psi), cos(psi));
    sm_capsule3 upper = {sp->shoulder, e, sp->radius[1]}, fore = {e, ps->wrist, sp->radius[2]};
    for (int j = 0; j < sp->num_obstacles; j++)
        if (sp->obstacles[j].kind == SM_SHAPE3_SPHERE) {
            double depth = -fmin(sm_capsule3_sphere_gap(&upper, &sp->obstacles[j]),
                                 sm_capsule3_sphere_gap(&fore, &sp->obstacles[j])) - SM_BALL_MARGIN * sp->reach;
            stuck = fmax(stuck, depth / elbow_circle(ps));
        }
    if (stuck <= 0.0)
        return 0.0;
    return phi > 0.0 ? stuck / phi : INFINITY;
}

/* Sample i's, and with swept checks its span's middle pose's too: a span
 * flags its first sample, and a limit passed between two samples is often
 * passed at the middle alone. */
double sm_srs_sample_blocked(const sm_problem *pb, int i, double a6)
{
    const sm_srs_problem *sp = sm_srs_of(pb);
    sm_theta_poly poly = sm_theta_g_coeffs(a6, pb->theta_i, pb->theta_f);
    double rho = pose_blocked(pb, &sp->pose[i], pb->r[i], &poly);
    if (pb->swept && i + 1 < pb->num_samples)
        rho = fmax(rho, pose_blocked(pb, &sp->pose[pb->num_samples + i], 0.5 * (pb->r[i] + pb->r[i + 1]), &poly));
    return rho;
}

/* With the limits as intervals the proofs cover them; rates they do not. */
int sm_srs_map_applies(const sm_problem *pb)
{
    return !pb->has_velocity_limits && !pb->has_acceleration_limits &&
           (!pb->has_joint_limits || sm_srs_of(pb)->limits_by_intervals);
}

