/* The motion between samples: reach, joint limits and collisions checked for
 * every r between two samples, not only at the samples.
 *
 * Between samples the arm follows the IK of P(r) and θg(r).  Over a span
 * [a, b] of length h, bounds on derivatives give what holds throughout:
 * - |P''| from its values at the ends and a bound on |P'''| (from the
 *   Bézier hodograph), |θg'| and |θg''| by Taylor about the span's middle,
 *   hence |W''| for the wrist W = P - l3 (cos θg, sin θg);
 * - the inverse of the 2R Jacobian, whose rows have norms 1/(l1 |s2|),
 *   |W|/(l1 l2 |s2|) and 1/(l2 |s2|), turns those into bounds on the joint
 *   rates and accelerations once |s2| is bounded below.
 * Reach: |W|^2 is bounded on the span by Taylor from either end with its
 * second derivative bounded; inside the band where |s2| >= SM_SINGULAR_S2
 * the span is proven reachable and |s2| is bounded below.  Joint limits:
 * each angle likewise, from its value and rate at either end.  Collisions:
 * a joint point X with |X''| <= M stays within M h^2 / 8 of the chord of its
 * two positions, so the link stays in the hull of its two poses inflated by
 * that much, which libccd tests against the obstacle.
 *
 * What these cannot prove is split at the midpoint, whose pose is solved
 * afresh, until it is proven or a violating pose is found.  What is still
 * unproven after SPLIT_DEPTH halvings, or SPLIT_BUDGET poses in one span, is
 * flagged: a conservative answer, never a silent pass.
 *
 * A span's flags go on its first sample.  A sample's own capsules need
 * testing only against the obstacles whose hull hit on the span before it
 * (or, for sample 0, after it): a hull that misses proves both ends clear. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "arm.h"
#include "collision.h"
#include "core.h"
#include "deadline.h"
#include "map.h"
#include "path.h"
#include "planar.h"
#include "theta.h"
#include "timing.h"

#define SPLIT_DEPTH 30
#define SPLIT_BUDGET 512
#define BALL_SPLIT_DEPTH 12
#define BALL_SPLIT_BUDGET 48
/* Radii a search tries, halving: a span that needs more is next to its
 * boundary, which its own test then finds faster. */
#define BALL_TRIES 4

#define BOUND_SLACK SM_BOUND_SLACK

typedef struct {
    const sm_problem *pb;
    const sm_planar_problem *planar;
    sm_theta_poly poly;
    double inv_l1, inv_l2, inv_2l1l2;
    int first_only; /* a search: the first flag found in a span will do */
    int budget;     /* poses the current span may still solve */
    double ball;    /* > 0: prove the motion of every a6 within this of the polynomial's */
    int max_depth;  /* halvings allowed */
    int rates;      /* the poses need the joints' r-derivatives (rate limits) */
} motion;

/* One end of a span. */
typedef struct {
    double tau, r;
    sm_vec2 p, dp, ddp; /* P and its r-derivatives */
    double theta_d, theta_dd;
    sm_wrist ws;
    sm_vec2 elbow, wrist_d; /* E and dW/dr */
    double g, g_d;          /* |W|^2 and its r-derivative */
    double dist, speed, ddp_norm; /* |W|, |dW/dr|, |P''| */
    double q[3];            /* unwrapped angles (joint limits only) */
    sm_rate_end rate;       /* τ and the joints' r-derivatives (joint or rate limits) */
} pose;

/* What is still to prove about a span. */
typedef struct {
    int reach, limits, rates;
    uint64_t pairs[3][SM_MASK_WORDS]; /* link k against obstacle 64 w + bit */
} todo;

typedef struct {
    int reach_ok;
    double inflate[3]; /* how far each link may stray outside its hull; INFINITY: unknown */
    /* |q_j'| to |q_j''''| on the span when reach_ok: the second always, the
     * others for the rate limits */
    double sup_q[4][3];
} span_bounds;

/* fmax and fmin are library calls here (NaN rules); these are not. */
static double max_of(double a, double b) { return a > b ? a : b; }
static double min_of(double a, double b) { return a < b ? a : b; }
static double dot(sm_vec2 a, sm_vec2 b) { return a.x * b.x + a.y * b.y; }
static sm_vec2 sub(sm_vec2 a, sm_vec2 b) { return (sm_vec2){a.x - b.x, a.y - b.y}; }

static void motion_init(motion *m, const sm_problem *pb, double a6, int first_only)
{
    const sm_planar_problem *planar = sm_planar(pb);
    sm_theta_poly c = sm_theta_g_coeffs(a6, pb->theta_i, pb->theta_f);
    m->pb = pb;
    m->planar = planar;
    m->poly = c;
    m->inv_l1 = 1.0 / planar->arm.l1;
    m->inv_l2 = 1.0 / planar->arm.l2;
    m->inv_2l1l2 = 0.5 * m->inv_l1 * m->inv_l2;
    m->first_only = first_only;
    m->ball = 0.0;
    m->max_depth = SPLIT_DEPTH;
    m->rates = (pb->has_velocity_limits || pb->has_acceleration_limits) && !pb->rates_proven;
}

/* The wrist's rate and, with joint limits, the joint rates: the Jacobian's
 * inverse applied to dW/dr, its determinant l1 l2 s2 (never 0 here, since
 * singular poses end a span's checks). */
static void pose_finish(const motion *m, pose *s)
{
    const sm_problem *pb = m->pb;
    const sm_planar_problem *planar = m->planar;
    double l3 = planar->arm.l3;
    sm_vec2 w = s->ws.wrist;
    if (planar->num_obstacles > 0 || pb->has_joint_limits || m->rates)
        s->elbow = sm_planar_elbow_point(pb, &s->ws);
    s->wrist_d = (sm_vec2){s->dp.x + l3 * s->theta_d * s->ws.st, s->dp.y - l3 * s->theta_d * s->ws.ct};
    s->g = dot(w, w);
    s->g_d = 2.0 * dot(w, s->wrist_d);
    s->dist = sqrt(s->g);
    s->speed = sqrt(dot(s->wrist_d, s->wrist_d));
    if ((pb->has_joint_limits || m->rates) && !s->ws.flags)
        sm_planar_joint_derivs(pb, &s->ws, s->elbow, s->dp, s->ddp, s->theta_d, m->rates ? s->theta_dd : 0.0,
                               s->rate.q_d, s->rate.q_dd);
}

