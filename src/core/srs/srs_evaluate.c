/* One candidate of the seven-joint arm: its flags at the samples and
 * between them, its joints and rates, the violation measure.
 *
 * Between samples (swept checks) each span is checked at its middle pose,
 * and each moving link as the hull of its capsules at the span's ends,
 * grown by twice the distance of the middle pose's joint points from their
 * chords.  A link point's path within a span is near a parabola, whose
 * distance from its chord is largest at the middle; the factor two is a
 * margin for the rest.  That is a close check, not the planar arm's proof. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "arm.h"
#include "collision3.h"
#include "core.h"
#include "deadline.h"
#include "path.h"
#include "srs.h"
#include "srs_model.h"
#include "theta.h"
#include "timing.h"
#include "vec3.h"

int sm_srs_psi_allowed(const sm_srs_problem *sp, const sm_srs_pose *ps, double psi)
{
    double w = sm_srs_wrapped(psi);
    const sm_interval *v = sp->intervals + ps->first_interval;
    for (int k = 0; k < ps->num_intervals; k++)
        if (w >= v[k].lo && w <= v[k].hi)
            return 1;
    return 0;
}

/* How far psi is from the nearest psi within the limits (pi: none). */
double sm_srs_psi_excess(const sm_srs_problem *sp, const sm_srs_pose *ps, double psi)
{
    double w = sm_srs_wrapped(psi), best = SM_PI;
    const sm_interval *v = sp->intervals + ps->first_interval;
    for (int k = 0; k < ps->num_intervals; k++) {
        if (w >= v[k].lo && w <= v[k].hi)
            return 0.0;
        best = fmin(best, fmin(fabs(remainder(w - v[k].lo, SM_TWO_PI)), fabs(remainder(w - v[k].hi, SM_TWO_PI))));
    }
    return best;
}

/* A pose at psi: the flags that need no joint angle. */
static unsigned pose_flags(const sm_problem *pb, const sm_srs_pose *ps, double psi, int collide, sm_vec3 *elbow)
{
    const sm_srs_problem *sp = sm_srs_of(pb);
    unsigned f = ps->fixed;
    double s = sin(psi), c = cos(psi), guard = SM_SRS_SINGULAR_COS;
    *elbow = sm_srs_elbow_at(ps, s, c);
    if (f & SM_FLAG_UNREACHABLE)
        return f;
    double cos_q2 = (elbow->z - sp->shoulder.z) / sp->arm.d_se;
    double cos_q6 = ps->cos_q6[0] * s + ps->cos_q6[1] * c + ps->cos_q6[2];
    if (cos_q2 > guard || cos_q6 > guard)
        f |= SM_FLAG_SINGULAR;
    if (pb->has_joint_limits && sp->limits_by_intervals && !sm_srs_psi_allowed(sp, ps, psi))
        f |= SM_FLAG_JOINT_LIMIT;
    sm_capsule3 upper = {sp->shoulder, *elbow, sp->radius[1]}, fore = {*elbow, ps->wrist, sp->radius[2]};
    if (collide && (sm_srs_link_hits(sp, &upper) || sm_srs_link_hits(sp, &fore)))
        f |= SM_FLAG_COLLISION;
    return f;
}

unsigned sm_srs_pose_flags(const sm_problem *pb, int i, double psi)
{
    sm_vec3 elbow;
    return pose_flags(pb, &sm_srs_of(pb)->pose[i], psi, 1, &elbow);
}

/* The joints of form f at psi, each carried to the turn nearest near's. */
static void joints_near(const sm_srs_problem *sp, const sm_srs_form *f, double psi, const double near[7], double q[7])
{
    sm_srs_joints_at(f, psi, sp->gc, q);
    for (int j = 0; j < 7; j++)
        q[j] += sm_nearest_turn(near[j], q[j]);
}

