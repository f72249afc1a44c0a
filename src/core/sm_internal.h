/* Declarations shared between the core's source files; not public API. */
#ifndef SM_INTERNAL_H
#define SM_INTERNAL_H

#include <math.h>
#include <stdatomic.h>

#include <selfmotion/selfmotion.h>

#include "deadline.h"

/* ---- bezier.c, theta.c ---- */

/* Bézier curve of degree n = count - 1 at r: position and first two
 * derivatives with respect to r (any of d1, d2 may be NULL). */
void sm_bezier_eval(const sm_vec2 *control, int count, double r, sm_vec2 *p, sm_vec2 *d1,
                    sm_vec2 *d2);

/* θg(r) = a6 r^6 + a5 r^5 + a4 r^4 + a3 r^3 + a0 */
typedef struct {
    double a0, a3, a4, a5, a6;
} sm_theta_poly;

sm_theta_poly sm_theta_g_coeffs(double a6, double theta_i, double theta_f);
/* Value and derivatives with respect to r (d1, d2 may be NULL). */
double sm_theta_g_eval(const sm_theta_poly *p, double r, double *d1, double *d2);
/* Arc length ∫0..1 sqrt(1 + θg'(r)^2) dr, by Gauss–Legendre quadrature. */
double sm_theta_g_arc_length(const sm_theta_poly *p);
/* The arc length and its first two derivatives with respect to a6. */
void sm_theta_g_arc_length_derivs(const sm_theta_poly *p, double *f, double *df, double *d2f);
/* The a6 in [lo, hi] of least arc length (the objective is convex in a6). */
double sm_theta_g_best_a6(double theta_i, double theta_f, double lo, double hi);
/* w(r) = r^3 (r - 1)^3, the weight of a6 in θg (and in the arm angle ψ):
 * θg(r) = b(r) + a6 w(r), so a6 moving by δ moves θg at r by |w(r)| δ. */
double sm_a6_weight(double r);

/* ---- srs.c: the seven-joint SRS arm (docs/seven-joint.md) ---- */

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

/* ---- collision3.c: the seven-joint arm's links against obstacles ---- */

/* A link's skeleton: the segment a-b, inflated by radius (its own plus the
 * clearance). */
typedef struct {
    sm_vec3 a, b;
    double radius;
} sm_capsule3;

typedef enum { SM_SHAPE3_SPHERE, SM_SHAPE3_BOX, SM_SHAPE3_HULL } sm_shape3_kind;

/* A sphere (center, radius), a box (center, half extents along R's
 * columns) or the convex hull of vertices (not owned). */
typedef struct {
    sm_shape3_kind kind;
    sm_vec3 center, half;
    double radius;
    sm_mat3 R;
    const sm_vec3 *vertices;
    int num_vertices;
} sm_shape3;

/* Whether the link meets the obstacle (touching counts), and how deep it
 * is in it (0 when it is not): both by libccd's MPR. */
int sm_capsule3_hits(const sm_capsule3 *link, const sm_shape3 *obstacle);
double sm_capsule3_penetration(const sm_capsule3 *link, const sm_shape3 *obstacle);

/* The sweep of a link over a stretch of motion: the convex hull of its
 * capsules at the two ends (their radii the same), by MPR. */
int sm_sweep3_hits(const sm_capsule3 *from, const sm_capsule3 *to, const sm_shape3 *obstacle);
/* For a sphere: how far it is from the link (or the sweep), less the
 * radii; negative when they overlap. */
double sm_capsule3_sphere_gap(const sm_capsule3 *link, const sm_shape3 *sphere);
double sm_sweep3_sphere_gap(const sm_capsule3 *from, const sm_capsule3 *to, const sm_shape3 *sphere);
/* The shape of a request's obstacle; a hull's vertices stay the request's. */
void sm_shape3_of(const sm_obstacle3 *o, sm_shape3 *out);
/* A sphere about the shape: its center and radius. */
double sm_shape3_bound(const sm_shape3 *o, sm_vec3 *center);

/* ---- the planner's deadline (planner.c; the deadline itself: deadline.h) ---- */

