/* One candidate a6 over every sample: IK, flags, and (when asked) the full
 * joint trajectory with rates in time. */
#include <math.h>

#include "arm.h"
#include "collision.h"
#include "deadline.h"
#include "map.h"
#include "planar.h"
#include "theta.h"
#include "timing.h"

sm_wrist sm_planar_solve_wrist(const sm_problem *pb, sm_vec2 p, double theta)
{
    const sm_planar_problem *planar = sm_planar(pb);
    const sm_arm *arm = &planar->arm;
    sm_wrist ws;
    ws.theta = theta;
    ws.ct = cos(theta);
    ws.st = sin(theta);
    ws.wrist.x = p.x - arm->l3 * ws.ct;
    ws.wrist.y = p.y - arm->l3 * ws.st;
    double d2 = ws.wrist.x * ws.wrist.x + ws.wrist.y * ws.wrist.y;
    double c2 = (d2 - arm->l1 * arm->l1 - arm->l2 * arm->l2) / (2.0 * arm->l1 * arm->l2);
    ws.flags = fabs(c2) <= 1.0 ? 0 : SM_FLAG_UNREACHABLE; /* NaN fails closed */
    ws.c2 = c2 > 1.0 ? 1.0 : c2 < -1.0 ? -1.0 : c2; /* fmin/fmax are calls here */
    ws.s2 = planar->sigma * sqrt(1.0 - ws.c2 * ws.c2);
    if (!ws.flags && (fabs(ws.s2) < SM_SINGULAR_S2 || d2 == 0.0))
        ws.flags = SM_FLAG_SINGULAR;
    ws.k1 = arm->l1 + arm->l2 * ws.c2;
    ws.k2 = arm->l2 * ws.s2;
    return ws;
}

/* The elbow is l1 (c1, s1), with (c1, s1) the wrist direction turned by the
 * 2R triangle's angle at the base. */
sm_vec2 sm_planar_elbow_point(const sm_problem *pb, const sm_wrist *ws)
{
    const sm_planar_problem *planar = sm_planar(pb);
    double d2 = ws->wrist.x * ws->wrist.x + ws->wrist.y * ws->wrist.y;
    double scale = d2 > 0.0 ? planar->arm.l1 / d2 : 0.0;
    sm_vec2 elbow = {scale * (ws->k1 * ws->wrist.x + ws->k2 * ws->wrist.y),
                     scale * (ws->k1 * ws->wrist.y - ws->k2 * ws->wrist.x)};
    return elbow;
}

void sm_planar_link_capsules(const sm_problem *pb, sm_vec2 elbow, sm_vec2 wrist, sm_vec2 p,
                             sm_capsule links[3])
{
    const sm_planar_problem *planar = sm_planar(pb);
    double r = planar->capsule_radius;
    links[0] = (sm_capsule){{0.0, 0.0}, elbow, r, 0.5 * planar->arm.l1};
    links[1] = (sm_capsule){elbow, wrist, r, 0.5 * planar->arm.l2};
    links[2] = (sm_capsule){wrist, p, r, 0.5 * planar->arm.l3};
}

/* The obstacles link k could reach at sample i. */
static const uint64_t *near_mask(const sm_problem *pb, int i, int link)
{
    const sm_planar_problem *planar = sm_planar(pb);
    size_t row = (size_t)i * (size_t)planar->mask_words;
    return link == 0 ? planar->near_base : link == 1 ? planar->near_link2 + row : planar->near_link3 + row;
}

int sm_planar_link_hits(const sm_problem *pb, const sm_capsule *link, const uint64_t *mask)
{
    const sm_planar_problem *planar = sm_planar(pb);
    for (int w = 0; w < planar->mask_words; w++)
        for (uint64_t m = mask[w]; m; m &= m - 1)
            if (sm_planar_capsule_hits(link, &planar->obstacles[64 * w + __builtin_ctzll(m)]))
                return 1;
    return 0;
}

