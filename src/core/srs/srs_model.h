/* The seven-joint arm behind the arm interface: its part of the problem,
 * the poses of the path and their arm-angle intervals (srs_problem.c),
 * one candidate (srs_evaluate.c), the map's proofs (srs_balls.c), the
 * shortest duration (srs_duration.c), validation (srs_request.c) and the
 * repairs (srs_repair.c). */
#ifndef SM_SRS_MODEL_H
#define SM_SRS_MODEL_H

#include <selfmotion/selfmotion.h>

#include "arm.h"
#include "collision3.h"
#include "core.h"
#include "path.h"
#include "srs.h"
#include "theta.h"
#include "vec3.h"

/* The seven-joint arm's model (its table: srs_problem.c). */
extern const sm_arm_model SM_SRS_MODEL;

typedef struct sm_srs_problem sm_srs_problem;

/* How a plan ending at q_end meets q_final, turns its whole turns from
 * it, for an arm that keeps its global configuration (srs_problem.c). */
sm_goal_match sm_srs_goal_of(const double q_end[7], const double q_final[7], int turns[7]);

/* The flags of sample i's pose held at arm angle psi: reach, the singular
 * set, the joint limits (where they are psi intervals) and collisions
 * (srs_evaluate.c). */
unsigned sm_srs_pose_flags(const sm_problem *prob, int i, double psi);
/* The guard on |q2|, |q4|, |q6| and rho / L: SINGULAR below it
 * (docs/seven-joint.md §6). */
#define SM_SRS_SINGULAR 1e-3

/* One pose of the path: all that does not depend on psi. */
typedef struct {
    sm_pose3 flange;
    sm_srs_form form; /* the joints as functions of psi */
    sm_vec3 wrist;
    /* E(psi) = S + elbow[0] sin psi + elbow[1] cos psi + elbow[2]; cos q2 is
     * its z over d_se, and cos q6 = R47[2][2] is cos_q6 likewise. */
    sm_vec3 elbow[3];
    double cos_q6[3];
    double amp_q2, amp_q6; /* the amplitudes of cos q2 and cos q6 in psi, grown by SM_BALL_SLACK */
    double c4;
    unsigned fixed; /* flags whatever psi: reach, q4 or rho / L singular, the base's and the hand's links */
    double fixed_depth; /* how deep those two links are in an obstacle */
    int first_interval, num_intervals; /* the psi within the joint limits (limits_by_intervals) */
} sm_srs_pose;

struct sm_srs_problem {
    sm_srs arm;
    sm_srs_config gc;
    sm_vec3 shoulder;
    double radius[4]; /* each link's, grown by the clearance */
    double reach;     /* the arm's length: turns angles into lengths in the violation */
    /* The joint limits are checked through each pose's psi intervals (all
     * of them inside (-pi, pi), where an angle within them needs no
     * unwrapping), else on the unwrapped angles. */
    int limits_by_intervals;
    /* Set when a plan found its unwrapped angles past a limit the
     * intervals passed (a joint through +-pi between checked poses): the
     * search then checks the unwrapped angles too, the intervals first. */
    int limits_unwrapped;
    double joint_min[7], joint_max[7], velocity_max[7], acceleration_max[7];
    sm_mat3 R_i, R_f; /* the orientation path's ends */
    sm_path3 path;
    /* The samples' poses, then the middles of the spans between them. */
    sm_srs_pose *pose;
    sm_interval *intervals;
    int num_intervals;
    int num_obstacles;
    sm_shape3 *obstacles;
    double *bound_radius;
    sm_vec3 *bound_center;
    int pose_capacity, interval_capacity, obstacle_capacity;
};

static inline const sm_srs_problem *sm_srs_of(const sm_problem *pb) { return pb->arm_state; }
/* The same, to write: the recheck's, which sets limits_unwrapped. */
static inline sm_srs_problem *sm_srs_state(sm_problem *pb) { return pb->arm_state; }

/* The seven-joint arm's part of sm_request_validate (srs_request.c): the
 * arm, path, joints, limits and obstacles; then the end poses on the path. */