/* A repair's own planner keeps its caller's deadline (share), and gives
 * back whether it passed (return). */
void sm_planner_share_deadline(sm_planner *to, const sm_planner *from);
void sm_planner_return_deadline(sm_planner *to, sm_planner *from);
int sm_planner_deadline_passed(sm_planner *planner);
/* Around one sm_planner_solve: the deadline set from the time limit and
 * the request; then, if it passed, deadline_reached, and an infeasible
 * result becomes SM_TIMEOUT.  Returns res->status. */
void sm_planner_start_deadline(sm_planner *planner, const sm_request *req);
sm_status sm_planner_end_deadline(sm_planner *planner, sm_result *res);

/* ---- rng.c ---- */

/* The seeded generator behind the GA: xoshiro256** seeded by splitmix64. */
typedef struct {
    uint64_t s[4];
} sm_rng;

void sm_rng_seed(sm_rng *rng, uint64_t seed);
uint64_t sm_rng_next(sm_rng *rng);
double sm_rng_uniform(sm_rng *rng); /* [0, 1) with 53 random bits */

/* Validation's bounds (request.c, srs_request.c): magnitudes past these
 * overflow somewhere (squared lengths, sums of angles) long before they
 * mean anything for an arm. */
#define SM_MAX_LENGTH 1e6
#define SM_MAX_ANGLE 1e3
#define SM_MIN_DURATION 1e-6 /* s: the shortest a request may ask for */
static inline int sm_within(double v, double limit) { return fabs(v) <= limit; } /* false for NaN */

#define SM_PI 3.14159265358979323846
#define SM_TWO_PI (2.0 * SM_PI)

/* |s2| below this marks a sample SINGULAR: the 2R Jacobian's determinant is
 * l1 l2 s2, so joint rates grow as 1/s2 there. */
#define SM_SINGULAR_S2 1e-6

/* Rounding slack on derived bounds: they must not come out a hair small. */
#define SM_BOUND_SLACK (1.0 + 1e-9)

/* ---- timing.c ---- */

/* s(τ) and its first three derivatives. */
void sm_time_scaling(sm_timing timing, double tau, double s[4]);
/* Bounds on |s′|, |s″|, |s‴|, |s⁗| over [tau_a, tau_b]. */
void sm_time_scaling_bounds(sm_timing timing, double tau_a, double tau_b, double sup[4]);
/* q̇ and q̈ from the r-derivatives q_d, q_dd, where s = sm_time_scaling(τ). */
void sm_rates_in_time(const double s[4], double duration, int joints, const double *q_d, const double *q_dd,
                      double *qd, double *qdd);

/* One end of a stretch of motion: its τ and the joints' r-derivatives. */
typedef struct {
    double tau;
    double q_d[3], q_dd[3];
} sm_rate_end;

/* Bounds over [a.tau, b.tau] on |q̇| and |q̈| times T and T² (so for a
 * duration of 1), given sup_q[k][j], bounds on the (k+1)-th r-derivative
 * of q_j across the stretch (sup_q[3]: INFINITY where unknown). */
void sm_span_rate_bounds(sm_timing timing, const sm_rate_end *a, const sm_rate_end *b, const double sup_q[4][3],
                         double vel[3], double acc[3]);

/* ---- path.c ---- */

/* The natural cubic spline through waypoints, piece j on [knot[j],
 * knot[j+1]] as coeff[j][0] + coeff[j][1] d + coeff[j][2] d^2 + coeff[j][3] d^3,
 * d = r - knot[j]. */
typedef struct {
    int pieces;
    double knot[SM_MAX_WAYPOINTS];
    sm_vec2 coeff[SM_MAX_WAYPOINTS - 1][4];
} sm_spline;

typedef struct {
    sm_path_kind kind;
    int num_control_points; /* Bézier */
    sm_vec2 control_points[SM_MAX_CONTROL_POINTS];
    sm_spline spline;
} sm_path;

