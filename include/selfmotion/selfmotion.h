/*
 * selfmotion: path following for a redundant arm by polynomial self-motion.
 *
 * The redundancy (a planar 3R arm's end-effector orientation θg = q1 + q2 +
 * q3, or a seven-joint SRS arm's arm angle ψ) is a sixth-degree polynomial
 * of normalised time r with one free coefficient a6; a solver picks a6 to
 * minimise its arc length while every sample is reachable, collision free
 * and within the joint limits.  Units are the caller's (the shared planar
 * cases use cm, the seven-joint arms metres); angles are radians.
 *
 * The core knows nothing of JSON or LCM: callers fill an sm_request, hand it
 * to an sm_planner and read an sm_result.
 */
#ifndef SM_H
#define SM_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Input limits, the same for every front end. */
#define SM_MAX_CONTROL_POINTS 16
#define SM_MAX_WAYPOINTS 256
#define SM_MAX_SAMPLES 20000
#define SM_MAX_OBSTACLES 256
#define SM_MAX_VERTICES 64
#define SM_MAX_GA_EVALUATIONS 1000000 /* population x generations */
#define SM_MESSAGE_LEN 1024
#define SM_MAX_DEADLINE_MS 86400000 /* a day */
#define SM_MAX_JOINTS 7

/* Result codes, NLopt style: negative values are errors.  The absolute value
 * is the exit code of selfmotion-plan. */
typedef enum {
    SM_OK = 0,
    SM_INFEASIBLE = 1,
    /* The deadline came before the search ended and the best candidate it
     * had is infeasible: described as an infeasible result is. */
    SM_TIMEOUT = 4,
    SM_INVALID = -2,
    SM_INTERNAL = -3
} sm_status;

const char *sm_status_name(sm_status status);

/* Per-sample flags; a result's flags are their OR over all samples.  With
 * swept checks a sample's flags also cover the motion from it to the next
 * sample: UNREACHABLE, SINGULAR and JOINT_LIMIT there as well, and
 * SWEPT_COLLISION, which only that motion can have. */
enum {
    SM_FLAG_UNREACHABLE = 1,      /* |c2| > 1: s2 imaginary, position error */
    SM_FLAG_COLLISION = 2,        /* a link capsule overlaps an obstacle */
    SM_FLAG_JOINT_LIMIT = 4,      /* an unwrapped joint angle is out of limits */
    SM_FLAG_SINGULAR = 8,         /* |s2| below tolerance: elbow stretched/folded */
    SM_FLAG_SWEPT_COLLISION = 16, /* a link hits an obstacle between two samples */
    SM_FLAG_VELOCITY_LIMIT = 32,  /* |qd| above the joint's velocity limit */
    SM_FLAG_ACCEL_LIMIT = 64      /* |qdd| above the joint's acceleration limit */
};

/* Which checks a plan went through (sm_result.checks). */
enum {
    SM_CHECK_SAMPLES = 1,      /* reach, singularity and collision at the samples */
    SM_CHECK_JOINT_LIMITS = 2, /* joint limits at the samples */
    SM_CHECK_SWEPT = 4,        /* all of the above between the samples too */
    SM_CHECK_VELOCITY = 8,     /* velocity limits at the samples */
    SM_CHECK_ACCELERATION = 16, /* acceleration limits at the samples */
    SM_CHECK_SWEPT_RATES = 32  /* the velocity and acceleration limits between samples too */
};

/* Writes the names of the set checks ("samples|swept") into buf. */
void sm_check_names(unsigned checks, char *buf, size_t len);

/* Writes the names of the set flags ("UNREACHABLE|COLLISION") into buf. */
void sm_flag_names(unsigned flags, char *buf, size_t len);

typedef struct {
    double x, y;
} sm_vec2;

typedef struct {
    double x, y, z;
} sm_vec3;

typedef enum { SM_OBSTACLE_CIRCLE = 1, SM_OBSTACLE_POLYGON = 2 } sm_obstacle_kind;