static void sample_pose(const motion *m, int i, const sm_sample_state *st, pose *s)
{
    s->rate.tau = s->tau = m->pb->tau[i];
    s->r = m->pb->r[i];
    s->p = m->planar->p[i];
    s->dp = m->planar->dp[i];
    s->ddp = m->planar->ddp[i];
    s->ddp_norm = sqrt(dot(s->ddp, s->ddp));
    s->theta_d = st->theta_d;
    s->theta_dd = m->rates ? st->theta_dd : 0.0;
    s->ws = st->ws;
    if (m->pb->has_joint_limits)
        memcpy(s->q, st->q, sizeof s->q);
    pose_finish(m, s);
}

/* The pose at τ, its angles carried onto the labels of a nearby pose. */
static void pose_between(const motion *m, double tau, const pose *near, pose *s)
{
    const sm_problem *pb = m->pb;
    const sm_planar_problem *planar = m->planar;
    double sc[4];
    sm_time_scaling(pb->timing, tau, sc);
    s->rate.tau = s->tau = tau;
    s->r = sc[0];
    sm_path_eval(&planar->path, s->r, &s->p, &s->dp, &s->ddp);
    s->ddp_norm = sqrt(dot(s->ddp, s->ddp));
    s->ws = sm_planar_solve_wrist(pb, s->p, sm_theta_g_eval(&m->poly, s->r, &s->theta_d, &s->theta_dd));
    if (s->ws.flags)
        return;
    if (pb->has_joint_limits && near) { /* the duration's search needs no angles */
        const sm_wrist *ws = &s->ws;
        double q1 = atan2(ws->k1 * ws->wrist.y - ws->k2 * ws->wrist.x, ws->k1 * ws->wrist.x + ws->k2 * ws->wrist.y);
        double q2 = atan2(ws->s2, ws->c2);
        s->q[0] = q1 + sm_nearest_turn(near->q[0], q1);
        s->q[1] = q2 + sm_nearest_turn(near->q[1], q2);
        s->q[2] = ws->theta - s->q[0] - s->q[1];
    }
    pose_finish(m, s);
}

/* The range over the span of f, known at both ends with its derivative,
 * given |f''| <= f_dd: from each end f stays between two parabolas, whose
 * extremes over [0, h] lie at the ends of that interval. */
static void taylor_range(double fa, double fa_d, double fb, double fb_d, double f_dd, double h,
                         double *lo, double *hi)
{
    double quad = 0.5 * f_dd * h * h;
    *lo = max_of(min_of(fa, fa + fa_d * h - quad), min_of(fb, fb - fb_d * h - quad));
    *hi = min_of(max_of(fa, fa + fa_d * h + quad), max_of(fb, fb - fb_d * h + quad));
}

/* |θg'|, |θg''|, |θg'''| and |θg''''| within rho of c (th[0] to th[3]), by
 * Taylor's expansion about c, which is exact for a polynomial. */
static void theta_bounds(const sm_theta_poly *p, double c, double rho, double th[4])
{
    double d[7];
    d[1] = c * c * (3 * p->a3 + c * (4 * p->a4 + c * (5 * p->a5 + c * 6 * p->a6)));
    d[2] = c * (6 * p->a3 + c * (12 * p->a4 + c * (20 * p->a5 + c * 30 * p->a6)));
    d[3] = 6 * p->a3 + c * (24 * p->a4 + c * (60 * p->a5 + c * 120 * p->a6));
    d[4] = 24 * p->a4 + c * (120 * p->a5 + c * 360 * p->a6);
    d[5] = 120 * p->a5 + c * 720 * p->a6;
    d[6] = 720 * p->a6;
    double sum[4] = {0.0, 0.0, 0.0, 0.0}, term = 1.0;
    for (int k = 0; k <= 5; k++) { /* term = rho^k / k! */
        for (int n = 0; n < 4 && n + k <= 5; n++)
            sum[n] += fabs(d[1 + n + k]) * term;
        term *= rho / (k + 1);
    }
    for (int n = 0; n < 4; n++)
        th[n] = BOUND_SLACK * sum[n];
}

/* The rate limits' part of a span's bounds: |q'| from its ends and |q''|,
 * then |q'''| and |q''''| by the chain rule through the 2R arm.  With e the
 * unit vector at angle φ and e' = de/dφ, a link l e(φ) has third and fourth
 * derivatives l (φ''' e' - 3 φ' φ'' e - φ'^3 e') and l (φ'''' e' -
 * (4 φ' φ''' + 3 φ''^2) e - 6 φ'^2 φ'' e' + φ'^4 e), so J (q1, q12)^(k) is
 * W^(k) plus those terms of the links (φ = q1, q12), and W = P - l3 e(θ)
 * likewise; every term by its bound.  th: |θ'| to |θ''''|; p: |P'''| and
 * |P''''| on the span (INFINITY where a spline's P''' jumps). */
