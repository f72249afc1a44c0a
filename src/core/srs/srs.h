/* The seven-joint SRS arm's kinematics (srs.c, rotation.c). */
#ifndef SM_SRS_H
#define SM_SRS_H

#include <selfmotion/selfmotion.h>

typedef struct {
    double m[3][3];
} sm_mat3;

typedef struct {
    sm_mat3 R; /* the flange's orientation */
    sm_vec3 p; /* and position */
} sm_pose3;

/* The link offsets of the DH table: base to shoulder, shoulder to elbow,
 * elbow to wrist, wrist to flange (metres). */
typedef struct {
    double d_bs, d_se, d_ew, d_wf;
} sm_srs;

extern const sm_srs SM_IIWA14, SM_IIWA7;

/* The global configuration: the signs of q2, q4 and q6 (taken in [-pi,
 * pi]), each +1 or -1. */
typedef struct {
    int gc2, gc4, gc6;
} sm_srs_config;

typedef struct {
    sm_vec3 shoulder, elbow, wrist; /* frames 1, 3 and 5 */
    sm_pose3 flange;                /* frame 7 */
} sm_srs_skeleton;

void sm_srs_fk(const sm_srs *arm, const double q[7], sm_srs_skeleton *out);
sm_srs_config sm_srs_config_of(const double q[7]);
/* The joints that put the flange at pose with arm angle psi in global
 * configuration gc; returns c4, out of reach when |c4| > 1 (the angles are
 * then those of c4 clamped).  Each angle in [-pi, pi].  At the singular set
 * (q2 or q6 at 0, or the wrist above the shoulder) the joints about it are
 * not defined: callers flag |q2|, |q4|, |q6| or rho/L under the
 * guard (1e-3) SINGULAR, as the planar planner flags |s2|. */
double sm_srs_ik(const sm_srs *arm, const sm_pose3 *flange, double psi, sm_srs_config gc, double q[7]);
/* The arm angle of q, in [-pi, pi]; 0 with the wrist on the shoulder. */
double sm_srs_arm_angle(const sm_srs *arm, const double q[7]);
/* Rotations: Exp of a rotation vector, and Log (its length in [0, pi]);
 * the orientation path of docs/seven-joint.md §5, Ri Exp(r Log(Ri^T Rf)), the shortest
 * rotation from Ri to Rf at a constant rate in r. */
sm_mat3 sm_so3_exp(sm_vec3 w);
sm_vec3 sm_so3_log(const sm_mat3 *R);
sm_mat3 sm_orientation_at(const sm_mat3 *Ri, const sm_mat3 *Rf, double r);
/* The arm angles in [-pi, pi] at which IK(flange, psi, gc) is reachable
 * and every joint within [lo, hi] (its angle in [-pi, pi]), as sorted
 * intervals with closed-form ends; an interval that wraps through pi is
 * two, one ending at pi and one starting at -pi.  Returns their count, at
 * most max (*truncated says if there were more). */
#define SM_SRS_MAX_LIMIT_INTERVALS 32
int sm_srs_limit_intervals(const sm_srs *arm, const sm_pose3 *flange, sm_srs_config gc, const double lo[7],
                           const double hi[7], sm_interval *out, int max, int *truncated);

/* The joints as functions of psi at one flange pose (sm_srs_form_of): R03(psi) =
 * r03[0] sin psi + r03[1] cos psi + r03[2], R47 likewise; c4 and q4 do not
 * depend on psi. */
typedef struct {
    sm_mat3 r03[3], r47[3];
    double c4, q4;
} sm_srs_form;

void sm_srs_form_of(const sm_srs *arm, const sm_pose3 *flange, int gc4, sm_srs_form *f);
void sm_srs_joints_at(const sm_srs_form *f, double psi, sm_srs_config gc, double q[7]);

#endif /* SM_SRS_H */
