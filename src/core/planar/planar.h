/* The planar 3R arm behind the arm interface: its part of the problem,
 * the closed-form IK per sample, the checks between samples and their
 * ball proofs (planar_problem.c, planar_request.c, trajectory.c,
 * swept.c, planar_repair.c). */
#ifndef SM_PLANAR_H
#define SM_PLANAR_H

#include <stdint.h>

#include <selfmotion/selfmotion.h>

#include "arm.h"
#include "collision.h"
#include "path.h"
#include "theta.h"

/* The planar arm's model (its table: swept.c). */
extern const sm_arm_model SM_PLANAR_MODEL;

/* |s2| below this marks a sample SINGULAR: the 2R Jacobian's determinant is
 * l1 l2 s2, so joint rates grow as 1/s2 there. */
#define SM_SINGULAR_S2 1e-6

#define SM_MASK_WORDS (SM_MAX_OBSTACLES / 64)

/* The planar arm's part of a problem (planar_problem.c). */
typedef struct {
    sm_arm arm;
    int sigma; /* elbow branch of the start configuration */
    double capsule_radius;
    double joint_min[3], joint_max[3], velocity_max[3], acceleration_max[3];
    sm_path path;
    double dp_bound, dddp_bound, d4p_bound; /* |P'|, |P'''|, |P''''| over [0, 1] */
    /* |W|^2 of a wrist point W with |s2| >= SM_SINGULAR_S2: the band the
     * swept checks keep the wrist in. */
    double reach_g_lo, reach_g_hi;
    /* The band a ball proof keeps to: narrower by a relative and an
     * absolute slack, since with l1 = l2 the inner edge is near 0, where a
     * relative one alone is below c2's rounding. */
    double ball_g_lo, ball_g_hi;
    sm_vec2 *p, *dp, *ddp; /* path and its r-derivatives at the samples' r */
    int num_obstacles;
    sm_collider *obstacles;
    /* Obstacle masks, mask_words words each (bit j of word w: obstacle 64 w
     * + j; bits past num_obstacles are zero): the obstacles each link could
     * reach, by bounds that do not depend on a6.  Link 1 stays within l1 of
     * the base, link 2 within l2 + l3 of P(r), link 3 within l3 of it; at
     * sample i (near_link2, near_link3: row i) and over the motion from
     * sample i to i + 1 (sweep_link2, sweep_link3), where P(r) stays within
     * dp_bound h / 2 of one end. */
    int mask_words;
    uint64_t near_base[SM_MASK_WORDS];
    uint64_t *near_link2, *near_link3, *sweep_link2, *sweep_link3;
} sm_planar_problem;

static inline const sm_planar_problem *sm_planar(const sm_problem *pb) { return pb->arm_state; }

/* The planar arm's validation (planar_request.c). */
sm_status sm_planar_request_validate(const sm_request *req, char *msg, size_t len);
sm_status sm_planar_poses_validate(const sm_request *req, char *msg, size_t len);
double sm_planar_sample_work(const sm_request *req);

/* The planar arm's state and set-up (planar_problem.c), its goal. */
void *sm_planar_create(void);
void sm_planar_destroy(void *state);
int sm_planar_setup(sm_problem *prob, void *state, const sm_request *req);
sm_goal_match sm_planar_goal(const sm_problem *prob, const sm_request *req, const double *q_end, int *turns);
void sm_planar_goal_missed(const sm_result *res, char *buf, size_t len);
void sm_planar_forward(const sm_problem *prob, const double *q, double position[3], double orientation[4],
                       double *redundancy);
/* How a plan ending at q_end on elbow branch sigma compares with q_final;
 * turns gets q_end - q_final in whole turns (planar_problem.c). */
sm_goal_match sm_planar_goal_of(int sigma, const double q_end[3], const double q_final[3], int turns[3]);

/* The planar arm's evaluations (trajectory.c), behind its model. */
int sm_planar_samples_evaluate(const sm_problem *prob, double a6, sm_sample *samples, int give_up_after,
                               unsigned *flags);
double sm_planar_violation(const sm_problem *prob, double a6);
double sm_planar_sample_violation(const sm_problem *prob, int i, double a6);
int sm_planar_sample_ball(const sm_problem *prob, int i, double a6, double rho);
double sm_planar_sample_radius(const sm_problem *prob, int i, double a6, double rho_max);
double sm_planar_sample_blocked(const sm_problem *prob, int i, double a6);