static void rate_sups(const motion *m, const pose *a, const pose *b, double inv_s, double w_hi, const double th[4],
                      const double p[2], double q1_d, double q12_d, double q12_dd, span_bounds *sb)
{
    const sm_arm *arm = &m->planar->arm;
    double h = b->r - a->r, q1_dd = sb->sup_q[1][0], l1 = arm->l1, l2 = arm->l2, l3 = arm->l3;
    for (int j = 0; j < 3; j++)
        sb->sup_q[0][j] = BOUND_SLACK * 0.5 * (fabs(a->rate.q_d[j]) + fabs(b->rate.q_d[j]) + sb->sup_q[1][j] * h);
    double t1 = th[0], t2 = th[1], t3 = th[2], t4 = th[3];
    double w3 = p[0] + l3 * (t3 + 3.0 * t1 * t2 + t1 * t1 * t1);
    double rhs3 = BOUND_SLACK * inv_s *
                  (w3 + l1 * q1_d * (3.0 * q1_dd + q1_d * q1_d) + l2 * q12_d * (3.0 * q12_dd + q12_d * q12_d));
    sb->sup_q[2][0] = rhs3 * m->inv_l1;
    sb->sup_q[2][1] = w_hi * rhs3 * m->inv_l1 * m->inv_l2;
    sb->sup_q[2][2] = BOUND_SLACK * (t3 + rhs3 * m->inv_l2);
    double q1_3 = sb->sup_q[2][0], q12_3 = rhs3 * m->inv_l2;
    double w4 = p[1] + l3 * (t4 + 4.0 * t1 * t3 + 3.0 * t2 * t2 + 6.0 * t1 * t1 * t2 + t1 * t1 * t1 * t1);
    double link1 = 4.0 * q1_d * q1_3 + 3.0 * q1_dd * q1_dd + 6.0 * q1_d * q1_d * q1_dd + q1_d * q1_d * q1_d * q1_d;
    double link2 = 4.0 * q12_d * q12_3 + 3.0 * q12_dd * q12_dd + 6.0 * q12_d * q12_d * q12_dd +
                   q12_d * q12_d * q12_d * q12_d;
    double rhs4 = BOUND_SLACK * inv_s * (w4 + l1 * link1 + l2 * link2);
    sb->sup_q[3][0] = rhs4 * m->inv_l1;
    sb->sup_q[3][1] = w_hi * rhs4 * m->inv_l1 * m->inv_l2;
    sb->sup_q[3][2] = BOUND_SLACK * (t4 + rhs4 * m->inv_l2);
}

/* The bounds on [a, b]; those through the Jacobian only when need_arm. */
static void span_bounds_of(const motion *m, const pose *a, const pose *b, int need_arm, span_bounds *sb)
{
    const sm_planar_problem *planar = m->planar;
    const sm_arm *arm = &planar->arm;
    double h = b->r - a->r, h2_8 = 0.125 * h * h;
    double th[4];
    theta_bounds(&m->poly, 0.5 * (a->r + b->r), 0.5 * h, th);
    double th_d = th[0], th_dd = th[1];
    double p_ddd = sm_path_dddp_over(&planar->path, planar->dddp_bound, a->r, b->r);
    double p_dd = max_of(a->ddp_norm, b->ddp_norm) + 0.5 * p_ddd * h;
    double w_dd = BOUND_SLACK * (p_dd + arm->l3 * (th_dd + th_d * th_d));
    double w_d = max_of(a->speed, b->speed) + 0.5 * w_dd * h;
    double d_max = max_of(a->dist, b->dist) + 0.5 * w_d * h;
    double g_lo, g_hi;
    taylor_range(a->g, a->g_d, b->g, b->g_d, BOUND_SLACK * 2.0 * (w_d * w_d + d_max * w_dd), h, &g_lo, &g_hi);
    double dev_w = w_dd * h2_8;
    /* A ball's motions differ from this one by dθ in θg at each r at most:
     * |W|^2 by 2 l3 |P| dθ and the last link's points by l3 dθ (sm_planar_pose_spread) */
    double dtheta = m->ball * max_of(fabs(sm_a6_weight(a->r)), max_of(fabs(sm_a6_weight(b->r)), a->r < 0.5 && b->r > 0.5 ? 1.0 / 64.0 : 0.0));
    double dg = 0.0, move = 0.0, margin = 0.0;
    if (dtheta > 0.0) {
        double p_max = max_of(sqrt(dot(a->p, a->p)), sqrt(dot(b->p, b->p))) + 0.5 * planar->dp_bound * h;
        dg = SM_BALL_SLACK * 2.0 * arm->l3 * p_max * dtheta;
        move = SM_BALL_SLACK * arm->l3 * dtheta;
        margin = SM_BALL_MARGIN * (arm->l1 + arm->l2 + arm->l3);
    }
    sb->inflate[2] = max_of(dev_w, p_dd * h2_8) + move + margin;
    if (dtheta > 0.0)
        sb->reach_ok = g_lo - dg >= planar->ball_g_lo && g_hi + dg <= planar->ball_g_hi;
    else
        sb->reach_ok = g_lo >= planar->reach_g_lo && g_hi <= planar->reach_g_hi;
    if (!sb->reach_ok || !need_arm) {
        sb->inflate[0] = sb->inflate[1] = INFINITY;
        return;
    }
    /* |s2| is least where |c2| is most, at one end of the range of |W|^2 */
    double l1 = arm->l1, l2 = arm->l2, base = l1 * l1 + l2 * l2;
    double c_lo = (g_lo - base) * m->inv_2l1l2, c_hi = (g_hi - base) * m->inv_2l1l2;
    double inv_s = BOUND_SLACK / sqrt(1.0 - max_of(c_lo * c_lo, c_hi * c_hi)), w_hi = sqrt(g_hi);
    double q1_d = w_d * inv_s * m->inv_l1, q12_d = w_d * inv_s * m->inv_l2;
    /* J q'' = W'' + l1 q1'^2 e(q1) + l2 q12'^2 e(q12) */
    double rhs = (w_dd + l1 * q1_d * q1_d + l2 * q12_d * q12_d) * inv_s * BOUND_SLACK;
    sb->sup_q[1][0] = rhs * m->inv_l1;
    sb->sup_q[1][1] = w_hi * rhs * m->inv_l1 * m->inv_l2;
    sb->sup_q[1][2] = BOUND_SLACK * (th_dd + rhs * m->inv_l2);
    if (m->rates)
        rate_sups(m, a, b, inv_s, w_hi, th, (const double[2]){p_ddd, sm_path_d4_over(&planar->path, planar->d4p_bound, a->r, b->r)},
                  q1_d, q12_d, rhs * m->inv_l2, sb);
    double dev_e = BOUND_SLACK * l1 * (sb->sup_q[1][0] + q1_d * q1_d) * h2_8; /* E = l1 e(q1) */
    double spread = 0.0; /* the elbow moves l3 / |s2| per radian of θg */
    if (dtheta > 0.0) {
        double cb_lo = (g_lo - dg - base) * m->inv_2l1l2, cb_hi = (g_hi + dg - base) * m->inv_2l1l2;
        spread = move * BOUND_SLACK / sqrt(1.0 - max_of(cb_lo * cb_lo, cb_hi * cb_hi)) + margin;
    }
    sb->inflate[0] = dev_e + spread;
    sb->inflate[1] = max_of(dev_e, dev_w) + spread;
}