sm_status sm_srs_request_validate(const sm_request *req, char *msg, size_t len);
sm_status sm_srs_poses_validate(const sm_request *req, char *msg, size_t len);
double sm_srs_sample_work(const sm_request *req);
void sm_srs_robot_defaults(sm_request *req);

/* Sets up the seven-joint part of a validated request; 0 when out of memory. */
int sm_srs_setup(sm_problem *prob, sm_srs_problem *srs, const sm_request *req);
void sm_srs_problem_free(sm_srs_problem *srs);

/* cos(SM_SRS_SINGULAR): |q2| or |q6| below the guard is cos q2 or cos q6 above it. */
#define SM_SRS_SINGULAR_COS 0.99999950000004167

static inline sm_vec3 sm_srs_elbow_at(const sm_srs_pose *ps, double s, double c)
{
    return sm_v3_add(sm_v3_add(sm_v3_scale(ps->elbow[0], s), sm_v3_scale(ps->elbow[1], c)), ps->elbow[2]);
}

/* psi in [-pi, pi] (remainder is a slow call, and psi mostly is already). */
static inline double sm_srs_wrapped(double psi)
{
    return psi >= -SM_PI && psi <= SM_PI ? psi : remainder(psi, SM_TWO_PI);
}

/* The problem's obstacles against a link (srs_obstacles.c): whether it hits
 * one, how deep it is in them, and whether the hull of its capsules from
 * and to, both grown, hits one. */
int sm_srs_link_hits(const sm_srs_problem *sp, const sm_capsule3 *c);
double sm_srs_link_depth(const sm_srs_problem *sp, const sm_capsule3 *c);
int sm_srs_sweep_hits(const sm_srs_problem *sp, sm_capsule3 from, sm_capsule3 to, double grown);

/* One candidate (srs_evaluate.c): the model's evaluate and violation
 * slots; whether psi at pose ps is within the joint limits' intervals,
 * and how far from them; whether span i's sweeps are tested (its middle
 * pose clear on its own); the joints' r-derivatives at r; a rotation's
 * unit quaternion (w, x, y, z). */
int sm_srs_evaluate(const sm_problem *pb, double a6, sm_sample *samples, int give_up_after, unsigned *flags,
                    int swept);
double sm_srs_violation(const sm_problem *pb, double a6);
double sm_srs_sample_violation(const sm_problem *pb, int i, double a6);
int sm_srs_psi_allowed(const sm_srs_problem *sp, const sm_srs_pose *ps, double psi);
double sm_srs_psi_excess(const sm_srs_problem *sp, const sm_srs_pose *ps, double psi);
int sm_srs_sweeps_run(const sm_problem *pb, int i);
void sm_srs_joint_derivs(const sm_problem *pb, const sm_theta_poly *poly, double r, const double q[7],
                         double q_d[7], double q_dd[7]);
void sm_srs_quaternion_of(const sm_mat3 *R, double q[4]);

/* The map's proofs (srs_balls.c), the model's slots. */
int sm_srs_sample_ball(const sm_problem *pb, int i, double a6, double rho);
int sm_srs_span_ball(const sm_problem *pb, int i, double a6, double rho);
double sm_srs_sample_radius(const sm_problem *pb, int i, double a6, double rho_max);
double sm_srs_span_radius(const sm_problem *pb, int i, double a6, double rho_max);
double sm_srs_sample_blocked(const sm_problem *pb, int i, double a6);
int sm_srs_map_applies(const sm_problem *pb);

/* The shortest duration (srs_duration.c), the model's slot. */
int sm_srs_shortest_duration(const sm_problem *pb, double a6, double *duration, double *lower, int *joint,
                             unsigned *limit);

/* The seven-joint arm's repairs (srs_repair.c), its model's repair slot. */
int sm_srs_repair(sm_planner *planner, const sm_request *req, sm_result *res, long *evaluations, char *why,
                  size_t len);

#endif /* SM_SRS_MODEL_H */