typedef struct {
    sm_obstacle_kind kind;
    sm_vec2 center;  /* circle */
    double radius;   /* circle */
    int num_vertices; /* polygon: convex, either orientation */
    sm_vec2 vertices[SM_MAX_VERTICES];
} sm_obstacle;

/* An obstacle of a seven-joint arm's request, in 3-D. */
typedef enum { SM_OBSTACLE3_SPHERE = 1, SM_OBSTACLE3_BOX = 2, SM_OBSTACLE3_HULL = 3 } sm_obstacle3_kind;

typedef struct {
    sm_obstacle3_kind kind;
    sm_vec3 center;       /* sphere, box */
    double radius;        /* sphere */
    sm_vec3 half_extents; /* box: along its own axes */
    /* box: its axes' roll, pitch and yaw (R = Rz(yaw) Ry(pitch) Rx(roll), as
     * URDF's rpy); zero: aligned with the base frame */
    sm_vec3 rpy;
    int num_vertices; /* hull: the convex hull of 4 to SM_MAX_VERTICES points */
    sm_vec3 vertices[SM_MAX_VERTICES];
} sm_obstacle3;

/* Which arm a request is for. */
typedef enum {
    SM_ROBOT_PLANAR3R = 0, /* the paper's planar 3R arm (links, control_points, ...) */
    SM_ROBOT_IIWA14 = 1,   /* KUKA LBR iiwa 14 R820: docs/seven-joint.md §2 */
    SM_ROBOT_IIWA7 = 2,    /* KUKA LBR iiwa 7 R800 */
    SM_ROBOT_SRS = 3       /* a seven-joint SRS arm of the request's own lengths */
} sm_robot;

const char *sm_robot_name(sm_robot robot); /* "planar3r", "iiwa14", "iiwa7", "srs" */
int sm_robot_joints(sm_robot robot);       /* 3 or 7; 0 for an unknown robot */

/* The seven-joint SRS arm's part of a request (robot other than
 * SM_ROBOT_PLANAR3R).  The planar fields it stands for (links, link_radius,
 * control_points and waypoints, q_initial, q_final, the limits and the
 * obstacles) are then not read; every other field keeps its meaning, with
 * the arm angle ψ in θg's place. */
typedef struct {
    double d_bs, d_se, d_ew, d_wf; /* base-shoulder, shoulder-elbow, elbow-wrist, wrist-flange */
    /* The skeleton capsules' radii (each grown by clearance): base-shoulder,
     * upper arm, forearm, wrist-flange. */
    double link_radius[4];
    int num_points; /* the path's control points (Bézier) or waypoints (spline), by path_kind */
    sm_vec3 points[SM_MAX_WAYPOINTS];
    double q_initial[7], q_final[7]; /* the same global configuration (signs of q2, q4, q6) */
    double joint_min[7], joint_max[7]; /* with has_joint_limits (the iiwa's are on by default) */
    double velocity_max[7], acceleration_max[7];
    int num_obstacles;
    const sm_obstacle3 *obstacles; /* caller-owned */
} sm_srs_request;

/* The values match path_request_t.SOLVER_*. */
typedef enum { SM_SOLVER_GA = 0, SM_SOLVER_GA_NLOPT = 1, SM_SOLVER_EXACT = 2, SM_SOLVER_FIXED = 3 } sm_solver;

const char *sm_solver_name(sm_solver solver); /* "ga", "ga+nlopt", "exact", "fixed" */
int sm_solver_from_name(const char *name, sm_solver *out); /* 0 if unknown */

#define SM_MAX_INTERVALS 64
#define SM_DEFAULT_SCAN_RESOLUTION 0.05

typedef struct {
    double lo, hi;
} sm_interval;

typedef struct {
    int population;
    int generations;
    double selection_rate;
    double mutation_rate;
    double a6_min, a6_max;
    uint64_t seed;
} sm_ga_params;