static int limits_hold(const sm_problem *pb, const pose *a, const pose *b, const span_bounds *sb)
{
    const sm_planar_problem *planar = sm_planar(pb);
    double h = b->r - a->r, lo, hi;
    for (int j = 0; j < 3; j++) {
        taylor_range(a->q[j], a->rate.q_d[j], b->q[j], b->rate.q_d[j], sb->sup_q[1][j], h, &lo, &hi);
        if (lo < planar->joint_min[j] || hi > planar->joint_max[j])
            return 0;
    }
    return 1;
}

/* The rate limits' flags at a pose, from its exact rates. */
static unsigned pose_rate_flags(const sm_problem *pb, const pose *s)
{
    double sc[4], qd[3], qdd[3];
    sm_time_scaling(pb->timing, s->tau, sc);
    sm_rates_in_time(sc, pb->duration, 3, s->rate.q_d, s->rate.q_dd, qd, qdd);
    return sm_planar_rate_flags(pb, qd, qdd);
}

/* Whether the rate limits hold over the span at the problem's duration. */
static int rates_hold(const sm_problem *pb, const pose *a, const pose *b, const span_bounds *sb)
{
    const sm_planar_problem *planar = sm_planar(pb);
    double vel[3], acc[3], t = pb->duration;
    sm_span_rate_bounds(pb->timing, &a->rate, &b->rate, (const double (*)[3])sb->sup_q, vel, acc);
    for (int j = 0; j < 3; j++)
        if ((pb->has_velocity_limits && vel[j] > planar->velocity_max[j] * t) ||
            (pb->has_acceleration_limits && acc[j] > planar->acceleration_max[j] * t * t))
            return 0;
    return 1;
}

static void link_ends(const pose *s, int k, sm_vec2 *from, sm_vec2 *to)
{
    static const sm_vec2 base = {0.0, 0.0};
    *from = k == 0 ? base : k == 1 ? s->elbow : s->ws.wrist;
    *to = k == 0 ? s->elbow : k == 1 ? s->ws.wrist : s->p;
}

static double cross(sm_vec2 a, sm_vec2 b) { return a.x * b.y - a.y * b.x; }
static sm_vec2 lerp(sm_vec2 a, sm_vec2 b, double t) { return (sm_vec2){a.x + t * (b.x - a.x), a.y + t * (b.y - a.y)}; }

/* Whether segments a0-a1 and b0-b1 cross, and at which parameters. */
static int crossing(sm_vec2 a0, sm_vec2 a1, sm_vec2 b0, sm_vec2 b1, double *s, double *t)
{
    sm_vec2 da = sub(a1, a0), db = sub(b1, b0), w = sub(b0, a0);
    double den = cross(da, db);
    if (den == 0.0)
        return 0;
    *s = cross(w, db) / den;
    *t = cross(w, da) / den;
    return *s > 0.0 && *s < 1.0 && *t > 0.0 && *t < 1.0;
}

/* A link's two poses as one hull (sw[0]) and, where the two segments
 * cross, as two (sw[1], sw[2]).  Every point of the link stays near the
 * chord between its own two positions, and those chords fill the hull of
 * the two segments except where the segments cross: a link pivoting about a
 * point on itself (rolling round an obstacle, typically) leaves a wedge of
 * width ~ h there that it never sweeps.  Split at the crossing, each
 * piece's hull is tight to second order. */
static int link_sweeps(const sm_problem *pb, const pose *a, const pose *b, int k, double radius,
                       sm_sweep sw[3])
{
    const sm_planar_problem *planar = sm_planar(pb);
    double s, t, half = 0.5 * (k == 0 ? planar->arm.l1 : k == 1 ? planar->arm.l2 : planar->arm.l3);
    link_ends(a, k, &sw[0].a0, &sw[0].b0);
    link_ends(b, k, &sw[0].a1, &sw[0].b1);
    sw[0].radius = radius;
    sw[0].half_length = half;
    if (!crossing(sw[0].a0, sw[0].b0, sw[0].a1, sw[0].b1, &s, &t))
        return 1;
    double cut = 0.5 * (s + t);
    sm_vec2 mid0 = lerp(sw[0].a0, sw[0].b0, cut), mid1 = lerp(sw[0].a1, sw[0].b1, cut);
    sw[1] = (sm_sweep){sw[0].a0, mid0, sw[0].a1, mid1, radius, cut * half};
    sw[2] = (sm_sweep){mid0, sw[0].b0, mid1, sw[0].b1, radius, (1.0 - cut) * half};
    return 3;
}

/* Drops from mask the obstacles link k's inflated sweep misses: the whole
 * hull first, which most obstacles miss, then the pieces. */
static void clear_missed(const sm_problem *pb, const pose *a, const pose *b, int k, double inflate,
                         uint64_t *mask)
{
    const sm_planar_problem *planar = sm_planar(pb);
    sm_sweep sw[3];
    int pieces = link_sweeps(pb, a, b, k, planar->capsule_radius + inflate, sw);
    for (int w = 0; w < planar->mask_words; w++)
        for (uint64_t bits = mask[w]; bits; bits &= bits - 1) {
            int j = __builtin_ctzll(bits);
            const sm_collider *o = &planar->obstacles[64 * w + j];
            if (!sm_planar_sweep_hits(&sw[0], o) ||
                (pieces == 3 && !sm_planar_sweep_hits(&sw[1], o) && !sm_planar_sweep_hits(&sw[2], o)))
                mask[w] &= ~(1ull << j);
        }
}

/* Proves what it can of t on [a, b]; returns whether anything is left. */
static int resolve(const motion *m, const pose *a, const pose *b, todo *t)
{
    const sm_problem *pb = m->pb;
    span_bounds sb;
    int need_arm = t->limits || t->rates || sm_planar_mask_any(pb, t->pairs[0]) || sm_planar_mask_any(pb, t->pairs[1]);
    span_bounds_of(m, a, b, need_arm, &sb);
    if (sb.reach_ok) {
        t->reach = 0;
        if (t->limits && limits_hold(pb, a, b, &sb))
            t->limits = 0;
        if (t->rates && rates_hold(pb, a, b, &sb))
            t->rates = 0;
    }
    int left = t->reach || t->limits || t->rates;
    for (int k = 0; k < 3; k++) {
        if (isfinite(sb.inflate[k]) && sm_planar_mask_any(pb, t->pairs[k]))
            clear_missed(pb, a, b, k, sb.inflate[k], t->pairs[k]);
        left |= sm_planar_mask_any(pb, t->pairs[k]);
    }
    return left;
}