/* Which waypoint is bad (-1: the count; -2: none), why in why. */
int sm_waypoints_check(const sm_vec2 *w, int count, char *why, size_t len);
/* The spline through count checked waypoints. */
void sm_spline_build(const sm_vec2 *w, int count, sm_spline *s);
void sm_spline_eval(const sm_spline *s, double r, sm_vec2 *p, sm_vec2 *d1, sm_vec2 *d2);
void sm_path_init(sm_path *path, const sm_request *req);
/* P(r) and its first two r-derivatives (d1, d2 may be NULL). */
void sm_path_eval(const sm_path *path, double r, sm_vec2 *p, sm_vec2 *d1, sm_vec2 *d2);
/* Bounds over [0, 1] on |P'|, |P'''| and |P''''|. */
void sm_path_bounds(const sm_path *path, double *dp_bound, double *dddp_bound, double *d4p_bound);
/* A bound on |P'''| over [a, b]: the spline's pieces there, else global. */
double sm_path_dddp_over(const sm_path *path, double global, double a, double b);
/* A bound on |P''''| over [a, b]: global for a Bézier, 0 within one spline
 * piece, INFINITY across a knot (where P''' jumps). */
double sm_path_d4_over(const sm_path *path, double global, double a, double b);

/* ---- collision.c ---- */

/* A link: the segment a-b inflated by radius; half_length = |b - a| / 2
 * (known in advance for a link, so the broadphase needs no sqrt). */
typedef struct {
    sm_vec2 a, b;
    double radius, half_length;
} sm_capsule;

/* An obstacle with the bounding circle its broadphase uses. */
typedef struct {
    const sm_obstacle *shape;
    sm_vec2 bound_center;
    double bound_radius;
} sm_collider;

/* Checks that a polygon is convex and simple; writes why not. */
int sm_planar_polygon_is_convex(const sm_vec2 *v, int n, char *why, size_t len);
void sm_planar_collider_init(sm_collider *c, const sm_obstacle *shape);
/* Non-zero when the capsule and the obstacle overlap. */
int sm_planar_capsule_hits(const sm_capsule *link, const sm_collider *obstacle);

/* A link over a stretch of motion: the convex hull of its segment at the
 * two ends (a0-b0 and a1-b1), inflated by radius; half_length = |b0 - a0| / 2. */
typedef struct {
    sm_vec2 a0, b0, a1, b1;
    double radius, half_length;
} sm_sweep;

/* Non-zero when the swept hull and the obstacle overlap. */
int sm_planar_sweep_hits(const sm_sweep *sweep, const sm_collider *obstacle);
/* How deep they overlap (0 when they do not), at most the prism height. */
double sm_planar_capsule_penetration(const sm_capsule *link, const sm_collider *obstacle);
/* A lower bound on how far every point of the link can move and the two
 * still overlap (0 when they do not). */
double sm_planar_capsule_depth(const sm_capsule *link, const sm_collider *obstacle);
/* The gap between them, at most 0 when they overlap (a guide, not a
 * proof: libccd decides overlaps). */
double sm_planar_capsule_clearance(const sm_capsule *link, const sm_collider *obstacle);

/* ---- ga.c ---- */

/* How good a candidate is: fewer flagged samples first, then a lower
 * objective. */
typedef struct {
    int violations;
    double objective;
} sm_cost;

int sm_cost_better(const sm_cost *a, const sm_cost *b);

/* Computes the cost of x (space.genes values).  bar (NULL: none) is a cost
 * that x must beat to be of any use: once its objective is known, more than
 * sm_give_up_after(bar, objective) flagged samples settle that it does not,
 * and any count above that will do (with -1, no count need be computed). */
typedef void (*sm_cost_fn)(void *ctx, const double *x, const sm_cost *bar, sm_cost *cost);
int sm_give_up_after(const sm_cost *bar, double objective);

#define SM_GA_FINALISTS 64
#define SM_GA_MAX_GENES 3

/* The box the GA searches: gene g in [lo[g], hi[g]]. */
typedef struct {
    int genes;
    double lo[SM_GA_MAX_GENES], hi[SM_GA_MAX_GENES];
} sm_ga_space;

