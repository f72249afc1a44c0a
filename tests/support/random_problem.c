/* Random planning problems from a seeded generator: a Bézier path whose
 * ends are placed by random start and goal configurations on one elbow
 * branch, and 0 to 4 obstacles, most of them put next to the arm's
 * unconstrained motion so that they bind.  Used by selfmotion-quality and
 * the tests. */
#include <math.h>
#include <string.h>

#include "random_problem.h"
#include "sm_internal.h"

static double uniform(sm_rng *rng, double lo, double hi) { return lo + (hi - lo) * sm_rng_uniform(rng); }

static void random_pose(sm_rng *rng, int sigma, double q[3])
{
    q[0] = uniform(rng, -SM_PI, SM_PI);
    q[1] = sigma * uniform(rng, 0.4, 2.6);
    q[2] = uniform(rng, -SM_PI, SM_PI);
}

/* An obstacle around point c: a circle, or a convex polygon on a circle. */
static void place_obstacle(sm_rng *rng, sm_vec2 c, double size, sm_obstacle *o)
{
    memset(o, 0, sizeof *o);
    if (sm_rng_uniform(rng) < 0.5) {
        o->kind = SM_OBSTACLE_CIRCLE;
        o->center = c;
        o->radius = size;
        return;
    }
    o->kind = SM_OBSTACLE_POLYGON;
    o->num_vertices = 3 + (int)(sm_rng_uniform(rng) * 5);
    double angle = uniform(rng, 0, SM_TWO_PI), dir = sm_rng_uniform(rng) < 0.5 ? 1 : -1;
    for (int k = 0; k < o->num_vertices; k++) {
        angle += dir * SM_TWO_PI / o->num_vertices * uniform(rng, 0.6, 1.0);
        o->vertices[k] = (sm_vec2){c.x + size * cos(angle), c.y + size * sin(angle)};
    }
}

/* A point within one obstacle size of a link's axis, at some time of the
 * unconstrained optimum's motion: that optimum then collides, and the
 * constraint binds wherever self-motion can avoid the obstacle. */
static sm_vec2 binding_point(sm_rng *rng, const sm_request *req, double size)
{
    const double *qi = req->q_initial, *qf = req->q_final;
    double ti = qi[0] + qi[1] + qi[2], tf = qf[0] + qf[1] + qf[2];
    sm_theta_poly p = sm_theta_g_coeffs(sm_theta_g_best_a6(ti, tf, -200, 200), ti, tf);
    double r = uniform(rng, 0.15, 0.85), q[3];
    sm_vec2 at, pts[4];
    sm_arm arm = {req->link_length[0], req->link_length[1], req->link_length[2]};
    sm_bezier_eval(req->control_points, req->num_control_points, r, &at, NULL, NULL);
    sm_ik(&arm, at, sm_theta_g_eval(&p, r, NULL, NULL), sin(qi[1]) < 0 ? -1 : 1, q);
    sm_fk_points(&arm, q, pts);
    double u = sm_rng_uniform(rng);
    int link = u < 0.15 ? 0 : u < 0.5 ? 1 : 2; /* obstacles by the base bind for good */
    double t = uniform(rng, 0.2, 0.9), off = size * uniform(rng, 0.0, 1.0) * (sm_rng_uniform(rng) < 0.5 ? -1 : 1);
    sm_vec2 a = pts[link], b = pts[link + 1];
    double len = hypot(b.x - a.x, b.y - a.y);
    return (sm_vec2){a.x + t * (b.x - a.x) - off * (b.y - a.y) / len,
                     a.y + t * (b.y - a.y) + off * (b.x - a.x) / len};
}

/* Whether the arm at q, its links inflated by margin, overlaps o. */
static int pose_hits(const sm_arm *arm, const double q[3], const sm_obstacle *o, double margin)
{
    sm_vec2 pts[4];
    sm_collider col;
    const double len[3] = {arm->l1, arm->l2, arm->l3};
    sm_fk_points(arm, q, pts);
    sm_planar_collider_init(&col, o);
    for (int k = 0; k < 3; k++) {
        sm_capsule c = {pts[k], pts[k + 1], margin, 0.5 * len[k]};
        if (sm_planar_capsule_hits(&c, &col))
            return 1;
    }
    return 0;
}

void sm_random_problem(sm_rng *rng, sm_random_problem_t *pr)
{
    sm_request *req = &pr->req;
    sm_request_init(req);
    sm_arm arm = {30, 30, 20};
    int sigma = sm_rng_uniform(rng) < 0.5 ? 1 : -1;
    /* The goal is the start moved by up to a radian per joint, on the same
     * branch; the path bends around the straight line between them. */
    random_pose(rng, sigma, req->q_initial);
    for (int j = 0; j < 3; j++)
        req->q_final[j] = req->q_initial[j] + uniform(rng, -1.0, 1.0);
    req->q_final[1] = sigma * fmin(2.6, fmax(0.4, sigma * req->q_final[1]));
    req->num_control_points = 6;
    sm_vec2 a = sm_fk(&arm, req->q_initial, NULL), b = sm_fk(&arm, req->q_final, NULL);
    req->control_points[0] = a;
    req->control_points[5] = b;
    for (int k = 1; k < 5; k++)
        req->control_points[k] = (sm_vec2){a.x + (b.x - a.x) * k / 5.0 + uniform(rng, -15, 15),
                                           a.y + (b.y - a.y) * k / 5.0 + uniform(rng, -15, 15)};
    /* An obstacle on the start or goal pose would make every a6
     * infeasible for a reason no solver can change: such placements are
     * drawn again. */
    int n = (int)(sm_rng_uniform(rng) * 5);
    for (int j = 0; j < n; j++)
        for (int tries = 0; tries < 50; tries++) {
            double size = uniform(rng, 0.5, 3.0);
            sm_vec2 c = sm_rng_uniform(rng) < 0.75
                            ? binding_point(rng, req, size)
                            : (sm_vec2){uniform(rng, -70, 70), uniform(rng, -70, 70)};
            place_obstacle(rng, c, size, &pr->obstacles[j]);
            if (!pose_hits(&arm, req->q_initial, &pr->obstacles[j], 1.0) &&
                !pose_hits(&arm, req->q_final, &pr->obstacles[j], 1.0))
                break;
        }
    req->num_obstacles = n;
    req->obstacles = pr->obstacles;
}