/* Tests the pose's capsules against the pairs in mask; sets the pairs that
 * hit in hits (when not NULL) and returns whether any did. */
static int pose_hits(const sm_problem *pb, const pose *s, uint64_t mask[3][SM_MASK_WORDS],
                     uint64_t hits[3][SM_MASK_WORDS], int first_only)
{
    const sm_planar_problem *planar = sm_planar(pb);
    sm_capsule links[3];
    int any = 0;
    sm_planar_link_capsules(pb, s->elbow, s->ws.wrist, s->p, links);
    for (int k = 0; k < 3; k++)
        for (int w = 0; w < planar->mask_words; w++)
            for (uint64_t bits = mask[k][w]; bits; bits &= bits - 1) {
                int j = __builtin_ctzll(bits);
                if (!sm_planar_capsule_hits(&links[k], &planar->obstacles[64 * w + j]))
                    continue;
                any = 1;
                if (first_only)
                    return 1;
                hits[k][w] |= 1ull << j;
            }
    return any;
}

static unsigned unproven(const sm_problem *pb, const todo *t)
{
    if (t->reach)
        return SM_FLAG_SINGULAR; /* within rounding of the singular band */
    unsigned f = t->limits ? SM_FLAG_JOINT_LIMIT : 0u;
    if (t->rates)
        f |= (pb->has_velocity_limits ? SM_FLAG_VELOCITY_LIMIT : 0u) |
             (pb->has_acceleration_limits ? SM_FLAG_ACCEL_LIMIT : 0u);
    for (int k = 0; k < 3; k++)
        if (sm_planar_mask_any(pb, t->pairs[k]))
            f |= SM_FLAG_SWEPT_COLLISION;
    return f;
}

/* Splits [a, b] at its midpoint until t is proven or found violated. */
static unsigned split(motion *m, const pose *a, const pose *b, todo t, int depth)
{
    const sm_problem *pb = m->pb;
    if (depth == m->max_depth || m->budget-- <= 0)
        return unproven(pb, &t);
    pose mid;
    pose_between(m, 0.5 * (a->tau + b->tau), a, &mid);
    if (mid.ws.flags)
        return mid.ws.flags; /* the motion leaves the reach band: nothing further holds */
    unsigned found = 0;
    if (t.limits && sm_planar_limit_flags(pb, mid.q)) {
        found |= SM_FLAG_JOINT_LIMIT;
        t.limits = 0;
    }
    unsigned rate_flags = t.rates ? pose_rate_flags(pb, &mid) : 0u;
    if (rate_flags) {
        found |= rate_flags;
        t.rates = 0;
    }
    if (pose_hits(pb, &mid, t.pairs, NULL, 1)) {
        found |= SM_FLAG_SWEPT_COLLISION;
        memset(t.pairs, 0, sizeof t.pairs);
    }
    if (found && m->first_only)
        return found;
    todo right = t;
    if (resolve(m, a, &mid, &t))
        found |= split(m, a, &mid, t, depth + 1);
    if (found & (SM_FLAG_UNREACHABLE | SM_FLAG_SINGULAR) || (found && m->first_only))
        return found;
    if (found & SM_FLAG_JOINT_LIMIT)
        right.limits = 0;
    if (found & (SM_FLAG_VELOCITY_LIMIT | SM_FLAG_ACCEL_LIMIT))
        right.rates = 0;
    if (found & SM_FLAG_SWEPT_COLLISION)
        memset(right.pairs, 0, sizeof right.pairs);
    if (resolve(m, &mid, b, &right))
        found |= split(m, &mid, b, right, depth + 1);
    return found;
}

/* The span from sample i (a, flags *fa) to sample i + 1 (b, *fb): the
 * samples' own collision tests, then the motion between.  hits_a holds
 * a's colliding pairs (filled here for sample 0); hits_b gets b's. */
static void check_span(motion *m, int i, int test_a, const pose *a, const pose *b, unsigned *fa, unsigned *fb,
                       uint64_t hits_a[3][SM_MASK_WORDS], uint64_t hits_b[3][SM_MASK_WORDS])
{
    const sm_problem *pb = m->pb;
    const sm_planar_problem *planar = m->planar;
    size_t row = (size_t)i * (size_t)planar->mask_words, bytes = sizeof(uint64_t) * (size_t)planar->mask_words;
    int sweep = !(a->ws.flags | b->ws.flags) && !(*fa && m->first_only);
    todo t = {sweep, sweep && pb->has_joint_limits, sweep && m->rates, {{0}}};
    memcpy(t.pairs[0], planar->near_base, bytes);
    memcpy(t.pairs[1], planar->sweep_link2 + row, bytes);
    memcpy(t.pairs[2], planar->sweep_link3 + row, bytes);
    int left = sweep && resolve(m, a, b, &t);
    /* t.pairs now holds the pairs whose hull hit (all of them unswept) */
    memset(hits_b, 0, sizeof(uint64_t) * 3 * SM_MASK_WORDS);
    if (test_a && !(a->ws.flags & SM_FLAG_UNREACHABLE) && pose_hits(pb, a, t.pairs, hits_a, 0))
        *fa |= SM_FLAG_COLLISION;
    if (!(b->ws.flags & SM_FLAG_UNREACHABLE) && pose_hits(pb, b, t.pairs, hits_b, 0))
        *fb |= SM_FLAG_COLLISION;
    if (!left)
        return;
    for (int k = 0; k < 3; k++)
        for (int w = 0; w < planar->mask_words; w++)
            t.pairs[k][w] &= ~(hits_a[k][w] | hits_b[k][w]);
    if (!t.reach && !t.limits && !t.rates && !sm_planar_mask_any(pb, t.pairs[0]) &&
        !sm_planar_mask_any(pb, t.pairs[1]) &&
        !sm_planar_mask_any(pb, t.pairs[2]))
        return;
    m->budget = SPLIT_BUDGET;
    *fa |= split(m, a, b, t, 0);
}