typedef struct {
    double best_x[SM_GA_MAX_GENES];
    sm_cost best;
    long evaluations;
    /* The final population's best, in rank order (the first is best_x). */
    int finalists;
    double finalist_x[SM_GA_FINALISTS][SM_GA_MAX_GENES];
    int finalist_violations[SM_GA_FINALISTS];
} sm_ga_outcome;

/* Minimises cost over the space with params' population, rates and seed
 * (its a6 range is the caller's to put in space), calling progress (if not
 * NULL) after every generation; returns SM_OK or SM_INTERNAL (out of
 * memory).  With one gene it is the paper's GA over a6.  Once the deadline
 * (NULL for none) has passed, no individual is evaluated again: those not
 * yet evaluated rank last, and the run ends with that generation. */
sm_status sm_ga_minimize(const sm_ga_params *params, const sm_ga_space *space, sm_cost_fn cost,
                         void *ctx, sm_deadline *deadline, sm_progress_fn progress, void *progress_ctx,
                         sm_ga_outcome *out);

/* ---- trajectory.c ---- */

#define SM_MASK_WORDS (SM_MAX_OBSTACLES / 64)

typedef struct sm_map sm_map;

typedef struct sm_arm_model sm_arm_model;
typedef struct sm_srs_problem sm_srs_problem;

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

/* ---- the arm model (arm.c) ----
 *
 * What is particular to an arm, behind one interface, as LCM's providers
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
    /* What one sample of the request costs, in planar samples without
     * obstacles: the work bound's unit (request.c). */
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
    /* What marks a pose singular: the measure (the planar "|s2|") and
     * the guard it is flagged SINGULAR below, for messages. */
    const char *singular_measure;
    double singular_guard;
    int proves_rates;  /* the rates between samples are proven, not estimated */
    int samples_first; /* a candidate's samples are checked before its spans, even without the map */
};

/* The arm models a planner can hold at once, and the one of a robot (NULL
 * for a robot there is none for). */
#define SM_ARM_MODELS 2
extern const sm_arm_model SM_PLANAR_MODEL, SM_SRS_MODEL;
const sm_arm_model *sm_arm_model_of(sm_robot robot);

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
/* The same for a seven-joint arm, which keeps its global configuration
 * (srs_model.c). */
sm_goal_match sm_srs_goal_of(const double q_end[7], const double q_final[7], int turns[7]);

/* The planar arm's evaluations (trajectory.c, swept.c), behind its model. */
int sm_planar_samples_evaluate(const sm_problem *prob, double a6, sm_sample *samples, int give_up_after,
                               unsigned *flags);
double sm_planar_violation(const sm_problem *prob, double a6);
double sm_planar_sample_violation(const sm_problem *prob, int i, double a6);
int sm_planar_sample_ball(const sm_problem *prob, int i, double a6, double rho);
double sm_planar_sample_radius(const sm_problem *prob, int i, double a6, double rho_max);
double sm_planar_sample_blocked(const sm_problem *prob, int i, double a6);

/* ---- the seven-joint arm behind the planner (srs_model.c) ---- */

/* The joints as functions of psi at one flange pose (srs.c): R03(psi) =
 * r03[0] sin psi + r03[1] cos psi + r03[2], R47 likewise; c4 and q4 do not
 * depend on psi. */
typedef struct {
    sm_mat3 r03[3], r47[3];
    double c4, q4;
} sm_srs_form;

void sm_srs_form_of(const sm_srs *arm, const sm_pose3 *flange, int gc4, sm_srs_form *f);
/* The flags of sample i's pose held at arm angle psi: reach, the singular
 * set, the joint limits (where they are psi intervals) and collisions
 * (srs_model.c). */
unsigned sm_srs_pose_flags(const sm_problem *prob, int i, double psi);
void sm_srs_joints_at(const sm_srs_form *f, double psi, sm_srs_config gc, double q[7]);
/* The guard on |q2|, |q4|, |q6| and rho / L: SINGULAR below it
 * (docs/seven-joint.md §6). */
