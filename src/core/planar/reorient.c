/* The end-interval scans of repair: at a fixed end-effector point, the
 * interval of θg the arm can turn through (a self-motion) about a given
 * configuration, what cuts it at each end, the joint labels the turn
 * arrives with, and where reach lets the elbow change branch. */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "arm.h"
#include "collision.h"
#include "planar.h"
#include "reorient.h"

#define ANGLE_TOL 1e-9 /* an interval's ends are bisected to this */

static double angle_sum(const double q[3]) { return q[0] + q[1] + q[2]; }

/* The flags of the arm holding ro's point at orientation theta, its angles
 * carried on from u (which moves on to them); every obstacle is tested. */
static unsigned pose_flags(const sm_problem *pb, const sm_reorientation *ro, double theta, sm_unwrapper *u,
                           double q[3])
{
    sm_wrist ws = sm_planar_solve_wrist(pb, ro->at, theta);
    if (ws.flags)
        return ws.flags;
    sm_planar_unwrap_angles(pb, u, 0, &ws, q);
    unsigned f = pb->has_joint_limits ? sm_planar_limit_flags(pb, q) : 0u;
    sm_capsule links[3];
    sm_planar_link_capsules(pb, sm_planar_elbow_point(pb, &ws), ws.wrist, ro->at, links);
    for (int k = 0; k < 3 && !(f & SM_FLAG_COLLISION); k++)
        if (sm_planar_link_hits(pb, &links[k], ro->all))
            f |= SM_FLAG_COLLISION;
    return f;
}

/* One way from theta0 until the first flagged scan point, whose boundary is
 * then bisected; u holds theta0's labels. */
static void scan_side(const sm_problem *pb, sm_reorientation *ro, sm_unwrapper u, int dir)
{
    double *table = dir > 0 ? ro->q1_hi : ro->q1_lo, good = ro->span.theta0, q[3];
    unsigned cut = 0;
    int k;
    table[0] = u.q1_prev;
    for (k = 1; k <= SM_REORIENT_STEPS; k++) {
        double theta = ro->span.theta0 + dir * k * SM_REORIENT_STEP;
        sm_unwrapper v = u;
        if ((cut = pose_flags(pb, ro, theta, &v, q)) != 0) {
            double bad = theta;
            while (fabs(bad - good) > ANGLE_TOL) {
                double mid = 0.5 * (good + bad);
                sm_unwrapper w = u;
                unsigned f = pose_flags(pb, ro, mid, &w, q);
                if (mid == good || mid == bad)
                    break;
                if (f) {
                    bad = mid;
                    cut = f;
                } else {
                    good = mid;
                }
            }
            break;
        }
        u = v;
        table[k] = u.q1_prev;
        good = theta;
    }
    if (dir > 0) {
        ro->span.hi = good;
        ro->span.cut_hi = cut;
        ro->n_hi = k;
    } else {
        ro->span.lo = good;
        ro->span.cut_lo = cut;
        ro->n_lo = k;
    }
}

void sm_planar_reorientation_scan(const sm_problem *pb, sm_vec2 at, const double q[3], sm_reorientation *ro)
{
    const sm_planar_problem *planar = sm_planar(pb);
    double q_here[3];
    memcpy(ro->q0, q, sizeof ro->q0);
    ro->at = at;
    memset(ro->all, 0, sizeof ro->all);
    for (int j = 0; j < planar->num_obstacles; j++)
        ro->all[j / 64] |= (uint64_t)1 << (j % 64);
    ro->span.theta0 = ro->span.lo = ro->span.hi = angle_sum(q);
    ro->n_lo = ro->n_hi = 1;
    ro->q1_lo[0] = ro->q1_hi[0] = q[0];
    sm_wrist ws = sm_planar_solve_wrist(pb, at, ro->span.theta0);
    sm_unwrapper u = {q[0], sm_nearest_turn(q[1], atan2(ws.s2, ws.c2))};
    ro->q2_offset = u.q2_offset;
    ro->span.flags0 = ro->span.cut_lo = ro->span.cut_hi = pose_flags(pb, ro, ro->span.theta0, &u, q_here);
    if (ro->span.flags0)
        return;
    scan_side(pb, ro, u, 1);
    scan_side(pb, ro, u, -1);
}

void sm_planar_reorientation_labels(const sm_problem *pb, const sm_reorientation *ro, double theta, double q[3])
{
    if (theta == ro->span.theta0) {
        memcpy(q, ro->q0, sizeof ro->q0);
        return;
    }
    /* The steps from theta0, clamped to the table before any conversion: a
     * non-finite theta (COBYLA fed a non-finite cost) must not become a
     * long it cannot hold. */
    double steps = (theta - ro->span.theta0) / SM_REORIENT_STEP;
    long k = !(steps > -ro->n_lo) ? -ro->n_lo : steps >= ro->n_hi ? ro->n_hi : lround(steps);
    double q1 = k >= 0 ? ro->q1_hi[k < ro->n_hi ? k : ro->n_hi - 1]
                       : ro->q1_lo[-k < ro->n_lo ? -k : ro->n_lo - 1];
    sm_unwrapper u = {q1, ro->q2_offset};
    sm_wrist ws = sm_planar_solve_wrist(pb, ro->at, theta);
    sm_planar_unwrap_angles(pb, &u, 0, &ws, q);
}

#define REACH_FLAGS (SM_FLAG_UNREACHABLE | SM_FLAG_SINGULAR)
#define BRANCH_MARGIN 1e-4 /* rad of θg inside the reach limit, so s2 is clearly signed */

/* Where the configuration's branch meets the other one: the end of its
 * reorientation nearest theta0 that reach cuts; the pose just inside it on
 * both branches, with matching labels.  0 when reach cuts neither end. */
int sm_planar_reorientation_crossing(const sm_problem *pb, const sm_reorientation *ro, double q_this[3],
                           double q_other[3], double *c2)
{
    const sm_planar_problem *planar = sm_planar(pb);
    int lo = (ro->span.cut_lo & REACH_FLAGS) != 0, hi = (ro->span.cut_hi & REACH_FLAGS) != 0;
    if (!lo && !hi)
        return 0;
    int use_hi = hi && (!lo || ro->span.hi - ro->span.theta0 <= ro->span.theta0 - ro->span.lo);
    double end = use_hi ? ro->span.hi : ro->span.lo, inside = end + (use_hi ? -BRANCH_MARGIN : BRANCH_MARGIN);
    double theta = (inside - ro->span.theta0) * (end - ro->span.theta0) > 0.0 ? inside : ro->span.theta0;
    sm_planar_reorientation_labels(pb, ro, theta, q_this);
    *c2 = sm_ik(&planar->arm, ro->at, theta, -planar->sigma, q_other);
    q_other[0] += sm_nearest_turn(q_this[0], q_other[0]);
    q_other[1] += sm_nearest_turn(q_this[1], q_other[1]);
    q_other[2] = theta - q_other[0] - q_other[1];
    return 1;
}