/* The capsules of pose s, each spread[k] fatter, against the pairs in mask. */
static int spread_pose_hits(const sm_problem *pb, const pose *s, const double spread[3],
                            uint64_t mask[3][SM_MASK_WORDS])
{
    sm_capsule links[3];
    sm_planar_link_capsules(pb, s->elbow, s->ws.wrist, s->p, links);
    for (int k = 0; k < 3; k++) {
        links[k].radius += spread[k];
        if (sm_planar_link_hits(pb, &links[k], mask[k]))
            return 1;
    }
    return 0;
}

/* The proof of the span from i for the ball of radius rho about the
 * motion's a6, its end poses a and b given: as check_span proves a span
 * for one a6, with every bound widened to hold for the ball's motions
 * (span_bounds_of) and the ends' capsules grown by how far they can move. */
static int prove_ball(motion *m, int i, const pose *a, const pose *b, double rho)
{
    const sm_problem *pb = m->pb;
    const sm_planar_problem *planar = m->planar;
    double spread_a[3] = {0.0, 0.0, 0.0}, spread_b[3] = {0.0, 0.0, 0.0};
    m->ball = rho;
    if (rho > 0.0 && (!sm_planar_pose_spread(pb, &a->ws, a->p, fabs(sm_a6_weight(a->r)) * rho, spread_a) ||
                      !sm_planar_pose_spread(pb, &b->ws, b->p, fabs(sm_a6_weight(b->r)) * rho, spread_b)))
        return 0;
    size_t row = (size_t)i * (size_t)planar->mask_words, bytes = sizeof(uint64_t) * (size_t)planar->mask_words;
    todo t = {1, 0, 0, {{0}}};
    memcpy(t.pairs[0], planar->near_base, bytes);
    memcpy(t.pairs[1], planar->sweep_link2 + row, bytes);
    memcpy(t.pairs[2], planar->sweep_link3 + row, bytes);
    if (!resolve(m, a, b, &t))
        return 1;
    /* t.pairs now holds the pairs whose hull hit */
    if (spread_pose_hits(pb, a, spread_a, t.pairs) || spread_pose_hits(pb, b, spread_b, t.pairs))
        return 0;
    /* a ball that needs more halvings than these is better made smaller */
    m->max_depth = rho > 0.0 ? BALL_SPLIT_DEPTH : SPLIT_DEPTH;
    m->budget = rho > 0.0 ? BALL_SPLIT_BUDGET : SPLIT_BUDGET;
    return split(m, a, b, t, 0) == 0;
}

/* The motion from sample i at a6 and its end poses; 0 when an end is
 * flagged. */
static int span_ends(motion *m, const sm_problem *pb, int i, double a6, pose *a, pose *b)
{
    sm_sample_state st;
    sm_unwrapper u; /* labels unused: the map runs without joint limits */
    motion_init(m, pb, a6, 1);
    for (int k = 0; k < 2; k++) {
        sm_planar_sample_solve(pb, &m->poly, i + k, &u, NULL, &st);
        if (st.flags)
            return 0;
        sample_pose(m, i + k, &st, k ? b : a);
    }
    return 1;
}

static int planar_span_ball(const sm_problem *pb, int i, double a6, double rho)
{
    motion m;
    pose a, b;
    return span_ends(&m, pb, i, a6, &a, &b) && prove_ball(&m, i, &a, &b, rho);
}

/* The radius an end's clearances allow a ball: each link may move by its
 * gap to the nearest obstacle it could reach (the elbow l3 / |s2| per
 * radian of θg, the wrist l3), the wrist's |W|^2 by its distance to the
 * reach band's edges (2 l3 |P| per radian). */
static double end_radius(const sm_problem *pb, const pose *s, int i, double rho)
{
    const sm_planar_problem *planar = sm_planar(pb);
    double weight = fabs(sm_a6_weight(s->r)), l3 = planar->arm.l3;
    if (weight == 0.0)
        return rho;
    double band = min_of(s->g - planar->ball_g_lo, planar->ball_g_hi - s->g);
    rho = min_of(rho, band / (2.0 * l3 * sqrt(dot(s->p, s->p)) * weight));
    size_t row = (size_t)i * (size_t)planar->mask_words;
    const uint64_t *masks[3] = {planar->near_base, planar->sweep_link2 + row, planar->sweep_link3 + row};
    sm_capsule links[3];
    sm_planar_link_capsules(pb, s->elbow, s->ws.wrist, s->p, links);
    for (int k = 0; k < 3; k++) {
        double per_a6 = l3 * weight / (k < 2 ? fabs(s->ws.s2) : 1.0);
        sm_vec2 mid = {0.5 * (links[k].a.x + links[k].b.x), 0.5 * (links[k].a.y + links[k].b.y)};
        for (int w = 0; w < planar->mask_words; w++)
            for (uint64_t bits = masks[k][w]; bits; bits &= bits - 1) {
                const sm_collider *o = &planar->obstacles[64 * w + __builtin_ctzll(bits)];
                /* bounding circles first: most obstacles are too far to matter */
                double reach = rho * per_a6 + links[k].half_length + links[k].radius + o->bound_radius;
                sm_vec2 gap = sub(o->bound_center, mid);
                if (dot(gap, gap) < reach * reach)
                    rho = min_of(rho, sm_planar_capsule_clearance(&links[k], o) / per_a6);
            }
    }
    return rho;
}

static double planar_span_radius(const sm_problem *pb, int i, double a6, double rho_max)
{
    motion m;
    pose a, b;
    if (!span_ends(&m, pb, i, a6, &a, &b))
        return 0.0;
    double rho = 0.5 * end_radius(pb, &b, i, end_radius(pb, &a, i, 2.0 * rho_max));
    for (int tries = 0; tries < BALL_TRIES && rho >= SM_BOUNDARY_TOL; tries++, rho *= 0.5)
        if (prove_ball(&m, i, &a, &b, rho))
            return rho;
    return 0.0;
}