#define SM_SRS_SINGULAR 1e-3

/* A 3-D path: the curves of (x, y) and of (z, 0) in one parameter, a
 * spline's over the knots of the 3-D chord lengths. */
typedef struct {
    sm_path xy, z;
} sm_path3;

/* Which 3-D waypoint is bad, as sm_waypoints_check. */
int sm_waypoints3_check(const sm_vec3 *w, int count, char *why, size_t len);
void sm_path3_init(sm_path3 *path, sm_path_kind kind, const sm_vec3 *points, int count);
sm_vec3 sm_path3_eval(const sm_path3 *path, double r);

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
/* The multiple of 2 pi that carries angle nearest to target. */
double sm_nearest_turn(double target, double angle);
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

/* ---- balls of a6 (trajectory.c, swept.c; the map's proofs) ----
 *
 * θg(r; a6) = θi + D (10r^3 - 15r^4 + 6r^5) + a6 w(r), w(r) = r^3 (r - 1)^3:
 * within rho of a6, θg at r moves by |w(r)| rho at most.  A ball proof says
 * that a check holds for every a6 of [a6 - rho, a6 + rho]; rho = 0 is the
 * per-candidate test of that check at a6 itself. */

/* Relative slack on the bounds a ball proof derives, and the absolute
 * margin (times the arm's reach) by which its capsules grow: above the
 * rounding of the planar tests, so that a proven ball never contains an a6
 * whose own per-candidate test flags the check. */
#define SM_BALL_SLACK (1.0 + 1e-9)
#define SM_BALL_MARGIN 1e-10

/* How far each link's points can move (spread) when θg moves by up to
 * dtheta at the path point p from the pose ws; 0 when the move can leave
 * the reach band. */
int sm_planar_pose_spread(const sm_problem *prob, const sm_wrist *ws, sm_vec2 p, double dtheta, double spread[3]);
/* Sample i (reach, singularity, collisions) over the ball. */
int sm_sample_ball(const sm_problem *prob, int i, double a6, double rho);
/* The largest proven ball of sample i about a6, at most rho_max, from what
 * its clearances allow, halving; 0 when none (as sm_span_radius). */
double sm_sample_radius(const sm_problem *prob, int i, double a6, double rho_max);
/* A radius within which sample i is flagged for every a6 (0: none proven;
 * INFINITY at the ends, where θg does not depend on a6). */
double sm_sample_blocked(const sm_problem *prob, int i, double a6);
/* The motion from sample i to i + 1, both ends included, over the ball. */
int sm_span_ball(const sm_problem *prob, int i, double a6, double rho);
/* The largest proven ball of that motion about a6, at most rho_max, from
 * what the ends' clearances allow, halving; 0 below SM_BOUNDARY_TOL. */
double sm_span_radius(const sm_problem *prob, int i, double a6, double rho_max);

/* The arc length of θg for a6: the objective. */
double sm_objective(const sm_problem *prob, double a6);

/* sm_trajectory_evaluate at the samples alone, the motion between them
 * not checked. */
int sm_samples_evaluate(const sm_problem *prob, double a6, sm_sample *samples, int give_up_after,
                        unsigned *flags);
/* Whether an evaluation is a feasibility probe (only 0 or not wanted: no
 * output, give_up_after 0) that may visit the samples in another order. */
int sm_planar_probe_applies(const sm_problem *prob, const sm_sample *samples, int give_up_after, const unsigned *flags);

/* A continuous measure of how far a6 is from feasible: the largest, over
 * the samples, of how far the wrist is out of reach, how deep a link is in an
 * obstacle, and how far (times the arm's reach) an angle is past its limit.
 * Zero exactly where no sample is flagged (SINGULAR aside). */
double sm_trajectory_violation(const sm_problem *prob, double a6);
/* Its terms for sample i alone (reach and collisions: the map's, which
 * runs without limits). */
double sm_sample_violation(const sm_problem *prob, int i, double a6);

/* ---- swept.c ---- */

