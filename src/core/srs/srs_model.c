/* The seven-joint SRS arm behind the planner's arm interface
 * (docs/seven-joint.md): the arm angle psi takes theta_g's place.
 *
 * What does not depend on psi is computed once per pose of the path (the
 * samples, and the middles of the spans between them): the flange, the
 * wrist, reach, q4, the base's and the hand's links, and psi's forms.  The
 * shoulder and the wrist do not move with psi; the elbow turns about the
 * line between them, E(psi) = S + e1 sin psi + e2 cos psi + e3, so a
 * candidate's collisions need neither IK nor FK.  The joint limits are
 * closed-form psi intervals per pose (srs.c), when every limit lies inside
 * (-pi, pi): there an angle within its limits is within them unwrapped too,
 * unless it passed +-pi between two checked poses, which the plan's
 * unwrapped angles show (planner.c then has the search check them too).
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
#include "map.h"
#include "path.h"
#include "srs.h"
#include "srs_model.h"
#include "theta.h"
#include "timing.h"
#include "vec3.h"

/* cos(SM_SRS_SINGULAR): |q2| or |q6| below the guard is cos q2 or cos q6 above it. */
#define SINGULAR_COS 0.99999950000004167

static int grow(void **p, int *capacity, int need, size_t size)
{
    if (need <= *capacity)
        return 1;
    void *bigger = realloc(*p, size * (size_t)need);
    if (!bigger)
        return 0;
    *p = bigger;
    *capacity = need;
    return 1;
}

void sm_srs_problem_free(sm_srs_problem *sp)
{
    free(sp->pose);
    free(sp->intervals);
    free(sp->obstacles);
    free(sp->bound_radius);
    free(sp->bound_center);
    memset(sp, 0, sizeof *sp);
}

static const sm_srs *robot_arm(const sm_request *req)
{
    return req->robot == SM_ROBOT_IIWA14 ? &SM_IIWA14 : req->robot == SM_ROBOT_IIWA7 ? &SM_IIWA7 : NULL;
}

/* ---- collisions ---- */

/* The broadphase: whether the capsule may touch obstacle j.  A sphere's
 * test is exact and as cheap as any bound (collision3.c); for the others,
 * the spheres about the two. */
static int may_touch(const sm_srs_problem *sp, int j, const sm_capsule3 *c)
{
    if (sp->obstacles[j].kind == SM_SHAPE3_SPHERE)
        return sm_capsule3_hits(c, &sp->obstacles[j]);
    sm_vec3 mid = sm_v3_scale(sm_v3_add(c->a, c->b), 0.5), d = sm_v3_sub(sp->bound_center[j], mid);
    sm_vec3 ab = sm_v3_sub(c->b, c->a);
    double reach = 0.5 * sqrt(sm_v3_dot(ab, ab)) + c->radius + sp->bound_radius[j];
    return sm_v3_dot(d, d) <= reach * reach * (1.0 + 1e-9);
}

static int link_hits(const sm_srs_problem *sp, const sm_capsule3 *c)
{
    for (int j = 0; j < sp->num_obstacles; j++)
        if (may_touch(sp, j, c) && (sp->obstacles[j].kind == SM_SHAPE3_SPHERE || sm_capsule3_hits(c, &sp->obstacles[j])))
            return 1;
    return 0;
}

static double link_depth(const sm_srs_problem *sp, const sm_capsule3 *c)
{
    double depth = 0.0;
    for (int j = 0; j < sp->num_obstacles; j++)
        if (may_touch(sp, j, c))
            depth = fmax(depth, sm_capsule3_penetration(c, &sp->obstacles[j]));
    return depth;
}

static sm_vec3 midpoint(sm_vec3 a, sm_vec3 b) { return sm_v3_scale(sm_v3_add(a, b), 0.5); }

/* The hull of a link's capsules at a span's ends, both grown.  It lies
 * within the capsule between the middles of the ends' chords, grown by
 * half the longer chord: the broadphase's capsule. */