/* The path's form.  The values match path_request_t.PATH_*. */
typedef enum {
    SM_PATH_BEZIER = 0, /* control_points: a Bézier curve of degree n - 1 */
    /* waypoints: the C² cubic spline through them, knots at the normalised
     * cumulative chord lengths, natural ends (docs/method.md §3) */
    SM_PATH_SPLINE = 1
} sm_path_kind;

/* How the path parameter r runs in time (docs/method.md §8).  The values match
 * path_request_t.TIMING_*. */
typedef enum {
    /* r = s(t/T), s(τ) = 10τ³ − 15τ⁴ + 6τ⁵: the joints start and stop at
     * rest (q̇ = q̈ = 0 at both ends), as a controller needs. */
    SM_TIMING_REST_TO_REST = 0,
    SM_TIMING_LINEAR = 1 /* r = t/T, the paper's: full speed at t = 0 */
} sm_timing;

const char *sm_timing_name(sm_timing timing); /* "rest_to_rest", "linear" */
int sm_timing_from_name(const char *name, sm_timing *out); /* 0 if unknown */

typedef struct {
    /* The arm: SM_ROBOT_PLANAR3R (sm_request_init's) reads the fields
     * below; the seven-joint arms read srs instead, filled in by
     * sm_request_set_robot. */
    sm_robot robot;
    sm_srs_request srs;
    double link_length[3];
    double link_radius; /* capsule radius of every link */
    double clearance;   /* extra distance kept from obstacles */
    int has_joint_limits;
    double joint_min[3], joint_max[3]; /* on the unwrapped angles */
    int has_velocity_limits, has_acceleration_limits;
    double velocity_max[3];     /* |qd| per joint, rad/s */
    double acceleration_max[3]; /* |qdd| per joint, rad/s^2 */
    /* Non-zero (the default): the motion between samples is checked too,
     * for reach, collision and joint limits.  Zero checks the samples only,
     * which is faster and can miss a thin obstacle between two of them. */
    int swept_checks;
    sm_path_kind path_kind;
    int num_control_points;            /* 2..SM_MAX_CONTROL_POINTS (Bézier) */
    sm_vec2 control_points[SM_MAX_CONTROL_POINTS];
    int num_waypoints;                 /* 2..SM_MAX_WAYPOINTS (spline) */
    sm_vec2 waypoints[SM_MAX_WAYPOINTS];
    double q_initial[3], q_final[3];
    double pose_tolerance; /* how far FK(q_initial) may lie from the path's start */
    int num_samples;       /* 2..SM_MAX_SAMPLES */
    double duration;       /* T, seconds */
    sm_timing timing;      /* how r runs over [0, T] */
    /* Non-zero: duration is the shortest under the velocity and
     * acceleration limits (at least one must be set), proven for the whole
     * motion; the request's duration is ignored. */
    int auto_duration;
    int num_obstacles;
    const sm_obstacle *obstacles; /* caller-owned */
    sm_solver solver;
    double a6; /* SM_SOLVER_FIXED: the a6 evaluated, without a search */
    sm_ga_params ga;
    /* Grid step in a6 of the exact solver's outward search and of the
     * feasible band: feasible intervals narrower than it may be missed. */
    double scan_resolution;
    int feasible_intervals; /* non-zero: also compute the feasible band */
    /* Non-zero: when the plan for q_initial and q_final is infeasible, look
     * for a repair (sm_repair_kind) and report what it changes. */
    int repair;
    /* 0 (the default): none.  Else the search stops this many milliseconds
     * after sm_planner_solve starts (or at the planner's time limit, if
     * sooner) and the result is the best plan it had (deadline_reached). */
    int deadline_ms;
} sm_request;

/* Fills every field with its default (the paper's GA, 201 samples, 1 s). */
void sm_request_init(sm_request *req);
/* Sets the arm and its defaults: for the iiwa its lengths and joint limits
 * (on), the default link radii of docs/seven-joint.md §6, and a pose_tolerance of 1 mm. */