/* Evaluates a6 at every sample, and with prob->swept the motion between
 * them too, and returns the number of flagged samples.  With samples
 * non-NULL it also fills them (angles unwrapped, rates in time); without,
 * it computes only what the flags need, and stops once more than
 * give_up_after samples are flagged. */
int sm_trajectory_evaluate(const sm_problem *prob, double a6, sm_sample *samples,
                           int give_up_after, unsigned *flags);

/* The shortest duration under the problem's rate limits for a6, proven for
 * the whole motion (returns 1), with the joint and limit (SM_FLAG_*) that
 * bind; 0 when the motion is unreachable somewhere or passes too near a
 * singular pose for its rates to be bounded, and then only the samples'
 * need is in *duration.  *lower is what the poses found need: the proof
 * closes on it within 1e-7, unless its bounds are loose (near a singular
 * pose) or its budget runs out. */
int sm_planar_shortest_duration(const sm_problem *prob, double a6, double *duration, double *lower, int *joint,
                         unsigned *limit);

/* ---- map.c ---- */

/* Boundaries of the feasible set are bisected to this width in a6. */
#define SM_BOUNDARY_TOL 1e-9

/* Whether a6 has no flagged sample (stops at the first); counts the call. */
int sm_feasible(const sm_problem *prob, double a6, long *evaluations);
/* The feasible end of [good, bad] narrowed to SM_BOUNDARY_TOL. */
double sm_bisect_boundary(const sm_problem *prob, double good, double bad, long *evaluations);
/* From a feasible a6 toward target: target itself when feasible, else the
 * boundary bisected between them (the objective being convex, never worse). */
double sm_feasible_toward(const sm_problem *prob, double from, double target, long *evaluations);

/* The most checks a region's edge tests itself (map.c). */
#define SM_MAP_EDGE_CHECKS 4

/* An interval of a6 on which every check is proven (the core); on each
 * side, up to reach, every check but the edge_checks is proven and those
 * are tested at the candidate: first feasible up to end, the boundary
 * found, then not (the shadow). */
typedef struct {
    double core[2], end[2], reach[2];
    int bounded[2]; /* end is a boundary: an edge check fails just beyond it */
    int num_edge[2];
    int edge_checks[2][SM_MAP_EDGE_CHECKS];
} sm_map_region;

/* What is proven about a6 for one request: its regions, sorted, and the
 * per-check scratch of growing one (the planner's, reused). */
struct sm_map {
    int checks;
    double lo, hi; /* the a6 range */
    double resolution; /* the request's scan resolution */
    sm_map_region *regions;
    int num_regions, region_capacity;
    double *cover_lo, *cover_hi, *radius, *seed_radius; /* per check */
    int *heap, *stalled;
};

/* Checks the map proves: spans with swept checks, else samples. */
int sm_map_check_count(const sm_problem *prob);
/* Empties the map for a problem over [lo, hi]; 0 when the map does not
 * apply (joint or rate limits). */
int sm_map_reset(sm_map *map, const sm_problem *prob, double lo, double hi, double resolution);
/* Whether a6 lies in a region; *feasible then says whether it is. */
int sm_map_knows(const sm_problem *prob, double a6, int *feasible);
/* sm_feasible through the map: known, else evaluated, and a feasible a6
 * outside the regions grows one. */
int sm_map_feasible(const sm_problem *prob, double a6, long *evaluations);
/* Whether a6 lies in a region; *violations then is the candidate's count
 * as the GA takes it (its flagged samples, or without any with swept
 * checks the failing spans). */
int sm_map_count(const sm_problem *prob, double a6, int *violations);
/* Whether a6 lies in a region; *violation then is sm_trajectory_violation
 * there, which only the edge checks' samples can make non-zero. */
int sm_map_violation(const sm_problem *prob, double a6, double *violation);
/* sm_map_feasible without growing a region. */
int sm_map_test(const sm_problem *prob, double a6, long *evaluations);
/* Grows a region about a6, found feasible by other means, unless known. */
void sm_map_note_feasible(const sm_problem *prob, double a6);

/* A walk from start toward limit to the nearest feasible a6. */
typedef struct {
    double x, start, limit, dir, prev;
    int found, done;
    double boundary; /* when found */
} sm_cursor;