int sm_planar_mask_any(const sm_problem *pb, const uint64_t *mask)
{
    const sm_planar_problem *planar = sm_planar(pb);
    uint64_t any = 0;
    for (int w = 0; w < planar->mask_words; w++)
        any |= mask[w];
    return any != 0;
}

/* Sample i's links, each spread[k] (NULL: 0) fatter than the capsule
 * radius, against the obstacles they could reach. */
static unsigned spread_collision_flags(const sm_problem *pb, int i, const sm_wrist *ws, const double *spread)
{
    const sm_planar_problem *planar = sm_planar(pb);
    if (planar->num_obstacles == 0 || (ws->flags & SM_FLAG_UNREACHABLE))
        return 0;
    const uint64_t *near[3] = {near_mask(pb, i, 0), near_mask(pb, i, 1), near_mask(pb, i, 2)};
    if (!sm_planar_mask_any(pb, near[0]) && !sm_planar_mask_any(pb, near[1]) && !sm_planar_mask_any(pb, near[2]))
        return 0;
    sm_capsule links[3];
    sm_planar_link_capsules(pb, sm_planar_elbow_point(pb, ws), ws->wrist, planar->p[i], links);
    for (int k = 0; k < 3; k++) {
        links[k].radius += spread ? spread[k] : 0.0;
        if (sm_planar_link_hits(pb, &links[k], near[k]))
            return SM_FLAG_COLLISION;
    }
    return 0;
}

static unsigned collision_flags(const sm_problem *pb, int i, const sm_wrist *ws)
{
    return spread_collision_flags(pb, i, ws, NULL);
}

/* 1 / |s2| at its least over wrists whose |W|^2 lies in [g_lo, g_hi] (|c2|
 * is largest at one end). */
static double inverse_s2_bound(const sm_problem *pb, double g_lo, double g_hi)
{
    const sm_planar_problem *planar = sm_planar(pb);
    double l1 = planar->arm.l1, l2 = planar->arm.l2, base = l1 * l1 + l2 * l2, k = 0.5 / (l1 * l2);
    double c_lo = (g_lo - base) * k, c_hi = (g_hi - base) * k, c2 = fmax(c_lo * c_lo, c_hi * c_hi);
    return c2 < 1.0 ? 1.0 / sqrt(1.0 - c2) : INFINITY;
}

int sm_planar_pose_spread(const sm_problem *pb, const sm_wrist *ws, sm_vec2 p, double dtheta, double spread[3])
{
    const sm_planar_problem *planar = sm_planar(pb);
    double l3 = planar->arm.l3, g = ws->wrist.x * ws->wrist.x + ws->wrist.y * ws->wrist.y;
    double dg = SM_BALL_SLACK * 2.0 * l3 * hypot(p.x, p.y) * dtheta;
    if (!(g - dg >= planar->ball_g_lo && g + dg <= planar->ball_g_hi))
        return 0;
    double move = SM_BALL_SLACK * l3 * dtheta, margin = SM_BALL_MARGIN * (planar->arm.l1 + planar->arm.l2 + l3);
    spread[2] = move + margin;
    spread[0] = spread[1] = move * inverse_s2_bound(pb, g - dg, g + dg) + margin;
    return isfinite(spread[0]);
}

int sm_planar_sample_ball(const sm_problem *pb, int i, double a6, double rho)
{
    const sm_planar_problem *planar = sm_planar(pb);
    sm_theta_poly poly = sm_theta_g_coeffs(a6, pb->theta_i, pb->theta_f);
    sm_wrist ws = sm_planar_solve_wrist(pb, planar->p[i], sm_theta_g_eval(&poly, pb->r[i], NULL, NULL));
    double spread[3] = {0.0, 0.0, 0.0};
    if (ws.flags ||
        (rho > 0.0 && !sm_planar_pose_spread(pb, &ws, planar->p[i], fabs(sm_a6_weight(pb->r[i])) * rho, spread)))
        return 0;
    return !spread_collision_flags(pb, i, &ws, spread);
}