void sm_request_set_robot(sm_request *req, sm_robot robot);
/* The path's first and last points (B0 and Bn, or the first and last waypoint). */
sm_vec2 sm_path_start(const sm_request *req);
sm_vec2 sm_path_end(const sm_request *req);

/* Checks a request; on failure writes a message that starts with the field's
 * name ("q_initial: ...") and returns SM_INVALID. */
sm_status sm_request_validate(const sm_request *req, char *msg, size_t len);
/* The obstacle part of that check, for a set received on its own. */
sm_status sm_obstacles_validate(const sm_obstacle *obstacles, int count, char *msg, size_t len);
/* The same for a seven-joint arm's obstacles. */
sm_status sm_obstacles3_validate(const sm_obstacle3 *obstacles, int count, char *msg, size_t len);

typedef struct {
    double t, r; /* r = t / T (linear) or s(t / T) (rest to rest) */
    double x, y, z;  /* the path point P(r); z 0 for the planar arm */
    /* A seven-joint arm's flange orientation, the unit quaternion (w, x, y,
     * z) of R(r); (1, 0, 0, 0) for the planar arm. */
    double orientation[4];
    double theta_g; /* the redundancy: θg, or a seven-joint arm's ψ */
    /* The result's num_joints of each, in time; NaN where undefined. */
    double q[SM_MAX_JOINTS], qd[SM_MAX_JOINTS], qdd[SM_MAX_JOINTS];
    double position_error;      /* |P - FK(q)|: rounding only, unless UNREACHABLE */
    unsigned flags;
} sm_sample;

typedef enum {
    SM_GOAL_REACHED = 0,
    SM_GOAL_WRAPPED = 1, /* same pose as q_final, some joint 2πk away */
    SM_GOAL_OTHER_BRANCH = 2 /* the other elbow: q_final is not reached */
} sm_goal_match;

/* What a repair changed (sm_result.repair). */
typedef enum {
    SM_REPAIR_NONE = 0,        /* the plan is for the request as given */
    SM_REPAIR_LABELS = 1,      /* other 2π labels of the same start and goal poses */
    SM_REPAIR_SELF_MOTION = 2, /* θg moves at B0 first and/or at Bn last: pre/post samples */
    /* Proposed, not applied: the path is feasible on the other elbow branch,
     * but getting there passes through a singular pose, which is flagged. */
    SM_REPAIR_OTHER_BRANCH = 3
} sm_repair_kind;

const char *sm_repair_name(sm_repair_kind kind); /* "none", "labels", ... */

typedef struct {
    sm_status status;
    char message[SM_MESSAGE_LEN];
    unsigned flags;
    unsigned checks; /* SM_CHECK_*: what the flags were computed from */
    int violations;  /* number of flagged samples */
    double a6, objective;
    sm_robot robot;
    int num_joints; /* 3, or 7 for the seven-joint arms */
    double theta_g_initial, theta_g_final; /* the redundancy's: θg, or ψ */
    double q_initial[SM_MAX_JOINTS], q_final[SM_MAX_JOINTS]; /* first and last sample of the plan */
    sm_goal_match goal;
    sm_solver solver;
    long evaluations;
    double solve_seconds;
    double duration; /* T of the samples: the request's, or the shortest */
    sm_timing timing;
    /* With auto_duration: the joint (0..2) and limit (SM_FLAG_VELOCITY_LIMIT
     * or SM_FLAG_ACCEL_LIMIT) that bind at that T; else -1 and 0. */
    int duration_joint;
    unsigned duration_limit;
    int num_samples;
    sm_sample *samples; /* owned by the result: sm_result_free */
    /* The feasible band, when the request asked for it. */
    int num_intervals, intervals_truncated;
    double interval_resolution;
    sm_interval intervals[SM_MAX_INTERVALS];
    /* With sm_request.repair.  repaired: the plan is ok and differs from
     * the request as message says; q_initial and q_final above are then the
     * repaired ones.  The self-motion at B0 before the path runs over t in
     * [-T_pre, 0] (pre_samples), the one at Bn after it over [T, T + T_post]
     * (post_samples); their flags count in flags and violations. */
    int repaired;
    sm_repair_kind repair;
    int num_pre_samples, num_post_samples;
    sm_sample *pre_samples, *post_samples; /* owned by the result */
    /* The deadline stopped the search (or the feasible band, or a repair)
     * before it ended: the plan is the best found by then, SM_OK if it is
     * feasible, else SM_TIMEOUT.  The samples are evaluated in full either
     * way, so every flag is as true as in any other plan. */
    int deadline_reached;
} sm_result;