static unsigned limit_flags(const sm_problem *pb, const double q[7])
{
    for (int j = 0; pb->has_joint_limits && j < 7; j++)
        if (!(q[j] >= sm_srs_of(pb)->joint_min[j] && q[j] <= sm_srs_of(pb)->joint_max[j]))
            return SM_FLAG_JOINT_LIMIT;
    return 0;
}

/* The joints' r-derivatives at r by central differences of the IK: its
 * closed form has no compact derivative, and at h = 1e-4 the error is
 * some 1e-8 of the third derivative. */
#define RATE_STEP 1e-4

void sm_srs_joint_derivs(const sm_problem *pb, const sm_theta_poly *poly, double r, const double q[7],
                         double q_d[7], double q_dd[7])
{
    const sm_srs_problem *sp = sm_srs_of(pb);
    double side[2][7], h = RATE_STEP;
    for (int k = 0; k < 2; k++) {
        double rk = r + (k ? h : -h);
        sm_pose3 flange = {sm_orientation_at(&sp->R_i, &sp->R_f, rk), sm_path3_eval(&sp->path, rk)};
        sm_srs_form f;
        sm_srs_form_of(&sp->arm, &flange, sp->gc.gc4, &f);
        joints_near(sp, &f, sm_theta_g_eval(poly, rk, NULL, NULL), q, side[k]);
    }
    for (int j = 0; j < 7; j++) {
        q_d[j] = (side[1][j] - side[0][j]) / (2.0 * h);
        q_dd[j] = (side[1][j] - 2.0 * q[j] + side[0][j]) / (h * h);
    }
}

static unsigned rate_flags(const sm_problem *pb, const double qd[7], const double qdd[7])
{
    unsigned f = 0;
    for (int j = 0; j < 7; j++) {
        if (pb->has_velocity_limits && fabs(qd[j]) > sm_srs_of(pb)->velocity_max[j])
            f |= SM_FLAG_VELOCITY_LIMIT;
        if (pb->has_acceleration_limits && fabs(qdd[j]) > sm_srs_of(pb)->acceleration_max[j])
            f |= SM_FLAG_ACCEL_LIMIT;
    }
    return f;
}

void sm_srs_quaternion_of(const sm_mat3 *R, double q[4])
{
    const double(*m)[3] = R->m;
    double t = m[0][0] + m[1][1] + m[2][2];
    if (t > 0.0) {
        double s = 2.0 * sqrt(1.0 + t);
        q[0] = 0.25 * s, q[1] = (m[2][1] - m[1][2]) / s, q[2] = (m[0][2] - m[2][0]) / s, q[3] = (m[1][0] - m[0][1]) / s;
    } else if (m[0][0] > m[1][1] && m[0][0] > m[2][2]) {
        double s = 2.0 * sqrt(1.0 + m[0][0] - m[1][1] - m[2][2]);
        q[0] = (m[2][1] - m[1][2]) / s, q[1] = 0.25 * s, q[2] = (m[0][1] + m[1][0]) / s, q[3] = (m[0][2] + m[2][0]) / s;
    } else if (m[1][1] > m[2][2]) {
        double s = 2.0 * sqrt(1.0 + m[1][1] - m[0][0] - m[2][2]);
        q[0] = (m[0][2] - m[2][0]) / s, q[1] = (m[0][1] + m[1][0]) / s, q[2] = 0.25 * s, q[3] = (m[1][2] + m[2][1]) / s;
    } else {
        double s = 2.0 * sqrt(1.0 + m[2][2] - m[0][0] - m[1][1]);
        q[0] = (m[1][0] - m[0][1]) / s, q[1] = (m[0][2] + m[2][0]) / s, q[2] = (m[1][2] + m[2][1]) / s, q[3] = 0.25 * s;
    }
}

/* A sample of the plan in full: pose, joints in time, how far FK is from
 * the path. */