static int sweep_hits(const sm_srs_problem *sp, sm_capsule3 from, sm_capsule3 to, double grown)
{
    if (sp->num_obstacles == 0)
        return 0;
    from.radius += grown;
    to.radius += grown;
    sm_vec3 da = sm_v3_sub(to.a, from.a), db = sm_v3_sub(to.b, from.b);
    double half = 0.5 * sqrt(fmax(sm_v3_dot(da, da), sm_v3_dot(db, db))) * (1.0 + 1e-9);
    sm_capsule3 around = {midpoint(from.a, to.a), midpoint(from.b, to.b), from.radius + half};
    for (int j = 0; j < sp->num_obstacles; j++)
        if (may_touch(sp, j, &around) && sm_sweep3_hits(&from, &to, &sp->obstacles[j]))
            return 1;
    return 0;
}

/* ---- the poses ---- */

static sm_vec3 elbow_at(const sm_srs_pose *ps, double s, double c)
{
    return sm_v3_add(sm_v3_add(sm_v3_scale(ps->elbow[0], s), sm_v3_scale(ps->elbow[1], c)), ps->elbow[2]);
}

/* The links that do not move with psi: base to shoulder, wrist to flange. */
static sm_capsule3 base_link(const sm_srs_problem *sp) { return (sm_capsule3){sm_v3(0, 0, 0), sp->shoulder, sp->radius[0]}; }
static sm_capsule3 hand_link(const sm_srs_problem *sp, const sm_srs_pose *ps)
{
    return (sm_capsule3){ps->wrist, ps->flange.p, sp->radius[3]};
}

static void pose_setup(sm_srs_problem *sp, double r, sm_srs_pose *ps)
{
    const sm_srs *arm = &sp->arm;
    ps->flange.p = sm_path3_eval(&sp->path, r);
    ps->flange.R = sm_orientation_at(&sp->R_i, &sp->R_f, r);
    sm_srs_form_of(arm, &ps->flange, sp->gc.gc4, &ps->form);
    const sm_srs_form f = ps->form;
    ps->wrist = sm_v3_sub(ps->flange.p, sm_v3_scale(sm_m3_column(&ps->flange.R, 2), arm->d_wf));
    for (int k = 0; k < 3; k++) {
        ps->elbow[k] = sm_v3_scale(sm_m3_column(&f.r03[k], 1), arm->d_se);
        ps->cos_q6[k] = f.r47[k].m[2][2];
    }
    ps->elbow[2] = sm_v3_add(ps->elbow[2], sp->shoulder);
    ps->amp_q2 = SM_BALL_SLACK * hypot(ps->elbow[0].z, ps->elbow[1].z) / arm->d_se;
    ps->amp_q6 = SM_BALL_SLACK * hypot(ps->cos_q6[0], ps->cos_q6[1]);
    ps->c4 = f.c4;
    sm_vec3 x = sm_v3_sub(ps->wrist, sp->shoulder);
    double L = sqrt(sm_v3_dot(x, x));
    ps->fixed = fabs(f.c4) <= 1.0 ? 0u : SM_FLAG_UNREACHABLE;
    if (!ps->fixed && (fabs(f.q4) < SM_SRS_SINGULAR || !(L > 0.0) || !(hypot(x.x, x.y) >= SM_SRS_SINGULAR * L)))
        ps->fixed = SM_FLAG_SINGULAR;
    sm_capsule3 base = base_link(sp), hand = hand_link(sp, ps);
    if (link_hits(sp, &base) || link_hits(sp, &hand))
        ps->fixed |= SM_FLAG_COLLISION;
    ps->fixed_depth = fmax(link_depth(sp, &base), link_depth(sp, &hand));
    ps->num_intervals = 0;
}

/* The psi within the joint limits at the pose, into the problem's list. */
static int pose_intervals(sm_srs_problem *sp, sm_srs_pose *ps)
{
    sm_interval v[SM_SRS_MAX_LIMIT_INTERVALS];
    int truncated;
    int n = sm_srs_limit_intervals(&sp->arm, &ps->flange, sp->gc, sp->joint_min, sp->joint_max, v,
                                   SM_SRS_MAX_LIMIT_INTERVALS, &truncated);
    if (truncated || !grow((void **)&sp->intervals, &sp->interval_capacity, sp->num_intervals + n, sizeof *v))
        return 0;
    if (n > 0) /* none: the list may still be NULL */
        memcpy(sp->intervals + sp->num_intervals, v, sizeof *v * (size_t)n);
    ps->first_interval = sp->num_intervals;
    ps->num_intervals = n;
    sp->num_intervals += n;
    return 1;
}

/* The link to the hand over span i: the hull of its ends grown as the
 * moving links' are (it does not move with psi). */