void sm_result_free(sm_result *res);

/* A planner holds the per-request working memory; reuse one per thread. */
typedef struct sm_planner sm_planner;

sm_planner *sm_planner_create(void);
void sm_planner_destroy(sm_planner *planner);

/* How a search is going, reported after every GA generation. */
typedef struct {
    int generation, generations;
    double best_objective;
    int best_violations; /* 0: the best so far is feasible */
    long evaluations;
} sm_progress;

typedef void (*sm_progress_fn)(void *ctx, const sm_progress *progress);

/* Calls fn (from the solving thread) during later solves; NULL stops it. */
void sm_planner_set_progress(sm_planner *planner, sm_progress_fn fn, void *ctx);

/* Bounds every later solve to seconds (0, the default: no bound), counted
 * from the start of sm_planner_solve; a request's deadline_ms applies if
 * shorter.  A daemon's cap on any one plan. */
void sm_planner_set_time_limit(sm_planner *planner, double seconds);

/* Ends the running solve, and every later one, at its next check, as a
 * deadline would; the one call that is safe from any thread.  For a
 * daemon whose time to stop has come. */
void sm_planner_stop(sm_planner *planner);
/* Whether the last solve was cut short by sm_planner_stop, and whether by
 * either (a stop, the time limit or the request's deadline). */
int sm_planner_was_stopped(const sm_planner *planner);
int sm_planner_deadline_reached(const sm_planner *planner);

/* Validates, solves and fills res (which must be freed even on error).
 * Returns res->status. */
sm_status sm_planner_solve(sm_planner *planner, const sm_request *req, sm_result *res);

/* Evaluates a given a6 without optimising; the result is what solve would
 * report had its solver picked a6 (repair aside: it is not tried here). */
sm_status sm_planner_evaluate(sm_planner *planner, const sm_request *req, double a6,
                              sm_result *res);

/* CLOCK_MONOTONIC in seconds: the clock of solve_seconds, for the front
 * ends' and tools' own timing. */
double sm_seconds_now(void);

/* ---- kinematics, for callers that draw or check a plan ---- */

typedef struct {
    double l1, l2, l3;
} sm_arm;

/* Forward kinematics: end-effector point and orientation θg. */
sm_vec2 sm_fk(const sm_arm *arm, const double q[3], double *theta_g);
/* Joint positions: base, elbow, wrist, end effector. */
void sm_fk_points(const sm_arm *arm, const double q[3], sm_vec2 pts[4]);

/* The elbow branch of a configuration, the sign of sin q2: +1 (also at
 * q2 = 0 or pi) or -1.  A plan keeps its start's branch. */
int sm_elbow_branch(const double q[3]);
/* Closed-form IK for point p and orientation theta_g on elbow branch sigma
 * (+1 or -1).  Angles in (-pi, pi].  Returns c2 before clamping: |c2| > 1
 * means unreachable, and q is then the clamped (stretched or folded) pose. */
double sm_ik(const sm_arm *arm, sm_vec2 p, double theta_g, int sigma, double q[3]);

#ifdef __cplusplus
}
#endif

#endif /* SM_H */
