/* One candidate a6 over every sample: IK, flags, and (when asked) the full
 * joint trajectory with rates in time. */
#include <math.h>

#include "sm_internal.h"

/* The part of a sample the flags need: no atan2, since the elbow point
 * follows from c1 = cos q1, s1 = sin q1 directly (SPEC §1). */
typedef struct {
    double theta, ct, st;
    sm_vec2 wrist;
    double c2, s2; /* c2 clamped to [-1, 1] */
    double k1, k2; /* l1 + l2 c2, l2 s2 */
    unsigned flags;
} wrist_solution;

static wrist_solution solve_wrist(const sm_problem *pb, sm_vec2 p, double theta)
{
    const sm_arm *arm = &pb->arm;
    wrist_solution ws;
    ws.theta = theta;
    ws.ct = cos(theta);
    ws.st = sin(theta);
    ws.wrist.x = p.x - arm->l3 * ws.ct;
    ws.wrist.y = p.y - arm->l3 * ws.st;
    double d2 = ws.wrist.x * ws.wrist.x + ws.wrist.y * ws.wrist.y;
    double c2 = (d2 - arm->l1 * arm->l1 - arm->l2 * arm->l2) / (2.0 * arm->l1 * arm->l2);
    ws.flags = fabs(c2) <= 1.0 ? 0 : SM_FLAG_UNREACHABLE; /* NaN fails closed */
    ws.c2 = c2 > 1.0 ? 1.0 : c2 < -1.0 ? -1.0 : c2; /* fmin/fmax are calls here */
    ws.s2 = pb->sigma * sqrt(1.0 - ws.c2 * ws.c2);
    if (!ws.flags && (fabs(ws.s2) < SM_SINGULAR_S2 || d2 == 0.0))
        ws.flags = SM_FLAG_SINGULAR;
    ws.k1 = arm->l1 + arm->l2 * ws.c2;
    ws.k2 = arm->l2 * ws.s2;
    return ws;
}

/* The three links as capsules; the elbow is l1 (c1, s1). */
static void link_capsules(const sm_problem *pb, const wrist_solution *ws, sm_vec2 p,
                          sm_capsule links[3])
{
    double d2 = ws->wrist.x * ws->wrist.x + ws->wrist.y * ws->wrist.y;
    double scale = d2 > 0.0 ? pb->arm.l1 / d2 : 0.0;
    sm_vec2 elbow = {scale * (ws->k1 * ws->wrist.x + ws->k2 * ws->wrist.y),
                     scale * (ws->k1 * ws->wrist.y - ws->k2 * ws->wrist.x)};
    double r = pb->capsule_radius;
    links[0] = (sm_capsule){{0.0, 0.0}, elbow, r, 0.5 * pb->arm.l1};
    links[1] = (sm_capsule){elbow, ws->wrist, r, 0.5 * pb->arm.l2};
    links[2] = (sm_capsule){ws->wrist, p, r, 0.5 * pb->arm.l3};
}

/* The obstacles link k could reach at sample i (bit j for j < 64); those
 * from 64 on are always checked. */
static uint64_t near_mask(const sm_problem *pb, int i, int link)
{
    return link == 0 ? pb->near_base : link == 1 ? pb->near_link2[i] : pb->near_link3[i];
}

static int link_hits(const sm_problem *pb, const sm_capsule *link, uint64_t near)
{
    for (; near; near &= near - 1)
        if (sm_capsule_hits(link, &pb->obstacles[__builtin_ctzll(near)]))
            return 1;
    for (int j = 64; j < pb->num_obstacles; j++)
        if (sm_capsule_hits(link, &pb->obstacles[j]))
            return 1;
    return 0;
}

static unsigned collision_flags(const sm_problem *pb, int i, const wrist_solution *ws)
{
    if (pb->num_obstacles == 0 || (ws->flags & SM_FLAG_UNREACHABLE))
        return 0;
    uint64_t near[3] = {near_mask(pb, i, 0), near_mask(pb, i, 1), near_mask(pb, i, 2)};
    if (!(near[0] | near[1] | near[2]) && pb->num_obstacles <= 64)
        return 0;
    sm_capsule links[3];
    link_capsules(pb, ws, pb->p[i], links);
    for (int k = 0; k < 3; k++)
        if (link_hits(pb, &links[k], near[k]))
            return SM_FLAG_COLLISION;
    return 0;
}