double sm_planar_sample_radius(const sm_problem *pb, int i, double a6, double rho_max)
{
    const sm_planar_problem *planar = sm_planar(pb);
    sm_theta_poly poly = sm_theta_g_coeffs(a6, pb->theta_i, pb->theta_f);
    sm_wrist ws = sm_planar_solve_wrist(pb, planar->p[i], sm_theta_g_eval(&poly, pb->r[i], NULL, NULL));
    double weight = fabs(sm_a6_weight(pb->r[i])), l3 = planar->arm.l3, rho = 2.0 * rho_max;
    if (ws.flags)
        return 0.0;
    if (weight == 0.0) /* the ends: θg does not depend on a6 */
        return spread_collision_flags(pb, i, &ws, NULL) ? 0.0 : rho_max;
    /* half what the clearances allow (as sm_span_radius), then halvings */
    double g = ws.wrist.x * ws.wrist.x + ws.wrist.y * ws.wrist.y;
    rho = fmin(rho, fmin(g - planar->ball_g_lo, planar->ball_g_hi - g) / (2.0 * l3 * hypot(planar->p[i].x, planar->p[i].y) * weight));
    sm_capsule links[3];
    sm_planar_link_capsules(pb, sm_planar_elbow_point(pb, &ws), ws.wrist, planar->p[i], links);
    for (int k = 0; k < 3; k++) {
        const uint64_t *near = near_mask(pb, i, k);
        double per_a6 = l3 * weight / (k < 2 ? fabs(ws.s2) : 1.0);
        for (int w = 0; w < planar->mask_words; w++)
            for (uint64_t m = near[w]; m; m &= m - 1)
                rho = fmin(rho, sm_planar_capsule_clearance(&links[k], &planar->obstacles[64 * w + __builtin_ctzll(m)]) / per_a6);
    }
    rho *= 0.5;
    for (int tries = 0; tries < 4 && rho >= SM_BOUNDARY_TOL; tries++, rho *= 0.5) {
        double spread[3];
        if (sm_planar_pose_spread(pb, &ws, planar->p[i], weight * rho, spread) &&
            !spread_collision_flags(pb, i, &ws, spread))
            return rho;
    }
    return 0.0;
}

/* The deepest overlap of sample i's links with an obstacle: how far every
 * point of the arm may move and the sample still collide (0: it does not). */
static double collision_depth_lower(const sm_problem *pb, int i, const sm_wrist *ws)
{
    const sm_planar_problem *planar = sm_planar(pb);
    double depth = 0.0;
    if (planar->num_obstacles == 0 || (ws->flags & SM_FLAG_UNREACHABLE))
        return 0.0;
    sm_capsule links[3];
    sm_planar_link_capsules(pb, sm_planar_elbow_point(pb, ws), ws->wrist, planar->p[i], links);
    for (int k = 0; k < 3; k++) {
        const uint64_t *near = near_mask(pb, i, k);
        for (int w = 0; w < planar->mask_words; w++)
            for (uint64_t m = near[w]; m; m &= m - 1)
                depth = fmax(depth, sm_planar_capsule_depth(&links[k], &planar->obstacles[64 * w + __builtin_ctzll(m)]));
    }
    return depth;
}

/* A ball of a6 moves sample i by up to |w(r_i)| rho in θg, its wrist's
 * |W|^2 by 2 l3 |P| per radian: out of the reach band by more than that, it
 * stays out; inside, a collision deeper than the farthest any point of the
 * arm can move (l3 / |s2| per radian, |s2| bounded over the move) stays. */
