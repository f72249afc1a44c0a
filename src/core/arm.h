/* The arm interface (arm.c): the problem every arm shares, the table of
 * operations an arm implements, and the entry points through which the
 * planner, the solvers and the map ask the request's arm. */
#ifndef SM_ARM_H
#define SM_ARM_H

#include <selfmotion/selfmotion.h>

#include "deadline.h"

typedef struct sm_map sm_map;

typedef struct sm_arm_model sm_arm_model;

/* Everything about a request that does not depend on a6, computed once:
 * what every arm shares.  model says which arm it is; its own part of the
 * problem (the path sampled, the obstacles, its link lengths and limit
 * values) is arm_state, opaque outside the arm's folder. */
typedef struct {
    const sm_arm_model *model;
    void *arm_state;
    double theta_i, theta_f; /* the redundancy's ends: θg's, or the arm angle's */
    double q_initial[SM_MAX_JOINTS]; /* the start, whose angle labels the first sample keeps */
    double duration;
    sm_timing timing;
    /* The rate limits between samples are proven already (by the shortest
     * duration's own search), so the swept checks leave them out. */
    int rates_proven;
    /* Which limits are checked (their values are the arm's). */
    int has_joint_limits, has_velocity_limits, has_acceleration_limits;
    int swept; /* check the motion between samples too */
    int num_samples;
    double *tau, *r; /* sample i at t = tau[i] T, r = s(tau[i]) */
    /* Where the last feasibility probe found a flagged sample (the
     * planner's, so writable through a const problem, and so a problem is
     * one thread's at a time, as its planner is): the next probe starts
     * there, where a neighbouring a6 most likely fails too. */
    int *probe_start;
    /* The planner's deadline (writable like probe_start). */
    sm_deadline *deadline;
    /* What is proven about a6 so far (map.c; the planner's, writable like
     * probe_start); NULL when the map does not apply. */
    sm_map *map;
} sm_problem;

/* What is particular to an arm, behind one interface, as LCM's providers
 * are: a const table of operations with designated initialisers, its
 * per-request state opaque to the rest.  The planner, the solvers (ga.c's
 * cost, refine.c, exact.c, the band), the map, the deadline and the final
 * plan read an arm only through it, the problem's samples (tau, r) and its
 * redundancy's ends (theta_i, theta_f: θg's, or the arm angle's). */
struct sm_arm_model {
    const char *name;       /* the arm's family: "planar", "srs" */
    const char *redundancy; /* "theta_g" or "psi", as the JSON names it */
    int joints;
    /* The arm's part of sm_request_validate: its fields (before the
     * shared ones), and last the end poses on the path.  Each message
     * starts with the field's name as the JSON spells it. */
    sm_status (*validate)(const sm_request *req, char *msg, size_t len);
    sm_status (*validate_poses)(const sm_request *req, char *msg, size_t len);
    /* What one sample of the request costs, in the work bound's units
     * (request.c: some 40 ns each). */
    double (*sample_work)(const sm_request *req);
    /* What sm_request_set_robot sets for the arm's robot req->robot (its
     * dimensions, link radii, joint limits); NULL: sm_request_init's. */
    void (*robot_defaults)(sm_request *req);
    /* The arm's state across requests (one per planner), and its part of
     * the problem for one request: 0 when out of memory. */
    void *(*create)(void);
    void (*destroy)(void *state);
    int (*setup)(sm_problem *prob, void *state, const sm_request *req);
    /* sm_trajectory_evaluate for this arm, with the motion between the
     * samples checked when swept is non-zero. */
    int (*evaluate)(const sm_problem *prob, double a6, sm_sample *samples, int give_up_after, unsigned *flags,
                    int swept);
    double (*violation)(const sm_problem *prob, double a6); /* sm_trajectory_violation */
    double (*sample_violation)(const sm_problem *prob, int i, double a6); /* sm_sample_violation */
    /* The map's proofs (sm_sample_ball and the rest, below) and whether
     * they hold for the problem at all (what its limits allow). */
    int (*sample_ball)(const sm_problem *prob, int i, double a6, double rho);
    int (*span_ball)(const sm_problem *prob, int i, double a6, double rho);
    double (*sample_radius)(const sm_problem *prob, int i, double a6, double rho_max);
    double (*span_radius)(const sm_problem *prob, int i, double a6, double rho_max);
    double (*sample_blocked)(const sm_problem *prob, int i, double a6);
    int (*map_applies)(const sm_problem *prob);
    /* With auto_duration: the shortest duration under the rate limits at
     * a6, the largest need found (lower), and the joint and limit that set
     * it.  Returns 1 when it is proven for the whole motion; where the arm
     * proves rates (proves_rates), 0 is a proof that failed, else the
     * duration is the arm's own estimate. */
    int (*shortest_duration)(const sm_problem *prob, double a6, double *duration, double *lower, int *joint,
                             unsigned *limit);
    /* How the plan's last joints q_end meet the request's goal (turns: the
     * 2 pi turns of each joint from it), and what to say when they miss
     * it (SM_GOAL_OTHER_BRANCH). */
    sm_goal_match (*goal)(const sm_problem *prob, const sm_request *req, const double *q_end, int *turns);
    void (*goal_missed)(const sm_result *res, char *buf, size_t len);
    /* After a search's plan res at a6: 1 when the search tested less than
     * the plan flags, the problem now set to test it too, so that the
     * search runs again (without the map).  NULL: never. */
    int (*recheck)(sm_problem *prob, double a6, const sm_result *res);
    /* The arm's repairs, for the request (repair off) whose plain plan res
     * is infeasible: 1 when res is the answer (repaired, an internal error,
     * or the deadline came first), else 0 with the reasons appended to why,
     * each ending in "; "; evaluations counts on from res's. */
    int (*repair)(sm_planner *planner, const sm_request *req, sm_result *res, long *evaluations, char *why,
                  size_t len);
    /* The flange pose of joints q (its position, and its orientation as a
     * unit quaternion w, x, y, z: (1, 0, 0, 0) for an arm in the plane)
     * and the redundancy's value there: what a plan's samples say of their
     * joints, which the conformance test holds every arm to. */
    void (*forward)(const sm_problem *prob, const double *q, double position[3], double orientation[4],
                    double *redundancy);
    /* What marks a pose singular, for messages: the measure (such as
     * "|s2|") and the guard it is flagged SINGULAR below. */
    const char *singular_measure;
    double singular_guard;
    int proves_rates;  /* the rates between samples are proven, not estimated */
    int samples_first; /* a candidate's samples are checked before its spans, even without the map */
};

