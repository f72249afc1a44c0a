/* The planar arm's reorientations at a fixed end point (reorient.c). */
#ifndef SM_PLANAR_REORIENT_H
#define SM_PLANAR_REORIENT_H

#include "core.h"
#include "planar.h"
#include "repair.h"

#define SM_REORIENT_STEPS 720 /* scan points per turn of θg, each way from the start */
#define SM_REORIENT_STEP (SM_TWO_PI / SM_REORIENT_STEPS)

/* The θg interval [lo, hi] around theta0 that the arm can turn through
 * while holding `at`, and the q1 labels met on the way (q2's offset is fixed
 * on one branch, q3 follows from θg), so that a pose inside it gets the
 * labels the self-motion arrives with. */
typedef struct {
    sm_vec2 at;
    uint64_t all[SM_MASK_WORDS]; /* every obstacle */
    double q0[3];
    sm_end_interval span; /* of θg */
    double q2_offset;
    int n_lo, n_hi;
    double q1_lo[SM_REORIENT_STEPS + 1], q1_hi[SM_REORIENT_STEPS + 1]; /* at theta0 -/+ k steps */
} sm_reorientation;

/* Scans the interval about q, holding at; q must be on the problem's
 * elbow branch. */
void sm_planar_reorientation_scan(const sm_problem *prob, sm_vec2 at, const double q[3], sm_reorientation *ro);
/* The pose at theta inside the interval, with the labels the self-motion
 * from q0 arrives with; q0 itself at theta0. */
void sm_planar_reorientation_labels(const sm_problem *prob, const sm_reorientation *ro, double theta, double q[3]);
/* Where the branch meets the other one: the end nearest theta0 that reach
 * cuts; the pose just inside it on both branches, with matching labels, and
 * c2 there.  0 when reach cuts neither end. */
int sm_planar_reorientation_crossing(const sm_problem *prob, const sm_reorientation *ro, double q_this[3],
                                     double q_other[3], double *c2);

#endif /* SM_PLANAR_REORIENT_H */