static void hand_sweep(sm_srs_problem *sp, const sm_srs_pose *a, const sm_srs_pose *b, sm_srs_pose *mid)
{
    sm_vec3 dw = sm_v3_sub(mid->wrist, sm_v3_scale(sm_v3_add(a->wrist, b->wrist), 0.5));
    sm_vec3 dp = sm_v3_sub(mid->flange.p, sm_v3_scale(sm_v3_add(a->flange.p, b->flange.p), 0.5));
    double grown = 2.0 * sqrt(fmax(sm_v3_dot(dw, dw), sm_v3_dot(dp, dp)));
    if (sweep_hits(sp, hand_link(sp, a), hand_link(sp, b), grown))
        mid->fixed |= SM_FLAG_SWEPT_COLLISION;
}

static int obstacles_setup(sm_srs_problem *sp, const sm_srs_request *in)
{
    int n = in->num_obstacles;
    if (!grow((void **)&sp->obstacles, &sp->obstacle_capacity, n, sizeof *sp->obstacles))
        return 0;
    int cap = sp->obstacle_capacity;
    double *radius = realloc(sp->bound_radius, sizeof *radius * (size_t)(cap ? cap : 1));
    if (radius)
        sp->bound_radius = radius;
    sm_vec3 *center = realloc(sp->bound_center, sizeof *center * (size_t)(cap ? cap : 1));
    if (center)
        sp->bound_center = center;
    if (!radius || !center)
        return 0;
    sp->num_obstacles = n;
    for (int j = 0; j < n; j++) {
        sm_shape3_of(&in->obstacles[j], &sp->obstacles[j]);
        sp->bound_radius[j] = sm_shape3_bound(&sp->obstacles[j], &sp->bound_center[j]);
    }
    return 1;
}

static void arm_setup(sm_problem *pb, sm_srs_problem *sp, const sm_request *req)
{
    const sm_srs_request *in = &req->srs;
    const sm_srs *known = robot_arm(req);
    sp->arm = known ? *known : (sm_srs){in->d_bs, in->d_se, in->d_ew, in->d_wf};
    sp->gc = sm_srs_config_of(in->q_initial);
    sp->shoulder = sm_v3(0, 0, sp->arm.d_bs);
    for (int k = 0; k < 4; k++)
        sp->radius[k] = in->link_radius[k] + req->clearance;
    sp->reach = sp->arm.d_bs + sp->arm.d_se + sp->arm.d_ew + sp->arm.d_wf;
    memcpy(pb->q_initial, in->q_initial, sizeof in->q_initial);
    memcpy(sp->joint_min, in->joint_min, sizeof sp->joint_min);
    memcpy(sp->joint_max, in->joint_max, sizeof sp->joint_max);
    memcpy(sp->velocity_max, in->velocity_max, sizeof sp->velocity_max);
    memcpy(sp->acceleration_max, in->acceleration_max, sizeof sp->acceleration_max);
    sp->limits_by_intervals = req->has_joint_limits;
    sp->limits_unwrapped = 0;
    for (int j = 0; j < 7; j++)
        if (!(sp->joint_min[j] > -SM_PI && sp->joint_max[j] < SM_PI))
            sp->limits_by_intervals = 0;
    sm_srs_skeleton a, b;
    sm_srs_fk(&sp->arm, in->q_initial, &a);
    sm_srs_fk(&sp->arm, in->q_final, &b);
    sp->R_i = a.flange.R;
    sp->R_f = b.flange.R;
    sm_path3_init(&sp->path, req->path_kind, in->points, in->num_points);
    pb->theta_i = sm_srs_arm_angle(&sp->arm, in->q_initial);
    pb->theta_f = sm_srs_arm_angle(&sp->arm, in->q_final);
}

int sm_srs_setup(sm_problem *pb, sm_srs_problem *sp, const sm_request *req)
{
    int n = pb->num_samples, poses = 2 * n - 1;
    arm_setup(pb, sp, req);
    if (!obstacles_setup(sp, &req->srs) || !grow((void **)&sp->pose, &sp->pose_capacity, poses, sizeof *sp->pose))
        return 0;
    sp->num_intervals = 0;
    for (int i = 0; i < poses; i++) {
        double r = i < n ? pb->r[i] : 0.5 * (pb->r[i - n] + pb->r[i - n + 1]);
        pose_setup(sp, r, &sp->pose[i]);
        if (sp->limits_by_intervals && !pose_intervals(sp, &sp->pose[i]))
            sp->limits_by_intervals = 0; /* more intervals than kept: the angles decide */
        if (i >= n)
            hand_sweep(sp, &sp->pose[i - n], &sp->pose[i - n + 1], &sp->pose[i]);
    }
    return 1;
}