/* Angles in (-pi, pi] carried onto the start configuration's own labels at
 * sample 0, then kept continuous.  q2 cannot wrap within one elbow branch,
 * so its offset is fixed at the start; q3 = θg - q1 - q2 inherits θg's
 * continuity. */
typedef struct {
    double q1_prev, q2_offset;
} unwrapper;

static double nearest_turn(double target, double angle)
{
    return SM_TWO_PI * nearbyint((target - angle) / SM_TWO_PI);
}

static void unwrap_angles(const sm_problem *pb, unwrapper *u, int first,
                          const wrist_solution *ws, double q[3])
{
    double q1 = atan2(ws->k1 * ws->wrist.y - ws->k2 * ws->wrist.x,
                      ws->k1 * ws->wrist.x + ws->k2 * ws->wrist.y);
    double q2 = atan2(ws->s2, ws->c2);
    if (first) {
        u->q1_prev = pb->q_initial[0];
        u->q2_offset = nearest_turn(pb->q_initial[1], q2);
    }
    q[0] = q1 + nearest_turn(u->q1_prev, q1);
    q[1] = q2 + u->q2_offset;
    q[2] = ws->theta - q[0] - q[1];
    u->q1_prev = q[0];
}

static unsigned limit_flags(const sm_problem *pb, const double q[3])
{
    for (int j = 0; j < 3; j++)
        if (q[j] < pb->joint_min[j] || q[j] > pb->joint_max[j])
            return SM_FLAG_JOINT_LIMIT;
    return 0;
}

/* Joint rates through the 2R Jacobian of the wrist, whose determinant is
 * l1 l2 sin q2: w' = J(q1, q2) (q1', q2'), and w'' = J q'' + (the terms in
 * q'^2), with w's derivatives from those of P and θg. */
static void joint_rates(const sm_problem *pb, const wrist_solution *ws, int i, double th_d,
                        double th_dd, sm_sample *s)
{
    const sm_arm *arm = &pb->arm;
    double det = arm->l1 * arm->l2 * sin(s->q[1]);
    if ((ws->flags & SM_FLAG_UNREACHABLE) || det == 0.0) {
        for (int j = 0; j < 3; j++)
            s->qd[j] = s->qdd[j] = NAN;
        return;
    }
    double inv_t = 1.0 / pb->duration;
    double c1 = cos(s->q[0]), s1 = sin(s->q[0]);
    double c12 = cos(s->q[0] + s->q[1]), s12 = sin(s->q[0] + s->q[1]);
    sm_vec2 wd = {pb->dp[i].x * inv_t + arm->l3 * th_d * ws->st,
                  pb->dp[i].y * inv_t - arm->l3 * th_d * ws->ct};
    double q1d = (arm->l2 * c12 * wd.x + arm->l2 * s12 * wd.y) / det;
    double q2d = (-(arm->l1 * c1 + arm->l2 * c12) * wd.x - (arm->l1 * s1 + arm->l2 * s12) * wd.y) / det;
    double q12d = q1d + q2d;
    sm_vec2 b = {pb->ddp[i].x * inv_t * inv_t + arm->l3 * (th_dd * ws->st + th_d * th_d * ws->ct) +
                     arm->l1 * q1d * q1d * c1 + arm->l2 * q12d * q12d * c12,
                 pb->ddp[i].y * inv_t * inv_t + arm->l3 * (-th_dd * ws->ct + th_d * th_d * ws->st) +
                     arm->l1 * q1d * q1d * s1 + arm->l2 * q12d * q12d * s12};
    double q1dd = (arm->l2 * c12 * b.x + arm->l2 * s12 * b.y) / det;
    double q2dd = (-(arm->l1 * c1 + arm->l2 * c12) * b.x - (arm->l1 * s1 + arm->l2 * s12) * b.y) / det;
    s->qd[0] = q1d;
    s->qd[1] = q2d;
    s->qd[2] = th_d - q12d;
    s->qdd[0] = q1dd;
    s->qdd[1] = q2dd;
    s->qdd[2] = th_dd - q1dd - q2dd;
}