static void fill_sample(const sm_problem *pb, const sm_theta_poly *poly, int i, double psi, const double q[7],
                        sm_sample *s)
{
    const sm_srs_problem *sp = sm_srs_of(pb);
    const sm_srs_pose *ps = &sp->pose[i];
    double q_d[7], q_dd[7], sc[4];
    s->t = pb->tau[i] * pb->duration;
    s->r = pb->r[i];
    s->x = ps->flange.p.x, s->y = ps->flange.p.y, s->z = ps->flange.p.z;
    sm_srs_quaternion_of(&ps->flange.R, s->orientation);
    s->theta_g = psi;
    memcpy(s->q, q, 7 * sizeof *q);
    sm_srs_joint_derivs(pb, poly, pb->r[i], q, q_d, q_dd);
    sm_time_scaling(pb->timing, pb->tau[i], sc);
    sm_rates_in_time(sc, pb->duration, 7, q_d, q_dd, s->qd, s->qdd);
    sm_srs_skeleton sk;
    sm_srs_fk(&sp->arm, q, &sk);
    sm_vec3 miss = sm_v3_sub(sk.flange.p, ps->flange.p);
    s->position_error = sqrt(sm_v3_dot(miss, miss));
}

/* Everything about sample i at psi; q (when not NULL) gets its unwrapped
 * joints, carried on from prev (q_initial's at sample 0). */
static unsigned sample_flags(const sm_problem *pb, const sm_theta_poly *poly, int i, const double *prev, double *q,
                             sm_sample *fill, int collide, sm_vec3 *elbow)
{
    const sm_srs_problem *sp = sm_srs_of(pb);
    double psi = sm_theta_g_eval(poly, pb->r[i], NULL, NULL);
    unsigned f = pose_flags(pb, &sp->pose[i], psi, collide, elbow);
    if (!q)
        return f;
    /* the intervals decide a search; angles, once computed, are checked
     * unwrapped too, as a controller will run them (a joint past +-pi
     * between two samples is within its interval again after it) */
    joints_near(sp, &sp->pose[i].form, psi, prev, q);
    f |= limit_flags(pb, q);
    if (fill || pb->has_velocity_limits || pb->has_acceleration_limits) {
        sm_sample scratch, *s = fill ? fill : &scratch;
        fill_sample(pb, poly, i, psi, q, s);
        f |= rate_flags(pb, s->qd, s->qdd);
    }
    return f;
}

/* Whether a span's sweeps run: they hold its middle pose's links (each
 * within the larger deviation of the hull of the ends' links, which grow
 * by twice it) and its ends' links, so those need no tests of their own. */
int sm_srs_sweeps_run(const sm_problem *pb, int i)
{
    const sm_srs_problem *sp = sm_srs_of(pb);
    return sp->num_obstacles > 0 && !((sp->pose[i].fixed | sp->pose[i + 1].fixed) & SM_FLAG_UNREACHABLE);
}