void sm_cursor_init(sm_cursor *cur, double start, double limit);
/* Tests x: feasible, the cursor is done and boundary is the feasible a6
 * nearest start; else x moves past what is proven infeasible about it, at
 * least resolution, at most to limit (then done). */
void sm_cursor_step(const sm_problem *prob, sm_cursor *cur, double resolution, long *evaluations);
/* Moves an x known to be infeasible (from the last probe) on, as step does. */
void sm_cursor_skip(const sm_problem *prob, sm_cursor *cur, double resolution);
/* Whether a6 lies in the feasible part of a region: 1 when *end, its far
 * end, is a boundary or the range's end, -1 when it is only as far as the
 * region could be proven (feasible there), 0 outside. */
int sm_map_run_end(const sm_problem *prob, double a6, double *end);

/* ---- planner.c ---- */

/* sm_planner_solve without repair, whatever req->repair says: the plan
 * for the request as given. */
sm_status sm_planner_solve_plain(sm_planner *planner, const sm_request *req, sm_result *res);

/* Validates req and sets up the planner's problem for it (NULL, with
 * res->message, when invalid): for tools that probe a6 directly. */
const sm_problem *sm_planner_problem(sm_planner *planner, const sm_request *req, sm_result *res);
/* The redundancy's ends (a seven-joint arm's arm angle, taken in (-pi, pi]
 * from q_initial and q_final) get these whole turns added in every later
 * plan of the planner (repair's relabelling and self-motions) until set
 * back to 0. */
void sm_planner_set_end_turns(sm_planner *planner, int at_start, int at_goal);
/* Whether solves use the map (the default) or the per-candidate route
 * alone, the tests' reference. */
void sm_planner_set_map(sm_planner *planner, int on);
/* The map of the planner's last problem, NULL when off. */
const sm_map *sm_planner_map(const sm_planner *planner);
/* The planner's last problem, as its last solve left it (its map grown). */
const sm_problem *sm_planner_last_problem(const sm_planner *planner);
/* The progress callback set on the planner (NULL for none). */
void sm_planner_progress(const sm_planner *planner, sm_progress_fn *fn, void **ctx);

/* ---- repair_search.c: what every arm's repairs share ---- */

/* The interval [lo, hi] about theta0 that an end's redundancy (θg, or the
 * arm angle) can turn through while the arm holds the path's end point. */
typedef struct {
    double theta0, lo, hi;
    unsigned flags0;         /* non-zero: the configuration itself is flagged */
    unsigned cut_lo, cut_hi; /* flags past each end; 0: the scan's whole range, no cut */
} sm_end_interval;

/* "at POINT REDUNDANCY can turn within [lo, hi] (what cuts each end, or
 * uncut: how far the scan went)". */
void sm_end_interval_describe(const sm_end_interval *e, const char *point, const char *redundancy, const char *uncut,
                              char *buf, size_t len);

/* Puts the ends x[0], x[1] of a candidate into the work problem (its
 * theta_i, theta_f, and whatever else the arm's evaluation reads of them),
 * as the arm's final plan will take them, so that the bits match. */
typedef void (*sm_set_ends_fn)(void *ctx, sm_problem *work, const double *x);

/* The search over (θi, θf, a6) within the ends' intervals and a6's range,
 * for the least arc length plus the redundancy turned at the ends: 1 with
 * the best feasible x, 0 when none is found, -1 when out of memory. */
int sm_repair_search_ends(sm_planner *planner, const sm_request *req, const sm_problem *prob,
                          const sm_end_interval ends[2], sm_set_ends_fn set_ends, void *ctx, double best_x[3],
                          sm_cost *ga_best, long *evaluations);
/* The whole turns a relabelling tries (±1, ±2), ordered by the sweep
 * d + 2π turns they give, least first. */
#define SM_LABEL_TURNS 4
void sm_repair_label_turns(double d, int turns[SM_LABEL_TURNS]);
/* A self-motion's request r, from base: its duration base's scaled by the
 * turn over π (at least MIN_SEGMENT_SHARE of it, and min_duration), at
 * base's sample density, nothing searched, no band, no repair. */