static void fill_sample(const sm_problem *pb, const wrist_solution *ws, int i, double th_d,
                        double th_dd, const double q[3], sm_sample *s)
{
    s->r = pb->r[i];
    s->t = pb->r[i] * pb->duration;
    s->x = pb->p[i].x;
    s->y = pb->p[i].y;
    s->theta_g = ws->theta;
    for (int j = 0; j < 3; j++)
        s->q[j] = q[j];
    joint_rates(pb, ws, i, th_d / pb->duration, th_dd / (pb->duration * pb->duration), s);
    sm_vec2 end = sm_fk(&pb->arm, q, NULL);
    s->position_error = hypot(end.x - pb->p[i].x, end.y - pb->p[i].y);
}

double sm_objective(const sm_problem *pb, double a6)
{
    sm_theta_poly poly = sm_theta_g_coeffs(a6, pb->theta_i, pb->theta_f);
    return sm_theta_g_arc_length(&poly);
}

int sm_trajectory_evaluate(const sm_problem *pb, double a6, sm_sample *samples, int give_up_after,
                           unsigned *flags)
{
    sm_theta_poly poly = sm_theta_g_coeffs(a6, pb->theta_i, pb->theta_f);
    int need_angles = samples || pb->has_joint_limits, violations = 0;
    unsigned all = 0;
    unwrapper u;
    for (int i = 0; i < pb->num_samples; i++) {
        double th_d, th_dd, q[3];
        double th = sm_theta_g_eval(&poly, pb->r[i], samples ? &th_d : NULL,
                                    samples ? &th_dd : NULL);
        wrist_solution ws = solve_wrist(pb, pb->p[i], th);
        unsigned f = ws.flags | collision_flags(pb, i, &ws);
        if (need_angles) {
            unwrap_angles(pb, &u, i == 0, &ws, q);
            if (pb->has_joint_limits)
                f |= limit_flags(pb, q);
        }
        if (samples) {
            fill_sample(pb, &ws, i, th_d, th_dd, q, &samples[i]);
            samples[i].flags = f;
        }
        violations += f != 0;
        all |= f;
        if (violations > give_up_after && !samples)
            break;
    }
    if (flags)
        *flags = all;
    return violations;
}

static double collision_depth(const sm_problem *pb, int i, const wrist_solution *ws)
{
    if (pb->num_obstacles == 0 || (ws->flags & SM_FLAG_UNREACHABLE))
        return 0.0;
    double depth = 0.0;
    sm_capsule links[3];
    link_capsules(pb, ws, pb->p[i], links);
    for (int k = 0; k < 3; k++)
        for (int j = 0; j < pb->num_obstacles; j++)
            if (j >= 64 || (near_mask(pb, i, k) >> j & 1u))
                depth = fmax(depth, sm_capsule_penetration(&links[k], &pb->obstacles[j]));
    return depth;
}

static double reach_miss(const sm_problem *pb, const wrist_solution *ws)
{
    double w = hypot(ws->wrist.x, ws->wrist.y);
    return fmax(0.0, fmax(w - (pb->arm.l1 + pb->arm.l2), fabs(pb->arm.l1 - pb->arm.l2) - w));
}

static double limit_excess(const sm_problem *pb, const double q[3])
{
    double excess = 0.0, reach = pb->arm.l1 + pb->arm.l2 + pb->arm.l3;
    for (int j = 0; j < 3; j++)
        excess = fmax(excess, fmax(pb->joint_min[j] - q[j], q[j] - pb->joint_max[j]));
    return reach * excess;
}

double sm_trajectory_violation(const sm_problem *pb, double a6)
{
    sm_theta_poly poly = sm_theta_g_coeffs(a6, pb->theta_i, pb->theta_f);
    double worst = 0.0, q[3];
    unwrapper u;
    for (int i = 0; i < pb->num_samples; i++) {
        wrist_solution ws = solve_wrist(pb, pb->p[i], sm_theta_g_eval(&poly, pb->r[i], NULL, NULL));
        worst = fmax(worst, reach_miss(pb, &ws));
        worst = fmax(worst, collision_depth(pb, i, &ws));
        if (pb->has_joint_limits) {
            unwrap_angles(pb, &u, i == 0, &ws, q);
            worst = fmax(worst, limit_excess(pb, q));
        }
    }
    return worst;
}