/* The motion from sample i (elbow at ea, joints qa when known) to i + 1. */
static unsigned span_flags(const sm_problem *pb, const sm_theta_poly *poly, int i, sm_vec3 ea, sm_vec3 eb,
                           const double *qa)
{
    const sm_srs_problem *sp = sm_srs_of(pb);
    int n = pb->num_samples, sweeps = sm_srs_sweeps_run(pb, i);
    const sm_srs_pose *a = &sp->pose[i], *b = &sp->pose[i + 1], *m = &sp->pose[n + i];
    sm_vec3 em;
    double psi = sm_theta_g_eval(poly, 0.5 * (pb->r[i] + pb->r[i + 1]), NULL, NULL);
    unsigned f = pose_flags(pb, m, psi, !sweeps, &em);
    if (f & SM_FLAG_COLLISION)
        f = (f & ~(unsigned)SM_FLAG_COLLISION) | SM_FLAG_SWEPT_COLLISION;
    if (qa) {
        double q[7];
        joints_near(sp, &m->form, psi, qa, q);
        f |= limit_flags(pb, q);
    }
    if (!sweeps)
        return f;
    sm_vec3 de = sm_v3_sub(em, sm_v3_scale(sm_v3_add(ea, eb), 0.5));
    sm_vec3 dw = sm_v3_sub(m->wrist, sm_v3_scale(sm_v3_add(a->wrist, b->wrist), 0.5));
    double dev_e = sqrt(sm_v3_dot(de, de)), dev_w = sqrt(sm_v3_dot(dw, dw));
    sm_capsule3 upper_a = {sp->shoulder, ea, sp->radius[1]}, upper_b = {sp->shoulder, eb, sp->radius[1]};
    sm_capsule3 fore_a = {ea, a->wrist, sp->radius[2]}, fore_b = {eb, b->wrist, sp->radius[2]};
    if (sm_srs_sweep_hits(sp, upper_a, upper_b, 2.0 * dev_e) || sm_srs_sweep_hits(sp, fore_a, fore_b, 2.0 * fmax(dev_e, dev_w)))
        f |= SM_FLAG_SWEPT_COLLISION;
    return f;
}

/* Sample i and (swept) its span alone, for the feasibility probe. */
static unsigned probe_at(const sm_problem *pb, const sm_theta_poly *poly, int i, int swept)
{
    sm_vec3 ea, eb;
    unsigned f = sample_flags(pb, poly, i, NULL, NULL, NULL, !swept, &ea);
    if (f || !swept || i + 1 >= pb->num_samples)
        return f;
    sample_flags(pb, poly, i + 1, NULL, NULL, NULL, 0, &eb);
    return span_flags(pb, poly, i, ea, eb, NULL);
}

/* Whether the angles themselves are needed: output, rates, or limits
 * the intervals do not hold (alone). */
static int needs_angles(const sm_problem *pb, const sm_sample *samples)
{
    return samples || pb->has_velocity_limits || pb->has_acceleration_limits ||
           (pb->has_joint_limits && (!sm_srs_of(pb)->limits_by_intervals || sm_srs_of(pb)->limits_unwrapped));
}

/* A feasibility probe needs no angles, so it may visit the samples in any
 * order: outward from where the last one failed, where a neighbouring a6
 * most likely fails too, as the obstacle the elbow meets moves along the
 * path with a6.  Returns 1 at the first flagged sample or span. */
static int probe(const sm_problem *pb, const sm_theta_poly *poly, int swept)
{
    int n = pb->num_samples, start = *pb->probe_start < n ? *pb->probe_start : 0;
    for (int d = 0; d < n; d++)
        for (int side = 0; side < (d ? 2 : 1); side++) {
            int i = side ? start - d : start + d;
            if (i < 0 || i >= n)
                continue;
            if (probe_at(pb, poly, i, swept)) {
                *pb->probe_start = i;
                return 1;
            }
            if (SM_DEADLINE_CHECK_DUE(d, NULL, NULL) && sm_deadline_passed(pb->deadline))
                return n;
        }
    return 0;
}

