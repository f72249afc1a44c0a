/* Declarations shared between the core's source files; not public API. */
#ifndef SM_INTERNAL_H
#define SM_INTERNAL_H

#include "sm.h"

#define SM_PI 3.14159265358979323846
#define SM_TWO_PI (2.0 * SM_PI)

/* |s2| below this marks a sample SINGULAR: the 2R Jacobian's determinant is
 * l1 l2 s2, so joint rates grow as 1/s2 there. */
#define SM_SINGULAR_S2 1e-6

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
int sm_polygon_is_convex(const sm_vec2 *v, int n, char *why, size_t len);
void sm_collider_init(sm_collider *c, const sm_obstacle *shape);
/* Non-zero when the capsule and the obstacle overlap. */
int sm_capsule_hits(const sm_capsule *link, const sm_collider *obstacle);
/* How deep they overlap (0 when they do not), at most the prism height. */
double sm_capsule_penetration(const sm_capsule *link, const sm_collider *obstacle);

/* ---- ga.c ---- */

/* How good a candidate is: fewer flagged samples first, then a lower
 * objective. */
typedef struct {
    int violations;
    double objective;
} sm_cost;

int sm_cost_better(const sm_cost *a, const sm_cost *b);

/* Computes the cost of x.  Once more than give_up_after samples are flagged
 * the exact count no longer matters: any count above it will do. */
typedef void (*sm_cost_fn)(void *ctx, double x, int give_up_after, sm_cost *cost);

#define SM_GA_FINALISTS 64

typedef struct {
    double best_x;
    sm_cost best;
    long evaluations;
    /* The final population's best, in rank order (the first is best_x). */
    int finalists;
    double finalist_x[SM_GA_FINALISTS];
    int finalist_violations[SM_GA_FINALISTS];
} sm_ga_outcome;

/* Minimises cost over [a6_min, a6_max], calling progress (if not NULL) after
 * every generation; returns SM_OK or SM_INTERNAL (out of memory). */
sm_status sm_ga_minimize(const sm_ga_params *params, sm_cost_fn cost, void *ctx,
                         sm_progress_fn progress, void *progress_ctx, sm_ga_outcome *out);

/* ---- trajectory.c ---- */

/* Everything about a request that does not depend on a6, computed once. */
typedef struct {
    sm_arm arm;
    int sigma; /* elbow branch of the start configuration */
    double theta_i, theta_f;
    double duration;
    double q_initial[3];
    double capsule_radius;
    int has_joint_limits;
    double joint_min[3], joint_max[3];
    int num_samples;
    double *r;          /* sample parameters */
    sm_vec2 *p, *dp, *ddp; /* path and its r-derivatives at r */
    int num_obstacles;
    sm_collider *obstacles;
    /* Obstacles (bit j for j < 64) each link could reach, by bounds that do
     * not depend on a6: link 1 stays within l1 of the base, link 2 within
     * l2 + l3 of P(r_i), link 3 within l3 of it.  Obstacles from 64 on are
     * always checked; bits past num_obstacles are zero. */
    uint64_t near_base, *near_link2, *near_link3;
} sm_problem;

/* The arc length of θg for a6: the objective. */
double sm_objective(const sm_problem *prob, double a6);

/* Evaluates a6 at every sample and returns the number of flagged samples.
 * With samples non-NULL it also fills them (angles unwrapped, rates in
 * time); without, it computes only what the flags need, and stops once more
 * than give_up_after samples are flagged. */
int sm_trajectory_evaluate(const sm_problem *prob, double a6, sm_sample *samples,
                           int give_up_after, unsigned *flags);

/* A continuous measure of how far a6 is from feasible: the largest, over
 * the samples, of how far the wrist is out of reach, how deep a link is in an
 * obstacle, and how far (times the arm's reach) an angle is past its limit.
 * Zero exactly where no sample is flagged (SINGULAR aside). */
double sm_trajectory_violation(const sm_problem *prob, double a6);

/* ---- planner.c ---- */

/* Validates req and sets up the planner's problem for it (NULL, with
 * res->message, when invalid): for tools that probe a6 directly. */
const sm_problem *sm_planner_problem(sm_planner *planner, const sm_request *req, sm_result *res);

/* ---- exact.c ---- */

/* Boundaries of the feasible set are bisected to this width in a6. */
#define SM_BOUNDARY_TOL 1e-9

/* Whether a6 has no flagged sample (stops at the first); counts the call. */
int sm_feasible(const sm_problem *prob, double a6, long *evaluations);
/* The feasible end of [good, bad] narrowed to SM_BOUNDARY_TOL. */
double sm_bisect_boundary(const sm_problem *prob, double good, double bad, long *evaluations);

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