/* Samples first..last and the spans between them, as in order, until one
 * is flagged: its index, else -1.  Each sample's own capsules are tested
 * as the end of the span before it (sample 0's as the start of the first):
 * the route the in-order evaluation takes, so a run that starts later
 * leaves its first sample to the run that covers the span before it. */
static int probe_run(motion *m, int first, int last)
{
    const sm_problem *pb = m->pb;
    pose ends[2];
    unsigned own[2] = {0, 0};
    uint64_t hits[2][3][SM_MASK_WORDS];
    sm_unwrapper u = {pb->q_initial[0], 0.0}; /* labels unused without limits */
    memset(hits, 0, sizeof hits);
    for (int i = first; i <= last; i++) {
        int cur = i & 1, prev = !cur;
        sm_sample_state st;
        sm_planar_sample_solve(pb, &m->poly, i, &u, NULL, &st);
        sample_pose(m, i, &st, &ends[cur]);
        own[cur] = st.flags;
        if (i == first)
            continue;
        check_span(m, i - 1, i - 1 == 0, &ends[prev], &ends[cur], &own[prev], &own[cur], hits[prev], hits[cur]);
        if (own[prev])
            return i - 1;
    }
    return own[last & 1] ? last : -1;
}

/* A feasibility probe (see sample_probe): every span and sample once, from
 * just before where the last probe found a flag, round to it.  Only
 * whether one is flagged is the in-order answer; which one is not. */
static int swept_probe(const sm_problem *pb, double a6)
{
    motion m;
    motion_init(&m, pb, a6, 1);
    int n = pb->num_samples, start = *pb->probe_start > 0 && *pb->probe_start < n ? *pb->probe_start - 1 : 0;
    int at = probe_run(&m, start, n - 1);
    if (at < 0 && start > 0)
        at = probe_run(&m, 0, start);
    if (at >= 0)
        *pb->probe_start = at;
    return at >= 0;
}

static int swept_evaluate(const sm_problem *pb, double a6, sm_sample *samples, int give_up_after,
                          unsigned *flags)
{
    if (!samples && !flags && sm_deadline_passed(pb->deadline))
        return pb->num_samples; /* the deadline's pessimistic answer */
    if (sm_planar_probe_applies(pb, samples, give_up_after, flags))
        return swept_probe(pb, a6);
    motion m;
    motion_init(&m, pb, a6, samples == NULL);
    pose ends[2];
    unsigned own[2] = {0, 0}, all = 0;
    uint64_t hits[2][3][SM_MASK_WORDS];
    int violations = 0, n = pb->num_samples, done = 0;
    sm_unwrapper u;
    memset(hits, 0, sizeof hits);
    for (int i = 0; i < n && !done; i++) {
        int cur = i & 1, prev = !cur;
        sm_sample_state st;
        sm_planar_sample_solve(pb, &m.poly, i, &u, samples ? &samples[i] : NULL, &st);
        sample_pose(&m, i, &st, &ends[cur]);
        own[cur] = st.flags;
        if (i == 0)
            continue;
        check_span(&m, i - 1, i - 1 == 0, &ends[prev], &ends[cur], &own[prev], &own[cur], hits[prev], hits[cur]);
        if (samples)
            samples[i - 1].flags = own[prev];
        violations += own[prev] != 0;
        all |= own[prev];
        done = !samples && violations > give_up_after;
        if (SM_DEADLINE_CHECK_DUE(i, samples, flags) && sm_deadline_passed(pb->deadline))
            return n;
    }
    if (!done) {
        int last = (n - 1) & 1;
        if (samples)
            samples[n - 1].flags = own[last];
        violations += own[last] != 0;
        all |= own[last];
    }
    if (flags)
        *flags = all;
    return violations;
}

static int planar_evaluate(const sm_problem *pb, double a6, sm_sample *samples, int give_up_after, unsigned *flags,
                           int swept)
{
    if (swept)
        return swept_evaluate(pb, a6, samples, give_up_after, flags);
    return sm_planar_samples_evaluate(pb, a6, samples, give_up_after, flags);
}

/* Joint limits act on unwrapped angles and rate limits on derivatives, not
 * on (r, θg) alone: with either, the planar map is off. */
static int planar_map_applies(const sm_problem *pb)
{
    return !pb->has_joint_limits && !pb->has_velocity_limits && !pb->has_acceleration_limits;
}


/* ---- the shortest duration ----
 *
 * Rates scale as 1/T and 1/T², so the shortest T under the limits is the
 * largest, over the motion and the joints, of |q̇| / v_max and √(|q̈| / a_max)
 * at T = 1.  The samples give a lower bound on it.  A span's bounds give
 * the most any of its poses can need; the span that may need the most is
 * halved first, its middle raising the lower bound, until no span may need
 * more than the lower bound (within DURATION_TOL).  Should the budget run
 * out first, the answer is the largest bound left: too long then, never
 * too short.  A span whose reach cannot be bounded after DURATION_DEPTH
 * halvings passes too near a singular pose for its rates to have a bound. */
#define DURATION_TOL 1e-7
#define DURATION_DEPTH 40
#define DURATION_BUDGET 100000 /* halvings over the whole search */

typedef struct {
    double tau_a, tau_b, need; /* need: the most the span's poses may need */
    int depth;
} duration_span;

typedef struct {
    double need; /* the largest duration a pose needs so far */
    int joint;
    unsigned limit;
    duration_span *heap; /* a max-heap on need */
    int count, capacity;
} duration_search;

static void need_at(const sm_problem *pb, const pose *s, duration_search *d)
{
    const sm_planar_problem *planar = sm_planar(pb);
    double sc[4], qd[3], qdd[3];
    sm_time_scaling(pb->timing, s->tau, sc);
    sm_rates_in_time(sc, 1.0, 3, s->rate.q_d, s->rate.q_dd, qd, qdd);
    for (int j = 0; j < 3; j++) {
        double v = pb->has_velocity_limits ? fabs(qd[j]) / planar->velocity_max[j] : 0.0;
        double a = pb->has_acceleration_limits ? sqrt(fabs(qdd[j]) / planar->acceleration_max[j]) : 0.0;
        if (v > d->need)
            d->need = v, d->joint = j, d->limit = SM_FLAG_VELOCITY_LIMIT;
        if (a > d->need)
            d->need = a, d->joint = j, d->limit = SM_FLAG_ACCEL_LIMIT;
    }
}