/* The arm models a planner can hold at once, and the one of a robot (NULL
 * for a robot there is none for). */
#define SM_ARM_MODELS 2
const sm_arm_model *sm_arm_model_of(sm_robot robot);

/* Balls of a6, the map's proofs.  The redundancy is b(r) + a6 w(r), w(r)
 * = r^3 (r - 1)^3 (sm_a6_weight): within rho of a6 it moves at r by
 * |w(r)| rho at most.  A ball proof says
 * that a check holds for every a6 of [a6 - rho, a6 + rho]; rho = 0 is the
 * per-candidate test of that check at a6 itself. */

/* Relative slack on the bounds a ball proof derives, and the absolute
 * margin (times the arm's reach) by which its capsules grow: above the
 * rounding of the arms' own tests, so that a proven ball never contains an a6
 * whose own per-candidate test flags the check. */
#define SM_BALL_SLACK (1.0 + 1e-9)
#define SM_BALL_MARGIN 1e-10

/* Sample i (reach, singularity, collisions) over the ball. */
int sm_sample_ball(const sm_problem *prob, int i, double a6, double rho);
/* The largest proven ball of sample i about a6, at most rho_max, from what
 * its clearances allow, halving; 0 when none (as sm_span_radius). */
double sm_sample_radius(const sm_problem *prob, int i, double a6, double rho_max);
/* A radius within which sample i is flagged for every a6 (0: none proven;
 * INFINITY at the ends, where the redundancy does not depend on a6). */
double sm_sample_blocked(const sm_problem *prob, int i, double a6);
/* The motion from sample i to i + 1, both ends included, over the ball. */
int sm_span_ball(const sm_problem *prob, int i, double a6, double rho);
/* The largest proven ball of that motion about a6, at most rho_max, from
 * what the ends' clearances allow, halving; 0 below SM_BOUNDARY_TOL. */
double sm_span_radius(const sm_problem *prob, int i, double a6, double rho_max);

/* The arc length of the redundancy's polynomial for a6: the objective. */
double sm_objective(const sm_problem *prob, double a6);

/* The multiple of 2 pi that carries angle nearest to target. */
double sm_nearest_turn(double target, double angle);

/* sm_trajectory_evaluate at the samples alone, the motion between them
 * not checked. */
int sm_samples_evaluate(const sm_problem *prob, double a6, sm_sample *samples, int give_up_after,
                        unsigned *flags);

/* A continuous measure of how far a6 is from feasible: the largest, over
 * the samples, of how far the wrist is out of reach, how deep a link is in an
 * obstacle, and how far (times the arm's reach) an angle is past its limit.
 * Zero exactly where no sample is flagged (SINGULAR aside). */
double sm_trajectory_violation(const sm_problem *prob, double a6);
/* Its terms for sample i alone (reach and collisions: the map's, which
 * runs without limits). */
double sm_sample_violation(const sm_problem *prob, int i, double a6);

/* Evaluates a6 at every sample, and with prob->swept the motion between
 * them too, and returns the number of flagged samples.  With samples
 * non-NULL it also fills them (angles unwrapped, rates in time); without,
 * it computes only what the flags need, and stops once more than
 * give_up_after samples are flagged. */
int sm_trajectory_evaluate(const sm_problem *prob, double a6, sm_sample *samples,
                           int give_up_after, unsigned *flags);

#endif /* SM_ARM_H */