double sm_planar_sample_blocked(const sm_problem *pb, int i, double a6)
{
    const sm_planar_problem *planar = sm_planar(pb);
    sm_theta_poly poly = sm_theta_g_coeffs(a6, pb->theta_i, pb->theta_f);
    sm_wrist ws = sm_planar_solve_wrist(pb, planar->p[i], sm_theta_g_eval(&poly, pb->r[i], NULL, NULL));
    double weight = fabs(sm_a6_weight(pb->r[i])), l3 = planar->arm.l3;
    double g = ws.wrist.x * ws.wrist.x + ws.wrist.y * ws.wrist.y;
    double per_a6 = SM_BALL_SLACK * 2.0 * l3 * hypot(planar->p[i].x, planar->p[i].y) * weight; /* |W|^2 per unit a6 */
    double out = fmax(planar->reach_g_lo - g * SM_BALL_SLACK, g - planar->reach_g_hi * SM_BALL_SLACK);
    if (out > 0.0)
        return per_a6 > 0.0 ? out / per_a6 : INFINITY;
    if (ws.flags) /* within rounding of the band */
        return 0.0;
    double depth = collision_depth_lower(pb, i, &ws) - SM_BALL_MARGIN * (planar->arm.l1 + planar->arm.l2 + l3);
    if (depth <= 0.0)
        return 0.0;
    if (weight == 0.0) /* the ends: θg does not depend on a6 */
        return INFINITY;
    /* the move's own reach shrinks |s2|: a few rounds settle the radius */
    double rho = depth * sqrt(1.0 - fmin(1.0, ws.c2 * ws.c2)) / (SM_BALL_SLACK * l3 * weight);
    for (int round = 0; round < 4; round++) {
        double dg = per_a6 * rho, inv_s = inverse_s2_bound(pb, g - dg, g + dg);
        double fits = depth / (SM_BALL_SLACK * l3 * weight * inv_s);
        if (fits >= rho)
            return rho;
        rho = fits;
    }
    return 0.0;
}

/* q2 cannot wrap within one elbow branch, so its offset is fixed at the
 * start; q3 = θg - q1 - q2 inherits θg's continuity. */
void sm_planar_unwrap_angles(const sm_problem *pb, sm_unwrapper *u, int first, const sm_wrist *ws,
                             double q[3])
{
    double q1 = atan2(ws->k1 * ws->wrist.y - ws->k2 * ws->wrist.x,
                      ws->k1 * ws->wrist.x + ws->k2 * ws->wrist.y);
    double q2 = atan2(ws->s2, ws->c2);
    if (first) {
        u->q1_prev = pb->q_initial[0];
        u->q2_offset = sm_nearest_turn(pb->q_initial[1], q2);
    }
    q[0] = q1 + sm_nearest_turn(u->q1_prev, q1);
    q[1] = q2 + u->q2_offset;
    q[2] = ws->theta - q[0] - q[1];
    u->q1_prev = q[0];
}

unsigned sm_planar_limit_flags(const sm_problem *pb, const double q[3])
{
    const sm_planar_problem *planar = sm_planar(pb);
    for (int j = 0; j < 3; j++)
        if (q[j] < planar->joint_min[j] || q[j] > planar->joint_max[j])
            return SM_FLAG_JOINT_LIMIT;
    return 0;
}

/* The joints' r-derivatives through the 2R Jacobian of the wrist W, whose
 * determinant is l1 l2 s2: W' = q1' W⊥ + q2' (W - E)⊥, and W'' the same in
 * q'' plus q1'^2 E + q12'^2 (W - E), with W's derivatives from those of P
 * and θg.  Returns 0 (q_d, q_dd NaN) where s2 is 0 or the pose unreachable. */