/* The most any pose of the span can need, by its bounds. */
static double span_need(const motion *m, const pose *a, const pose *b)
{
    const sm_problem *pb = m->pb;
    const sm_planar_problem *planar = m->planar;
    span_bounds sb;
    double vel[3], acc[3], need = 0.0;
    span_bounds_of(m, a, b, 1, &sb);
    if (!sb.reach_ok)
        return INFINITY;
    sm_span_rate_bounds(pb->timing, &a->rate, &b->rate, (const double (*)[3])sb.sup_q, vel, acc);
    for (int j = 0; j < 3; j++) {
        if (pb->has_velocity_limits)
            need = max_of(need, vel[j] / planar->velocity_max[j]);
        if (pb->has_acceleration_limits)
            need = max_of(need, sqrt(acc[j] / planar->acceleration_max[j]));
    }
    return need;
}

static int heap_push(duration_search *d, duration_span s)
{
    if (d->count == d->capacity) {
        int cap = d->capacity ? 2 * d->capacity : 256;
        duration_span *h = realloc(d->heap, sizeof *h * (size_t)cap);
        if (!h)
            return 0;
        d->heap = h, d->capacity = cap;
    }
    int i = d->count++;
    for (; i > 0 && d->heap[(i - 1) / 2].need < s.need; i = (i - 1) / 2)
        d->heap[i] = d->heap[(i - 1) / 2];
    d->heap[i] = s;
    return 1;
}

static duration_span heap_pop(duration_search *d)
{
    duration_span top = d->heap[0], last = d->heap[--d->count];
    int i = 0;
    for (int c; (c = 2 * i + 1) < d->count; i = c) {
        if (c + 1 < d->count && d->heap[c + 1].need > d->heap[c].need)
            c++;
        if (d->heap[c].need <= last.need)
            break;
        d->heap[i] = d->heap[c];
    }
    if (d->count > 0)
        d->heap[i] = last;
    return top;
}

/* Keeps the span for halving unless its bound settles it already; a span
 * that may not be halved again keeps its bound in *left. */
static int consider(duration_search *d, const motion *m, const pose *a, const pose *b, int depth, double *left)
{
    double need = span_need(m, a, b);
    if (need <= d->need * (1.0 + DURATION_TOL))
        return 1;
    if (depth == DURATION_DEPTH) {
        *left = max_of(*left, need);
        return 1;
    }
    return heap_push(d, (duration_span){a->tau, b->tau, need, depth});
}

int sm_planar_shortest_duration(const sm_problem *pb, double a6, double *duration, double *lower, int *joint,
                                unsigned *limit)
{
    motion m;
    motion_init(&m, pb, a6, 0);
    m.rates = 1;
    duration_search d = {0.0, 0, SM_FLAG_VELOCITY_LIMIT, NULL, 0, 0};
    pose ends[2], mid;
    int ok = 1, n = pb->num_samples;
    double left = 0.0;
    for (int i = 0; i < n; i++) { /* the samples first: the bound the spans are held to */
        pose_between(&m, pb->tau[i], NULL, &ends[0]);
        if (ends[0].ws.flags)
            left = INFINITY;
        else
            need_at(pb, &ends[0], &d);
    }
    if (isfinite(left))
        pose_between(&m, pb->tau[0], NULL, &ends[0]);
    for (int i = 0; isfinite(left) && ok && i + 1 < n; i++) { /* each end solved once, as a span's end */
        pose_between(&m, pb->tau[i + 1], NULL, &ends[!(i & 1)]);
        ok = consider(&d, &m, &ends[i & 1], &ends[!(i & 1)], 0, &left);
    }
    for (int budget = DURATION_BUDGET; ok && isfinite(left) && d.count > 0 && budget > 0; budget--) {
        if (d.heap[0].need <= d.need * (1.0 + DURATION_TOL)) /* and so is every other span */
            break;
        duration_span s = heap_pop(&d);
        pose_between(&m, s.tau_a, NULL, &ends[0]);
        pose_between(&m, s.tau_b, NULL, &ends[1]);
        pose_between(&m, 0.5 * (s.tau_a + s.tau_b), NULL, &mid);
        if (mid.ws.flags) {
            left = INFINITY;
            break;
        }
        need_at(pb, &mid, &d);
        ok = consider(&d, &m, &ends[0], &mid, s.depth + 1, &left) && consider(&d, &m, &mid, &ends[1], s.depth + 1, &left);
    }
    for (int k = 0; k < d.count; k++)
        left = max_of(left, d.heap[k].need);
    free(d.heap);
    *joint = d.joint;
    *limit = d.limit;
    *lower = d.need;
    ok = ok && isfinite(left);
    *duration = ok ? max_of(d.need * (1.0 + DURATION_TOL), left) : d.need * (1.0 + DURATION_TOL);
    return ok;
}

const sm_arm_model SM_PLANAR_MODEL = {
    .name = "planar",
    .redundancy = "theta_g",
    .joints = 3,
    .validate = sm_planar_request_validate,
    .validate_poses = sm_planar_poses_validate,
    .sample_work = sm_planar_sample_work,
    .robot_defaults = NULL,
    .create = sm_planar_create,
    .destroy = sm_planar_destroy,
    .setup = sm_planar_setup,
    .evaluate = planar_evaluate,
    .violation = sm_planar_violation,
    .sample_violation = sm_planar_sample_violation,
    .sample_ball = sm_planar_sample_ball,
    .span_ball = planar_span_ball,
    .sample_radius = sm_planar_sample_radius,
    .span_radius = planar_span_radius,
    .sample_blocked = sm_planar_sample_blocked,
    .map_applies = planar_map_applies,
    .shortest_duration = sm_planar_shortest_duration,
    .goal = sm_planar_goal,
    .goal_missed = sm_planar_goal_missed,
    .recheck = NULL,
    .repair = sm_planar_repair,
    .forward = sm_planar_forward,
    .singular_measure = "|s2|",
    .singular_guard = SM_SINGULAR_S2,
    .proves_rates = 1,
    .samples_first = 0,
};
