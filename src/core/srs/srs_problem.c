/* The seven-joint SRS arm behind the planner's arm interface: its
 * per-request state, its set-up and its model's table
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
 * unwrapped angles show (planner.c then has the search check them too). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "arm.h"
#include "collision3.h"
#include "core.h"
#include "path.h"
#include "srs.h"
#include "srs_model.h"
#include "vec3.h"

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

/* ---- the poses ---- */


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
    if (sm_srs_link_hits(sp, &base) || sm_srs_link_hits(sp, &hand))
        ps->fixed |= SM_FLAG_COLLISION;
    ps->fixed_depth = fmax(sm_srs_link_depth(sp, &base), sm_srs_link_depth(sp, &hand));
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
    if (sm_srs_sweep_hits(sp, hand_link(sp, a), hand_link(sp, b), grown))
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
    sm_srs_problem *sp = sm_srs_state(pb);
    if (!sp->limits_by_intervals || sp->limits_unwrapped || !(res->flags & SM_FLAG_JOINT_LIMIT) ||
        sm_srs_evaluate(pb, a6, NULL, 0, NULL, pb->swept) != 0)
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
    sm_srs_quaternion_of(&sk.flange.R, orientation);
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
    .evaluate = sm_srs_evaluate,
    .violation = sm_srs_violation,
    .sample_violation = sm_srs_sample_violation,
    .sample_ball = sm_srs_sample_ball,
    .span_ball = sm_srs_span_ball,
    .sample_radius = sm_srs_sample_radius,
    .span_radius = sm_srs_span_radius,
    .sample_blocked = sm_srs_sample_blocked,
    .map_applies = sm_srs_map_applies,
    .shortest_duration = sm_srs_shortest_duration,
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