int sm_planar_joint_derivs(const sm_problem *pb, const sm_wrist *ws, sm_vec2 elbow, sm_vec2 dp, sm_vec2 ddp,
                           double th_d, double th_dd, double q_d[3], double q_dd[3])
{
    const sm_planar_problem *planar = sm_planar(pb);
    double det = planar->arm.l1 * planar->arm.l2 * ws->s2, l3 = planar->arm.l3;
    if ((ws->flags & SM_FLAG_UNREACHABLE) || det == 0.0) {
        for (int j = 0; j < 3; j++)
            q_d[j] = q_dd[j] = NAN;
        return 0;
    }
    sm_vec2 w = ws->wrist, fore = {w.x - elbow.x, w.y - elbow.y};
    sm_vec2 wd = {dp.x + l3 * th_d * ws->st, dp.y - l3 * th_d * ws->ct};
    q_d[0] = (fore.x * wd.x + fore.y * wd.y) / det;
    q_d[1] = -(w.x * wd.x + w.y * wd.y) / det;
    q_d[2] = th_d - q_d[0] - q_d[1];
    double q1d2 = q_d[0] * q_d[0], q12d2 = (q_d[0] + q_d[1]) * (q_d[0] + q_d[1]);
    sm_vec2 b = {ddp.x + l3 * (th_dd * ws->st + th_d * th_d * ws->ct) + q1d2 * elbow.x + q12d2 * fore.x,
                 ddp.y + l3 * (-th_dd * ws->ct + th_d * th_d * ws->st) + q1d2 * elbow.y + q12d2 * fore.y};
    q_dd[0] = (fore.x * b.x + fore.y * b.y) / det;
    q_dd[1] = -(w.x * b.x + w.y * b.y) / det;
    q_dd[2] = th_dd - q_dd[0] - q_dd[1];
    return 1;
}

/* The sample's rates in time from its r-derivatives. */
static void joint_rates(const sm_problem *pb, const sm_wrist *ws, int i, double th_d, double th_dd, sm_sample *s)
{
    const sm_planar_problem *planar = sm_planar(pb);
    double q_d[3], q_dd[3], sc[4];
    sm_vec2 elbow = sm_planar_elbow_point(pb, ws);
    if (!sm_planar_joint_derivs(pb, ws, elbow, planar->dp[i], planar->ddp[i], th_d, th_dd, q_d, q_dd)) {
        for (int j = 0; j < 3; j++)
            s->qd[j] = s->qdd[j] = NAN;
        return;
    }
    sm_time_scaling(pb->timing, pb->tau[i], sc);
    sm_rates_in_time(sc, pb->duration, 3, q_d, q_dd, s->qd, s->qdd);
}

static void fill_sample(const sm_problem *pb, const sm_wrist *ws, int i, double th_d,
                        double th_dd, const double q[3], sm_sample *s)
{
    const sm_planar_problem *planar = sm_planar(pb);
    s->r = pb->r[i];
    s->t = pb->tau[i] * pb->duration;
    s->x = planar->p[i].x;
    s->y = planar->p[i].y;
    s->z = 0.0;
    s->orientation[0] = 1.0, s->orientation[1] = s->orientation[2] = s->orientation[3] = 0.0;
    s->theta_g = ws->theta;
    for (int j = 0; j < 3; j++)
        s->q[j] = q[j];
    joint_rates(pb, ws, i, th_d, th_dd, s);
    sm_vec2 end = sm_fk(&planar->arm, q, NULL);
    s->position_error = hypot(end.x - planar->p[i].x, end.y - planar->p[i].y);
}

unsigned sm_planar_rate_flags(const sm_problem *pb, const double qd[3], const double qdd[3])
{
    const sm_planar_problem *planar = sm_planar(pb);
    unsigned f = 0;
    for (int j = 0; j < 3; j++) { /* NaN rates belong to samples flagged already */
        if (pb->has_velocity_limits && fabs(qd[j]) > planar->velocity_max[j])
            f |= SM_FLAG_VELOCITY_LIMIT;
        if (pb->has_acceleration_limits && fabs(qdd[j]) > planar->acceleration_max[j])
            f |= SM_FLAG_ACCEL_LIMIT;
    }
    return f;
}