/* ---- one candidate ---- */

/* psi in [-pi, pi] (remainder is a slow call, and psi mostly is already). */
static double wrapped(double psi) { return psi >= -SM_PI && psi <= SM_PI ? psi : remainder(psi, SM_TWO_PI); }

static int psi_allowed(const sm_srs_problem *sp, const sm_srs_pose *ps, double psi)
{
    double w = wrapped(psi);
    const sm_interval *v = sp->intervals + ps->first_interval;
    for (int k = 0; k < ps->num_intervals; k++)
        if (w >= v[k].lo && w <= v[k].hi)
            return 1;
    return 0;
}

/* How far psi is from the nearest psi within the limits (pi: none). */
static double psi_excess(const sm_srs_problem *sp, const sm_srs_pose *ps, double psi)
{
    double w = wrapped(psi), best = SM_PI;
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
    double s = sin(psi), c = cos(psi), guard = SINGULAR_COS;
    *elbow = elbow_at(ps, s, c);
    if (f & SM_FLAG_UNREACHABLE)
        return f;
    double cos_q2 = (elbow->z - sp->shoulder.z) / sp->arm.d_se;
    double cos_q6 = ps->cos_q6[0] * s + ps->cos_q6[1] * c + ps->cos_q6[2];
    if (cos_q2 > guard || cos_q6 > guard)
        f |= SM_FLAG_SINGULAR;
    if (pb->has_joint_limits && sp->limits_by_intervals && !psi_allowed(sp, ps, psi))
        f |= SM_FLAG_JOINT_LIMIT;
    sm_capsule3 upper = {sp->shoulder, *elbow, sp->radius[1]}, fore = {*elbow, ps->wrist, sp->radius[2]};
    if (collide && (link_hits(sp, &upper) || link_hits(sp, &fore)))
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

static void joint_derivs(const sm_problem *pb, const sm_theta_poly *poly, double r, const double q[7],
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

static void quaternion_of(const sm_mat3 *R, double q[4])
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
    quaternion_of(&ps->flange.R, s->orientation);
    s->theta_g = psi;
    memcpy(s->q, q, 7 * sizeof *q);
    joint_derivs(pb, poly, pb->r[i], q, q_d, q_dd);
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
static int sweeps_run(const sm_problem *pb, int i)
{
    const sm_srs_problem *sp = sm_srs_of(pb);
    return sp->num_obstacles > 0 && !((sp->pose[i].fixed | sp->pose[i + 1].fixed) & SM_FLAG_UNREACHABLE);
}

/* The motion from sample i (elbow at ea, joints qa when known) to i + 1. */
static unsigned span_flags(const sm_problem *pb, const sm_theta_poly *poly, int i, sm_vec3 ea, sm_vec3 eb,
                           const double *qa)
{
    const sm_srs_problem *sp = sm_srs_of(pb);
    int n = pb->num_samples, sweeps = sweeps_run(pb, i);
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
    if (sweep_hits(sp, upper_a, upper_b, 2.0 * dev_e) || sweep_hits(sp, fore_a, fore_b, 2.0 * fmax(dev_e, dev_w)))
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

static int srs_evaluate(const sm_problem *pb, double a6, sm_sample *samples, int give_up_after, unsigned *flags,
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
    sm_vec3 e = elbow_at(ps, sin(psi), cos(psi));
    sm_capsule3 upper = {sp->shoulder, e, sp->radius[1]}, fore = {e, ps->wrist, sp->radius[2]};
    double worst = fmax(0.0, fabs(ps->c4) - 1.0) * sp->reach;
    worst = fmax(worst, fmax(ps->fixed_depth, fmax(link_depth(sp, &upper), link_depth(sp, &fore))));
    if (pb->has_joint_limits && sp->limits_by_intervals)
        worst = fmax(worst, sp->reach * psi_excess(sp, ps, psi));
    return worst;
}

static double srs_sample_violation(const sm_problem *pb, int i, double a6)
{
    sm_theta_poly poly = sm_theta_g_coeffs(a6, pb->theta_i, pb->theta_f);
    return pose_violation(pb, &sm_srs_of(pb)->pose[i], sm_theta_g_eval(&poly, pb->r[i], NULL, NULL));
}

static double srs_violation(const sm_problem *pb, double a6)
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

/* ---- balls of a6: the map's proofs (map.c) ----
 *
 * psi(r; a6) = b(r) + a6 phi(r), phi(r) = r^3 (r - 1)^3: within rho of a6,
 * psi at r moves by |phi(r)| rho at most (dpsi), the elbow, and so every
 * point of the upper arm and the forearm, by at most rho_e dpsi, rho_e
 * the radius of the elbow's circle about the shoulder-wrist axis; cos q2
 * and cos q6 by their sinusoids' amplitudes times dpsi.  A check proven
 * with its links grown by that (and a margin above rounding), with those
 * margins to the singular guard, and psi's interval inside one of the
 * limits' intervals, holds for every a6 of the ball. */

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
    const double guard = SINGULAR_COS;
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
    double s = sin(psi), c = cos(psi), w = wrapped(psi);
    if (!(singular_margin(sp, ps, s, c) >= dpsi))
        return 0;
    if (pb->has_joint_limits && !interval_holds(sp, ps, w - dpsi, w + dpsi))
        return 0;
    if (!collide || sp->num_obstacles == 0)
        return 1;
    sm_vec3 e = elbow_at(ps, s, c);
    double grow = dpsi > 0.0 ? elbow_circle(ps) * dpsi + SM_BALL_MARGIN * sp->reach : 0.0;
    sm_capsule3 upper = {sp->shoulder, e, sp->radius[1] + grow}, fore = {e, ps->wrist, sp->radius[2] + grow};
    return !link_hits(sp, &upper) && !link_hits(sp, &fore);
}

/* |sm_a6_weight(r)|, with the factors rounded in another order: kept, for
 * the seven-joint map's radii and so exact's answers are those of this
 * order to the bit (sm_a6_weight's moves srs-elbow-obstacle's exact a6 by
 * 1.3e-13, within SM_BOUNDARY_TOL). */
static double phi_of(double r) { return fabs(r * r * r * (r - 1.0) * (r - 1.0) * (r - 1.0)); }

/* How far psi at r moves within rho of a6, with an absolute margin above
 * psi's own rounding, which a relative slack alone misses for small balls. */
static double swing(double r, double rho) { return rho > 0.0 ? SM_BALL_SLACK * phi_of(r) * rho + 1e-12 : 0.0; }

static int srs_sample_ball(const sm_problem *pb, int i, double a6, double rho)
{
    sm_theta_poly poly = sm_theta_g_coeffs(a6, pb->theta_i, pb->theta_f);
    double r = pb->r[i];
    return pose_ball(pb, &sm_srs_of(pb)->pose[i], sm_theta_g_eval(&poly, r, NULL, NULL), swing(r, rho), 1);
}

/* A span over the ball: its ends' and middle's own checks, and the sweeps
 * grown by how far the ends' links and the middle's deviation can move. */
static int srs_span_ball(const sm_problem *pb, int i, double a6, double rho)
{
    const sm_srs_problem *sp = sm_srs_of(pb);
    int n = pb->num_samples, sweeps = sweeps_run(pb, i);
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
    sm_vec3 ea = elbow_at(a, sin(psi[0]), cos(psi[0])), eb = elbow_at(b, sin(psi[2]), cos(psi[2]));
    sm_vec3 em = elbow_at(m, sin(psi[1]), cos(psi[1]));
    double circle = fmax(elbow_circle(a), fmax(elbow_circle(b), elbow_circle(m)));
    double move = rho > 0.0 ? circle * fmax(d[0], d[2]) + SM_BALL_MARGIN * sp->reach : 0.0;
    double drift = circle * (d[1] + 0.5 * (d[0] + d[2]));
    sm_vec3 de = sm_v3_sub(em, midpoint(ea, eb)), dw = sm_v3_sub(m->wrist, midpoint(a->wrist, b->wrist));
    double dev_e = sqrt(sm_v3_dot(de, de)) + drift, dev_w = sqrt(sm_v3_dot(dw, dw));
    sm_capsule3 upper_a = {sp->shoulder, ea, sp->radius[1]}, upper_b = {sp->shoulder, eb, sp->radius[1]};
    sm_capsule3 fore_a = {ea, a->wrist, sp->radius[2]}, fore_b = {eb, b->wrist, sp->radius[2]};
    return !sweep_hits(sp, upper_a, upper_b, 2.0 * dev_e + move) &&
           !sweep_hits(sp, fore_a, fore_b, 2.0 * fmax(dev_e, dev_w) + move);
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
    double s = sin(psi), c = cos(psi), w = wrapped(psi), room = singular_margin(sp, ps, s, c);
    if (pb->has_joint_limits)
        room = fmin(room, interval_room(sp, ps, w));
    sm_vec3 e = elbow_at(ps, s, c);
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
        if (span ? srs_span_ball(pb, i, a6, rho) : srs_sample_ball(pb, i, a6, rho))
            return rho;
    return 0.0;
}

static double srs_sample_radius(const sm_problem *pb, int i, double a6, double rho_max)
{
    sm_theta_poly poly = sm_theta_g_coeffs(a6, pb->theta_i, pb->theta_f);
    double r = pb->r[i], phi = phi_of(r), psi = sm_theta_g_eval(&poly, r, NULL, NULL);
    if (!srs_sample_ball(pb, i, a6, 0.0))
        return 0.0;
    if (phi == 0.0) /* the ends: psi does not depend on a6 */
        return rho_max;
    return largest(pb, i, a6, fmin(rho_max, 0.5 * pose_room(pb, &sm_srs_of(pb)->pose[i], psi) / phi), 0);
}

static double srs_span_radius(const sm_problem *pb, int i, double a6, double rho_max)
{
    const sm_srs_problem *sp = sm_srs_of(pb);
    sm_theta_poly poly = sm_theta_g_coeffs(a6, pb->theta_i, pb->theta_f);
    double r[3] = {pb->r[i], 0.5 * (pb->r[i] + pb->r[i + 1]), pb->r[i + 1]}, rho = rho_max;
    const sm_srs_pose *ps[3] = {&sp->pose[i], &sp->pose[pb->num_samples + i], &sp->pose[i + 1]};
    if (!srs_span_ball(pb, i, a6, 0.0))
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
    if (pb->has_joint_limits && !psi_allowed(sp, ps, psi))
        stuck = psi_excess(sp, ps, psi) / SM_BALL_SLACK;
    sm_vec3 e = elbow_at(ps, sin(psi), cos(psi));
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
static double srs_sample_blocked(const sm_problem *pb, int i, double a6)
{
    const sm_srs_problem *sp = sm_srs_of(pb);
    sm_theta_poly poly = sm_theta_g_coeffs(a6, pb->theta_i, pb->theta_f);
    double rho = pose_blocked(pb, &sp->pose[i], pb->r[i], &poly);
    if (pb->swept && i + 1 < pb->num_samples)
        rho = fmax(rho, pose_blocked(pb, &sp->pose[pb->num_samples + i], 0.5 * (pb->r[i] + pb->r[i + 1]), &poly));
    return rho;
}

/* With the limits as intervals the proofs cover them; rates they do not. */
static int srs_map_applies(const sm_problem *pb)
{
    return !pb->has_velocity_limits && !pb->has_acceleration_limits &&
           (!pb->has_joint_limits || sm_srs_of(pb)->limits_by_intervals);
}

/* ---- the shortest duration ----
 * The planar arm's is proven between the samples by bounds on its closed
 * form's derivatives; this IK has no compact derivative.  So the duration
 * is found on the motion itself, whatever the samples: the need (the
 * largest over the joints of |q̇| / v_max and √(|q̈| / a_max) at T = 1) on
 * a grid of DURATION_GRID instants and at the samples, then the
 * DURATION_PEAKS highest peaks of the grid refined by golden-section search
 * between their neighbours (a narrow one, near a singular pose, can rise
 * far above its grid points), with a margin of DURATION_TOL.  A close
 * estimate, not a proof: checks never say swept_rates. */
#define DURATION_GRID 2048
#define DURATION_PEAKS 64
#define DURATION_ITERATIONS 48
#define DURATION_TOL 1e-6

typedef struct {
    double need; /* the largest duration an instant needs so far */
    int joint;
    unsigned limit;
} duration_need;

/* The need at tau (0 where the path is out of reach: no rates, and the
 * plan is infeasible anyway); d, if not NULL, takes it if larger. */
static double need_at(const sm_problem *pb, const sm_theta_poly *poly, double tau, duration_need *d)
{
    const sm_srs_problem *sp = sm_srs_of(pb);
    double sc[4], q[7], q_d[7], q_dd[7], qd[7], qdd[7], most = 0.0;
    sm_time_scaling(pb->timing, tau, sc);
    sm_pose3 flange = {sm_orientation_at(&sp->R_i, &sp->R_f, sc[0]), sm_path3_eval(&sp->path, sc[0])};
    sm_srs_form f;
    sm_srs_form_of(&sp->arm, &flange, sp->gc.gc4, &f);
    if (!(fabs(f.c4) <= 1.0))
        return 0.0;
    sm_srs_joints_at(&f, sm_theta_g_eval(poly, sc[0], NULL, NULL), sp->gc, q);
    joint_derivs(pb, poly, sc[0], q, q_d, q_dd);
    sm_rates_in_time(sc, 1.0, 7, q_d, q_dd, qd, qdd);
    for (int j = 0; j < 7; j++) {
        double v = pb->has_velocity_limits ? fabs(qd[j]) / sp->velocity_max[j] : 0.0;
        double a = pb->has_acceleration_limits ? sqrt(fabs(qdd[j]) / sp->acceleration_max[j]) : 0.0;
        if (d && v > d->need)
            *d = (duration_need){v, j, SM_FLAG_VELOCITY_LIMIT};
        if (d && a > d->need)
            *d = (duration_need){a, j, SM_FLAG_ACCEL_LIMIT};
        most = fmax(most, fmax(v, a));
    }
    return most;
}

/* The highest need on [lo, hi] about a grid peak, by golden-section search. */
static void refine_peak(const sm_problem *pb, const sm_theta_poly *poly, double lo, double hi, duration_need *d)
{
    const double g = 0.5 * (sqrt(5.0) - 1.0);
    double a = hi - g * (hi - lo), b = lo + g * (hi - lo);
    double fa = need_at(pb, poly, a, d), fb = need_at(pb, poly, b, d);
    for (int k = 0; k < DURATION_ITERATIONS; k++) {
        if (fa >= fb) {
            hi = b, b = a, fb = fa;
            a = hi - g * (hi - lo);
            fa = need_at(pb, poly, a, d);
        } else {
            lo = a, a = b, fa = fb;
            b = lo + g * (hi - lo);
            fb = need_at(pb, poly, b, d);
        }
    }
}

static int srs_shortest_duration(const sm_problem *pb, double a6, double *duration, double *lower, int *joint,
                                 unsigned *limit)
{
    sm_theta_poly poly = sm_theta_g_coeffs(a6, pb->theta_i, pb->theta_f);
    duration_need d = {0.0, 0, SM_FLAG_VELOCITY_LIMIT};
    double grid[DURATION_GRID + 1];
    for (int i = 0; i < pb->num_samples; i++)
        need_at(pb, &poly, pb->tau[i], &d);
    for (int k = 0; k <= DURATION_GRID; k++)
        grid[k] = need_at(pb, &poly, (double)k / DURATION_GRID, &d);
    int peak[DURATION_PEAKS], peaks = 0;
    for (int k = 0; k <= DURATION_GRID; k++) { /* the highest local maxima, highest first */
        int up = k == 0 || grid[k] >= grid[k - 1], down = k == DURATION_GRID || grid[k] >= grid[k + 1];
        if (!(up && down) || (peaks == DURATION_PEAKS && grid[k] <= grid[peak[peaks - 1]]))
            continue;
        int at = peaks < DURATION_PEAKS ? peaks++ : peaks - 1;
        for (; at > 0 && grid[peak[at - 1]] < grid[k]; at--)
            peak[at] = peak[at - 1];
        peak[at] = k;
    }
    for (int p = 0; p < peaks; p++) {
        int k = peak[p];
        refine_peak(pb, &poly, (double)(k > 0 ? k - 1 : 0) / DURATION_GRID,
                    (double)(k < DURATION_GRID ? k + 1 : DURATION_GRID) / DURATION_GRID, &d);
    }
    *lower = d.need;
    *duration = d.need * (1.0 + DURATION_TOL);
    *joint = d.joint;
    *limit = d.limit;
    return 0;
}

/* ---- the model's remaining slots ---- */

static void *srs_create(void) { return calloc(1, sizeof(sm_srs_problem)); }

static void srs_destroy(void *state)
{
    if (!state)
        return;
    sm_srs_problem_free(state);
    free(state);
}

static int srs_setup(sm_problem *pb, void *state, const sm_request *req)
{
    pb->arm_state = state;
    return sm_srs_setup(pb, state, req);
}

/* A seven-joint plan keeps q_initial's global configuration, q_final's too
 * (validated), so it ends on q_final or on the same pose with other labels,
 * up to what pose_tolerance lets FK(q_final) differ from the path's end;
 * anything further (0.05 rad) is not q_final. */
sm_goal_match sm_srs_goal_of(const double q_end[7], const double q_final[7], int turns[7])
{
    int wrapped = 0, other = 0;
    for (int j = 0; j < 7; j++) {
        turns[j] = (int)nearbyint((q_end[j] - q_final[j]) / SM_TWO_PI);
        wrapped |= turns[j] != 0;
        other |= !(fabs(q_end[j] - q_final[j] - SM_TWO_PI * turns[j]) <= 0.05);
    }
    return other ? SM_GOAL_OTHER_BRANCH : wrapped ? SM_GOAL_WRAPPED : SM_GOAL_REACHED;
}

static sm_goal_match srs_goal(const sm_problem *pb, const sm_request *req, const double *q_end, int *turns)
{
    (void)pb;
    return sm_srs_goal_of(q_end, req->srs.q_final, turns);
}

static void srs_goal_missed(const sm_result *res, char *buf, size_t len)
{
    const double *q = res->q_final;
    snprintf(buf, len,
             "q_final: not reached: the plan ends at q = (%.6g, %.6g, %.6g, %.6g, %.6g, %.6g, %.6g), more than "
             "0.05 rad from it in some joint", q[0], q[1], q[2], q[3], q[4], q[5], q[6]);
}

/* A search on the limits' psi intervals can miss a joint that passes +-pi,
 * and so its limits, between two checked poses; the plan's unwrapped
 * angles then flag it.  When the search's own test passed what the plan
 * flags, the search is to run again checking the unwrapped angles as well
 * (the intervals first, a quick no). */
static int srs_recheck(sm_problem *pb, double a6, const sm_result *res)
{
    sm_srs_problem *sp = sm_srs_of(pb);
    if (!sp->limits_by_intervals || sp->limits_unwrapped || !(res->flags & SM_FLAG_JOINT_LIMIT) ||
        srs_evaluate(pb, a6, NULL, 0, NULL, pb->swept) != 0)
        return 0;
    sp->limits_unwrapped = 1;
    return 1;
}

static void srs_forward(const sm_problem *pb, const double *q, double position[3], double orientation[4],
                        double *redundancy)
{
    sm_srs_skeleton sk;
    sm_srs_fk(&sm_srs_of(pb)->arm, q, &sk);
    position[0] = sk.flange.p.x, position[1] = sk.flange.p.y, position[2] = sk.flange.p.z;
    quaternion_of(&sk.flange.R, orientation);
    *redundancy = sm_srs_arm_angle(&sm_srs_of(pb)->arm, q);
}

const sm_arm_model SM_SRS_MODEL = {
    .name = "srs",
    .redundancy = "psi",
    .joints = 7,
    .validate = sm_srs_request_validate,
    .validate_poses = sm_srs_poses_validate,
    .sample_work = sm_srs_sample_work,
    .robot_defaults = sm_srs_robot_defaults,
    .create = srs_create,
    .destroy = srs_destroy,
    .setup = srs_setup,
    .evaluate = srs_evaluate,
    .violation = srs_violation,
    .sample_violation = srs_sample_violation,
    .sample_ball = srs_sample_ball,
    .span_ball = srs_span_ball,
    .sample_radius = srs_sample_radius,
    .span_radius = srs_span_radius,
    .sample_blocked = srs_sample_blocked,
    .map_applies = srs_map_applies,
    .shortest_duration = srs_shortest_duration,
    .goal = srs_goal,
    .goal_missed = srs_goal_missed,
    .recheck = srs_recheck,
    .repair = sm_srs_repair,
    .forward = srs_forward,
    .singular_measure = "|q2|, |q4|, |q6| or rho / L",
    .singular_guard = SM_SRS_SINGULAR,
    .proves_rates = 0,
    .samples_first = 1,
};