/* One a6 at the samples (trajectory.c). */

/* The part of a sample the flags need: no atan2, since the elbow point
 * follows from c1 = cos q1, s1 = sin q1 directly (docs/method.md §2). */
typedef struct {
    double theta, ct, st;
    sm_vec2 wrist;
    double c2, s2; /* c2 clamped to [-1, 1] */
    double k1, k2; /* l1 + l2 c2, l2 s2 */
    unsigned flags; /* UNREACHABLE or SINGULAR */
} sm_wrist;

sm_wrist sm_planar_solve_wrist(const sm_problem *prob, sm_vec2 p, double theta);
sm_vec2 sm_planar_elbow_point(const sm_problem *prob, const sm_wrist *ws);
/* The three links at a pose whose elbow is known. */
void sm_planar_link_capsules(const sm_problem *prob, sm_vec2 elbow, sm_vec2 wrist, sm_vec2 p,
                             sm_capsule links[3]);
/* Whether the link hits one of the obstacles in mask (mask_words words). */
int sm_planar_link_hits(const sm_problem *prob, const sm_capsule *link, const uint64_t *mask);
/* Whether mask (mask_words words) has any obstacle in it. */
int sm_planar_mask_any(const sm_problem *prob, const uint64_t *mask);

/* Angles in (-pi, pi] carried onto the start configuration's own labels at
 * sample 0, then kept continuous. */
typedef struct {
    double q1_prev, q2_offset;
} sm_unwrapper;

void sm_planar_unwrap_angles(const sm_problem *prob, sm_unwrapper *u, int first, const sm_wrist *ws,
                             double q[3]);
unsigned sm_planar_limit_flags(const sm_problem *prob, const double q[3]);
/* VELOCITY_LIMIT and ACCEL_LIMIT of rates in time against the limits. */
unsigned sm_planar_rate_flags(const sm_problem *prob, const double qd[3], const double qdd[3]);
/* The joints' first and second r-derivatives at a pose, from the path's
 * (dp, ddp) and θg's (th_d, th_dd); 0 (NaN) where they are undefined. */
int sm_planar_joint_derivs(const sm_problem *prob, const sm_wrist *ws, sm_vec2 elbow, sm_vec2 dp, sm_vec2 ddp,
                           double th_d, double th_dd, double q_d[3], double q_dd[3]);

/* Sample i's own angles and the flags that need no collision test (reach,
 * singularity, joint, velocity and acceleration limits); fills *fill (flags
 * aside) when not NULL. */
typedef struct {
    double theta_d, theta_dd; /* dθg/dr (swept checks and rates only), d²θg/dr² (rates only) */
    sm_wrist ws;
    double q[3]; /* unwrapped; only when angles are needed */
    unsigned flags;
} sm_sample_state;

void sm_planar_sample_solve(const sm_problem *prob, const sm_theta_poly *poly, int i, sm_unwrapper *u,
                            sm_sample *fill, sm_sample_state *st);

/* How far each link's points can move (spread) when θg moves by up to
 * dtheta at the path point p from the pose ws; 0 when the move can leave
 * the reach band. */
int sm_planar_pose_spread(const sm_problem *prob, const sm_wrist *ws, sm_vec2 p, double dtheta, double spread[3]);

/* Whether an evaluation is a feasibility probe (only 0 or not wanted: no
 * output, give_up_after 0) that may visit the samples in another order. */
int sm_planar_probe_applies(const sm_problem *prob, const sm_sample *samples, int give_up_after, const unsigned *flags);

/* The shortest duration under the problem's rate limits for a6 (swept.c),
 * proven for the whole motion (returns 1), with the joint and limit
 * (SM_FLAG_*) that bind; 0 when the motion is unreachable somewhere or
 * passes too near a singular pose for its rates to be bounded, and then
 * only the samples' need is in *duration.  *lower is what the poses found need: the proof
 * closes on it within 1e-7, unless its bounds are loose (near a singular
 * pose) or its budget runs out. */
int sm_planar_shortest_duration(const sm_problem *prob, double a6, double *duration, double *lower, int *joint,
                                unsigned *limit);

/* The planar arm's repairs (planar_repair.c), its model's repair slot. */
int sm_planar_repair(sm_planner *planner, const sm_request *req, sm_result *res, long *evaluations, char *why,
                     size_t len);

#endif /* SM_PLANAR_H */