void sm_planar_sample_solve(const sm_problem *pb, const sm_theta_poly *poly, int i, sm_unwrapper *u,
                            sm_sample *fill, sm_sample_state *st)
{
    const sm_planar_problem *planar = sm_planar(pb);
    int rates = fill || pb->has_velocity_limits || pb->has_acceleration_limits;
    double th = sm_theta_g_eval(poly, pb->r[i], rates || pb->swept ? &st->theta_d : NULL,
                                rates ? &st->theta_dd : NULL);
    st->ws = sm_planar_solve_wrist(pb, planar->p[i], th);
    st->flags = st->ws.flags;
    if (!rates && !pb->has_joint_limits)
        return;
    sm_planar_unwrap_angles(pb, u, i == 0, &st->ws, st->q);
    if (pb->has_joint_limits)
        st->flags |= sm_planar_limit_flags(pb, st->q);
    if (!rates)
        return;
    sm_sample scratch, *s = fill ? fill : &scratch;
    if (fill)
        fill_sample(pb, &st->ws, i, st->theta_d, st->theta_dd, st->q, fill);
    else
        joint_rates(pb, &st->ws, i, st->theta_d, st->theta_dd, &scratch);
    st->flags |= sm_planar_rate_flags(pb, s->qd, s->qdd);
}

/* A feasibility probe needs only whether any sample is flagged, and where
 * the last probe found one is where a neighbouring a6 most likely fails
 * too: it starts there.  The unwrapped angle labels, which depend on the
 * samples before, feed the joint limits and (through sines of the labels,
 * to the last bit) the joint rates; without limits or rate limits no
 * sample's flags depend on the samples before it, so the answer is the
 * in-order one. */
static int sample_probe(const sm_problem *pb, double a6)
{
    sm_theta_poly poly = sm_theta_g_coeffs(a6, pb->theta_i, pb->theta_f);
    int n = pb->num_samples, start = *pb->probe_start < n ? *pb->probe_start : 0;
    sm_unwrapper u = {pb->q_initial[0], 0.0}; /* labels unused without limits */
    for (int k = 0; k < n; k++) {
        int i = start + k < n ? start + k : start + k - n;
        sm_sample_state st;
        sm_planar_sample_solve(pb, &poly, i, &u, NULL, &st);
        if (st.flags | collision_flags(pb, i, &st.ws)) {
            *pb->probe_start = i;
            return 1;
        }
    }
    return 0;
}

int sm_planar_probe_applies(const sm_problem *pb, const sm_sample *samples, int give_up_after, const unsigned *flags)
{
    return give_up_after == 0 && !samples && !flags && !pb->has_joint_limits && !pb->has_velocity_limits &&
           !pb->has_acceleration_limits && pb->probe_start;
}

int sm_planar_samples_evaluate(const sm_problem *pb, double a6, sm_sample *samples, int give_up_after,
                               unsigned *flags)
{
    if (!samples && !flags && sm_deadline_passed(pb->deadline))
        return pb->num_samples; /* the deadline's pessimistic answer */
    if (sm_planar_probe_applies(pb, samples, give_up_after, flags))
        return sample_probe(pb, a6);
    sm_theta_poly poly = sm_theta_g_coeffs(a6, pb->theta_i, pb->theta_f);
    int violations = 0;
    unsigned all = 0;
    sm_unwrapper u;
    for (int i = 0; i < pb->num_samples; i++) {
        sm_sample_state st;
        sm_planar_sample_solve(pb, &poly, i, &u, samples ? &samples[i] : NULL, &st);
        unsigned f = st.flags | collision_flags(pb, i, &st.ws);
        if (samples)
            samples[i].flags = f;
        violations += f != 0;
        all |= f;
        if (violations > give_up_after && !samples)
            break;
        if (SM_DEADLINE_CHECK_DUE(i, samples, flags) && sm_deadline_passed(pb->deadline))
            return pb->num_samples;
    }
    if (flags)
        *flags = all;
    return violations;
}



