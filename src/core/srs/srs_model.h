/* The seven-joint arm behind the arm interface: its part of the problem,
 * the poses of the path and their arm-angle intervals (srs_model.c,
 * srs_request.c, srs_repair.c). */
#ifndef SM_SRS_MODEL_H
#define SM_SRS_MODEL_H

#include <selfmotion/selfmotion.h>

#include "arm.h"
#include "collision3.h"
#include "core.h"
#include "path.h"
#include "srs.h"

/* The seven-joint arm's model (its table: srs_model.c). */
extern const sm_arm_model SM_SRS_MODEL;

typedef struct sm_srs_problem sm_srs_problem;

/* The same for a seven-joint arm, which keeps its global configuration
 * (srs_model.c). */
sm_goal_match sm_srs_goal_of(const double q_end[7], const double q_final[7], int turns[7]);

/* The flags of sample i's pose held at arm angle psi: reach, the singular
 * set, the joint limits (where they are psi intervals) and collisions
 * (srs_model.c). */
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

static inline sm_srs_problem *sm_srs_of(const sm_problem *pb) { return pb->arm_state; }

/* The seven-joint arm's part of sm_request_validate (srs_request.c): the
 * arm, path, joints, limits and obstacles; then the end poses on the path. */
sm_status sm_srs_request_validate(const sm_request *req, char *msg, size_t len);
sm_status sm_srs_poses_validate(const sm_request *req, char *msg, size_t len);
double sm_srs_sample_work(const sm_request *req);
void sm_srs_robot_defaults(sm_request *req);

/* Sets up the seven-joint part of a validated request; 0 when out of memory. */
int sm_srs_setup(sm_problem *prob, sm_srs_problem *srs, const sm_request *req);
void sm_srs_problem_free(sm_srs_problem *srs);

/* The seven-joint arm's repairs (srs_repair.c), its model's repair slot. */
int sm_srs_repair(sm_planner *planner, const sm_request *req, sm_result *res, long *evaluations, char *why,
                  size_t len);

#endif /* SM_SRS_MODEL_H */
