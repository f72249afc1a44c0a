/* Forward and closed-form inverse kinematics of the planar 3R arm. */
#include <math.h>

#include "core.h"

void sm_fk_points(const sm_arm *arm, const double q[3], sm_vec2 pts[4])
{
    double a1 = q[0], a12 = q[0] + q[1], a123 = q[0] + q[1] + q[2];
    pts[0].x = pts[0].y = 0.0;
    pts[1].x = arm->l1 * cos(a1);
    pts[1].y = arm->l1 * sin(a1);
    pts[2].x = pts[1].x + arm->l2 * cos(a12);
    pts[2].y = pts[1].y + arm->l2 * sin(a12);
    pts[3].x = pts[2].x + arm->l3 * cos(a123);
    pts[3].y = pts[2].y + arm->l3 * sin(a123);
}

sm_vec2 sm_fk(const sm_arm *arm, const double q[3], double *theta_g)
{
    sm_vec2 pts[4];
    sm_fk_points(arm, q, pts);
    if (theta_g)
        *theta_g = q[0] + q[1] + q[2];
    return pts[3];
}

int sm_elbow_branch(const double q[3]) { return sin(q[1]) < 0.0 ? -1 : 1; }

/* docs/method.md §2.  Where the wrist is out of reach, c2 is clamped to ±1: the arm
 * stretches (or folds) toward the wrist, the closest it can come. */
double sm_ik(const sm_arm *arm, sm_vec2 p, double theta_g, int sigma, double q[3])
{
    double wx = p.x - arm->l3 * cos(theta_g), wy = p.y - arm->l3 * sin(theta_g);
    double c2 = (wx * wx + wy * wy - arm->l1 * arm->l1 - arm->l2 * arm->l2) /
                (2.0 * arm->l1 * arm->l2);
    double c = fmax(-1.0, fmin(1.0, c2));
    double s = (sigma < 0 ? -1.0 : 1.0) * sqrt(1.0 - c * c);
    double k1 = arm->l1 + arm->l2 * c, k2 = arm->l2 * s;
    q[1] = atan2(s, c);
    /* atan2 needs no division by |w|^2, and stays defined when the clamped
     * pose does not reach the wrist. */
    q[0] = atan2(k1 * wy - k2 * wx, k1 * wx + k2 * wy);
    q[2] = remainder(theta_g - q[0] - q[1], 2.0 * SM_PI);
    return c2;
}