static double collision_depth(const sm_problem *pb, int i, const sm_wrist *ws)
{
    const sm_planar_problem *planar = sm_planar(pb);
    if (planar->num_obstacles == 0 || (ws->flags & SM_FLAG_UNREACHABLE))
        return 0.0;
    double depth = 0.0;
    sm_capsule links[3];
    sm_planar_link_capsules(pb, sm_planar_elbow_point(pb, ws), ws->wrist, planar->p[i], links);
    for (int k = 0; k < 3; k++) {
        const uint64_t *near = near_mask(pb, i, k);
        for (int j = 0; j < planar->num_obstacles; j++)
            if (near[j / 64] >> (j % 64) & 1u)
                depth = fmax(depth, sm_planar_capsule_penetration(&links[k], &planar->obstacles[j]));
    }
    return depth;
}

static double reach_miss(const sm_problem *pb, const sm_wrist *ws)
{
    const sm_planar_problem *planar = sm_planar(pb);
    double w = hypot(ws->wrist.x, ws->wrist.y);
    return fmax(0.0, fmax(w - (planar->arm.l1 + planar->arm.l2), fabs(planar->arm.l1 - planar->arm.l2) - w));
}

static double limit_excess(const sm_problem *pb, const double q[3])
{
    const sm_planar_problem *planar = sm_planar(pb);
    double excess = 0.0;
    for (int j = 0; j < 3; j++)
        excess = fmax(excess, fmax(planar->joint_min[j] - q[j], q[j] - planar->joint_max[j]));
    return excess;
}

/* How far past its limit the fastest joint is, as a fraction of the limit. */
static double rate_excess(const sm_problem *pb, const sm_sample *s)
{
    const sm_planar_problem *planar = sm_planar(pb);
    double excess = 0.0;
    for (int j = 0; j < 3; j++) {
        if (pb->has_velocity_limits && isfinite(s->qd[j]))
            excess = fmax(excess, fabs(s->qd[j]) / planar->velocity_max[j] - 1.0);
        if (pb->has_acceleration_limits && isfinite(s->qdd[j]))
            excess = fmax(excess, fabs(s->qdd[j]) / planar->acceleration_max[j] - 1.0);
    }
    return excess;
}

double sm_planar_sample_violation(const sm_problem *pb, int i, double a6)
{
    const sm_planar_problem *planar = sm_planar(pb);
    sm_theta_poly poly = sm_theta_g_coeffs(a6, pb->theta_i, pb->theta_f);
    sm_wrist ws = sm_planar_solve_wrist(pb, planar->p[i], sm_theta_g_eval(&poly, pb->r[i], NULL, NULL));
    return fmax(reach_miss(pb, &ws), collision_depth(pb, i, &ws));
}

/* The swept checks add no term: a violation between samples only, where
 * this is zero, is caught by the flag check that confirms every point the
 * refinement keeps. */
double sm_planar_violation(const sm_problem *pb, double a6)
{
    const sm_planar_problem *planar = sm_planar(pb);
    sm_theta_poly poly = sm_theta_g_coeffs(a6, pb->theta_i, pb->theta_f);
    int rates = pb->has_velocity_limits || pb->has_acceleration_limits;
    double worst = 0.0, reach = planar->arm.l1 + planar->arm.l2 + planar->arm.l3;
    sm_unwrapper u;
    for (int i = 0; i < pb->num_samples; i++) {
        sm_sample_state st;
        sm_sample scratch;
        sm_planar_sample_solve(pb, &poly, i, &u, rates ? &scratch : NULL, &st);
        worst = fmax(worst, reach_miss(pb, &st.ws));
        worst = fmax(worst, collision_depth(pb, i, &st.ws));
        if (pb->has_joint_limits)
            worst = fmax(worst, reach * limit_excess(pb, st.q));
        if (rates)
            worst = fmax(worst, reach * rate_excess(pb, &scratch));
    }
    return worst;
}