void sm_repair_segment_timing(const sm_request *base, double turn, double min_duration, sm_request *r);
/* res's message for a self-motion repair, the redundancy named. */
void sm_repair_describe_self_motion(sm_result *res, const char *redundancy);
/* Moves seg's samples into res beside the path, on one clock: before its
 * pre-samples (at B0) or after its post-samples (at Bn); crossing flags
 * the junction SINGULAR.  0 when out of memory. */
int sm_repair_attach(sm_result *res, sm_result *seg, int before, int crossing);
/* Appends "; no repair found: " and the reasons in why (each ending in
 * "; ", the last one's cut) to res's message. */
void sm_repair_none_found(sm_result *res, char *why);

/* ---- reorient.c ---- */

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

/* ---- repair.c ---- */

/* sm_planner_solve for a request with repair set: the plain plan, and when
 * that is infeasible the repairs of sm_repair_kind in turn.  It plans only
 * through sm_planner_solve_plain and sm_planner_evaluate. */
sm_status sm_repair_solve(sm_planner *planner, const sm_request *req, sm_result *res);

/* Each arm's repairs (planar/planar_repair.c, srs/srs_repair.c), its
 * model's repair slot. */
int sm_planar_repair(sm_planner *planner, const sm_request *req, sm_result *res, long *evaluations, char *why,
                     size_t len);
int sm_srs_repair(sm_planner *planner, const sm_request *req, sm_result *res, long *evaluations, char *why,
                  size_t len);

/* ---- exact.c ---- */


typedef struct {
    double a6, unconstrained;
    int feasible;
    long evaluations;
} sm_exact_outcome;

void sm_exact_minimize(const sm_problem *prob, double lo, double hi, double resolution,
                       sm_exact_outcome *out);

/* The feasible intervals of a6 over [lo, hi] at the given grid resolution;
 * returns their number (at most max, *truncated set when there were more). */
int sm_feasible_band(const sm_problem *prob, double lo, double hi, double resolution,
                     sm_interval *intervals, int max, long *evaluations, int *truncated);

/* ---- refine.c ---- */

/* The refinement engine: COBYLA over space from given points, keeping the
 * best point the flag check confirms.  cost is what is minimised;
 * violation is continuous, <= 0 where feasible (a guide: feasible decides,
 * counting its checks in *evaluations).  A plain struct: fill the first
 * six fields and the best so far (have_best 0: none), then consider and
 * run COBYLA as often as wanted; evaluations counts COBYLA's and
 * consider's. */
typedef struct {
    sm_ga_space space;
    double (*cost)(void *ctx, const double *x);
    double (*violation)(void *ctx, const double *x);
    int (*feasible)(void *ctx, const double *x, long *evaluations);
    void *ctx;
    int maxeval; /* per COBYLA run */
    sm_deadline *deadline; /* COBYLA stops once it has passed (NULL: never) */
    int have_best;
    double best_x[SM_GA_MAX_GENES], best_f;
    long evaluations;
    void *opt; /* the NLopt run under way: its force stop, for the deadline */
} sm_refiner;

/* x becomes the best when it costs less and is feasible. */
void sm_refiner_consider(sm_refiner *refiner, const double *x);
/* One COBYLA run from `from` (clamped to the space); 0 when NLopt failed. */
int sm_refiner_cobyla(sm_refiner *refiner, const double *from);

typedef struct {
    double a6;
    int feasible, nlopt_ok;
    long evaluations;
} sm_refine_outcome;

/* Refines the GA's answer locally: its best (ga->best_x), and the best
 * feasible finalist on the other side of the unconstrained optimum, since
 * the optimum may be the boundary on either side.  Never returns a worse
 * point than the GA's best when that one is feasible. */
void sm_refine(const sm_problem *prob, double lo, double hi, const sm_ga_outcome *ga,
               sm_refine_outcome *out);

#endif /* SM_INTERNAL_H */