int sm_srs_evaluate(const sm_problem *pb, double a6, sm_sample *samples, int give_up_after, unsigned *flags,
                    int swept)
{
    if (!samples && !flags && sm_deadline_passed(pb->deadline))
        return pb->num_samples; /* the deadline's pessimistic answer */
    sm_theta_poly poly = sm_theta_g_coeffs(a6, pb->theta_i, pb->theta_f);
    int n = pb->num_samples, angles = needs_angles(pb, samples), violations = 0;
    /* A probe's no stands whatever else is checked: a search that needs
     * the angles takes it first, and goes on to them only past it. */
    if (!samples && !flags && give_up_after == 0 && pb->probe_start) {
        int hit = probe(pb, &poly, swept);
        if (hit || !angles)
            return hit;
    }
    /* a search with swept checks leaves the samples' links to the sweeps */
    int collide = !swept || samples || flags;
    double q[2][7];
    sm_vec3 elbow[2];
    unsigned all = 0, f = sample_flags(pb, &poly, 0, pb->q_initial, angles ? q[0] : NULL,
                                       samples ? &samples[0] : NULL, collide, &elbow[0]);
    for (int i = 0; i < n; i++) {
        int now = i & 1, next = now ^ 1;
        unsigned f_next = 0;
        if (i + 1 < n)
            f_next = sample_flags(pb, &poly, i + 1, q[now], angles ? q[next] : NULL, samples ? &samples[i + 1] : NULL,
                                  collide, &elbow[next]);
        if (swept && i + 1 < n)
            f |= span_flags(pb, &poly, i, elbow[now], elbow[next], angles ? q[now] : NULL);
        if (samples)
            samples[i].flags = f;
        violations += f != 0;
        all |= f;
        if (violations > give_up_after && !samples)
            break;
        if (SM_DEADLINE_CHECK_DUE(i, samples, flags) && sm_deadline_passed(pb->deadline))
            return n;
        f = f_next;
    }
    if (flags)
        *flags = all;
    return violations;
}

/* The largest, over the samples, of how far the wrist is out of reach
 * (c4 past 1, times the arm's length), how deep a link is in an obstacle,
 * and how far psi is from the joint limits' intervals, or a joint past
 * its limit (times the arm's length).  Zero where no sample is flagged,
 * SINGULAR aside. */
/* Sample i's terms that need no joint angle: reach, collisions and (as
 * intervals) the limits; the map's measure at a region's edge. */
static double pose_violation(const sm_problem *pb, const sm_srs_pose *ps, double psi)
{
    const sm_srs_problem *sp = sm_srs_of(pb);
    sm_vec3 e = sm_srs_elbow_at(ps, sin(psi), cos(psi));
    sm_capsule3 upper = {sp->shoulder, e, sp->radius[1]}, fore = {e, ps->wrist, sp->radius[2]};
    double worst = fmax(0.0, fabs(ps->c4) - 1.0) * sp->reach;
    worst = fmax(worst, fmax(ps->fixed_depth, fmax(sm_srs_link_depth(sp, &upper), sm_srs_link_depth(sp, &fore))));
    if (pb->has_joint_limits && sp->limits_by_intervals)
        worst = fmax(worst, sp->reach * sm_srs_psi_excess(sp, ps, psi));
    return worst;
}

double sm_srs_sample_violation(const sm_problem *pb, int i, double a6)
{
    sm_theta_poly poly = sm_theta_g_coeffs(a6, pb->theta_i, pb->theta_f);
    return pose_violation(pb, &sm_srs_of(pb)->pose[i], sm_theta_g_eval(&poly, pb->r[i], NULL, NULL));
}

double sm_srs_violation(const sm_problem *pb, double a6)
{
    const sm_srs_problem *sp = sm_srs_of(pb);
    sm_theta_poly poly = sm_theta_g_coeffs(a6, pb->theta_i, pb->theta_f);
    double worst = 0.0, q[7], prev[7];
    memcpy(prev, pb->q_initial, sizeof prev);
    for (int i = 0; i < pb->num_samples; i++) {
        const sm_srs_pose *ps = &sp->pose[i];
        double psi = sm_theta_g_eval(&poly, pb->r[i], NULL, NULL);
        worst = fmax(worst, pose_violation(pb, ps, psi));
        if (pb->has_joint_limits && (!sp->limits_by_intervals || sp->limits_unwrapped)) {
            joints_near(sp, &ps->form, psi, prev, q);
            for (int j = 0; j < 7; j++)
                worst = fmax(worst, sp->reach * fmax(sp->joint_min[j] - q[j], q[j] - sp->joint_max[j]));
            memcpy(prev, q, sizeof prev);
        }
    }
    return worst;
}

