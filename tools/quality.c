/* selfmotion-quality: how close each solver comes to the true optimum.
 *
 * Random problems from a fixed seed: a Bézier path whose ends are placed by
 * random start and goal configurations on one elbow branch, and 0 to 4
 * obstacles, most of them put next to the arm's unconstrained motion so that
 * they bind.  The reference is slow and dense: every a6 on a grid 5 times
 * finer than the solvers' default resolution, each feasibility boundary
 * bisected, the best interval end (or the unconstrained optimum) taken.
 * A benchmark, not a test.
 *
 * usage: selfmotion-quality [--problems N] [--seed S] [--dump DIR] */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "sm_internal.h"

#define REFERENCE_STEP (SM_DEFAULT_SCAN_RESOLUTION / 5)

typedef struct {
    sm_request req;
    sm_obstacle obstacles[4];
} problem;

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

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
    sm_collider_init(&col, o);
    for (int k = 0; k < 3; k++) {
        sm_capsule c = {pts[k], pts[k + 1], margin, 0.5 * len[k]};
        if (sm_capsule_hits(&c, &col))
            return 1;
    }
    return 0;
}

static void make_problem(sm_rng *rng, problem *pr)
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

/* The slow dense reference: 0 when nothing is feasible. */
static int reference(const sm_problem *pb, double *a6, double *f)
{
    static sm_interval band[4096];
    long evals = 0;
    int truncated, n = sm_feasible_band(pb, -200, 200, REFERENCE_STEP, band, 4096, &evals, &truncated);
    double star = sm_theta_g_best_a6(pb->theta_i, pb->theta_f, -200, 200);
    *f = INFINITY;
    for (int i = 0; i < n; i++) {
        double x = star < band[i].lo ? band[i].lo : star > band[i].hi ? band[i].hi : star;
        double fx = sm_objective(pb, x);
        if (fx < *f) {
            *f = fx;
            *a6 = x;
        }
    }
    return n > 0;
}

typedef struct {
    int solved, agree, within;
    double gaps[4096], ms[4096], evals[4096];
    int n;
} tally;

static int by_value(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static double median(double *v, int n)
{
    if (n == 0)
        return NAN;
    qsort(v, (size_t)n, sizeof *v, by_value);
    return v[n / 2];
}

static void dump_problem(const char *dir, int index, const problem *pr)
{
    char path[512];
    snprintf(path, sizeof path, "%s/problem-%03d.json", dir, index);
    FILE *f = fopen(path, "w");
    if (!f)
        return;
    const sm_request *r = &pr->req;
    fprintf(f, "{\n \"name\": \"problem-%03d\",\n \"control_points\": [", index);
    for (int k = 0; k < r->num_control_points; k++)
        fprintf(f, "%s[%.17g, %.17g]", k ? ", " : "", r->control_points[k].x, r->control_points[k].y);
    fprintf(f, "],\n \"q_initial\": [%.17g, %.17g, %.17g],\n", r->q_initial[0], r->q_initial[1], r->q_initial[2]);
    fprintf(f, " \"q_final\": [%.17g, %.17g, %.17g],\n \"obstacles\": [", r->q_final[0], r->q_final[1], r->q_final[2]);
    for (int j = 0; j < r->num_obstacles; j++) {
        const sm_obstacle *o = &r->obstacles[j];
        if (o->kind == SM_OBSTACLE_CIRCLE)
            fprintf(f, "%s{\"kind\": \"circle\", \"center\": [%.17g, %.17g], \"radius\": %.17g}", j ? ", " : "",
                    o->center.x, o->center.y, o->radius);
        else {
            fprintf(f, "%s{\"kind\": \"polygon\", \"vertices\": [", j ? ", " : "");
            for (int k = 0; k < o->num_vertices; k++)
                fprintf(f, "%s[%.17g, %.17g]", k ? ", " : "", o->vertices[k].x, o->vertices[k].y);
            fprintf(f, "]}");
        }
    }
    fprintf(f, "]\n}\n");
    fclose(f);
}

int main(int argc, char **argv)
{
    int problems = 200;
    uint64_t seed = 2026;
    const char *dump = NULL;
    for (int i = 1; i + 1 < argc; i += 2) {
        if (strcmp(argv[i], "--problems") == 0)
            problems = atoi(argv[i + 1]);
        else if (strcmp(argv[i], "--seed") == 0)
            seed = strtoull(argv[i + 1], NULL, 10);
        else if (strcmp(argv[i], "--dump") == 0)
            dump = argv[i + 1];
    }
    if (problems < 1 || problems > 4096) {
        fprintf(stderr, "usage: selfmotion-quality [--problems 1..4096] [--seed S] [--dump DIR]\n");
        return 2;
    }
    static const sm_solver solvers[3] = {SM_SOLVER_EXACT, SM_SOLVER_GA_NLOPT, SM_SOLVER_GA};
    static tally t[3];
    static const double tolerance[3] = {1e-9, 1e-6, 1e-6};
    sm_planner *pl = sm_planner_create(), *probe = sm_planner_create();
    sm_rng rng;
    sm_rng_seed(&rng, seed);
    int feasible_problems = 0, valid = 0, multi = 0, binding = 0;
    for (int i = 0; i < problems; i++) {
        problem pr;
        sm_result res;
        make_problem(&rng, &pr);
        const sm_problem *pb = sm_planner_problem(probe, &pr.req, &res);
        if (!pb) {
            fprintf(stderr, "problem %d: %s\n", i, res.message);
            continue;
        }
        valid++;
        if (dump)
            dump_problem(dump, i, &pr);
        double ref_a6 = 0, ref_f = 0;
        int ref_ok = reference(pb, &ref_a6, &ref_f);
        feasible_problems += ref_ok;
        binding += ref_ok && ref_a6 != sm_theta_g_best_a6(pb->theta_i, pb->theta_f, -200, 200);
        for (int s = 0; s < 3; s++) {
            pr.req.solver = solvers[s];
            double t0 = now();
            sm_status st = sm_planner_solve(pl, &pr.req, &res);
            tally *ty = &t[s];
            ty->ms[ty->n] = 1e3 * (now() - t0);
            ty->evals[ty->n] = (double)res.evaluations;
            int ok = st == SM_OK;
            ty->agree += ok == ref_ok;
            if (ok && ref_ok) {
                double gap = (res.objective - ref_f) / ref_f;
                ty->gaps[ty->solved++] = gap;
                ty->within += gap <= tolerance[s];
                if (s == 0 && gap > tolerance[s])
                    fprintf(stderr, "problem %d: exact %.12g (a6 %.12g) vs reference %.12g (a6 %.12g)\n", i,
                            res.objective, res.a6, ref_f, ref_a6);
            }
            if (s == 0 && !ok && getenv("SM_QUALITY_DEBUG"))
                fprintf(stderr, "problem %d (%d obstacles): %s\n", i, pr.req.num_obstacles, res.message);
            if (s == 0 && ok != ref_ok)
                fprintf(stderr, "problem %d: exact says %s, the reference %s\n", i, ok ? "feasible" : "infeasible",
                        ref_ok ? "feasible" : "infeasible");
            ty->n++;
            sm_result_free(&res);
        }
        pr.req.solver = SM_SOLVER_EXACT;
        pr.req.feasible_intervals = 1;
        sm_planner_solve(pl, &pr.req, &res);
        multi += res.num_intervals > 1;
        if (res.num_intervals > 1)
            fprintf(stderr, "problem %d: %d feasible intervals\n", i, res.num_intervals);
        sm_result_free(&res);
    }
    printf("%d problems (seed %llu): %d feasible by the reference (grid %.3g + bisection), %d of them with "
           "the optimum on a constraint boundary, %d with several feasible intervals\n",
           valid, (unsigned long long)seed, feasible_problems, REFERENCE_STEP, binding, multi);
    printf("%-9s %9s %9s %11s %12s %12s %8s %8s\n", "solver", "agree", "solved", "within tol", "median gap",
           "max gap", "evals", "ms");
    for (int s = 0; s < 3; s++) {
        tally *ty = &t[s];
        double worst = 0;
        for (int k = 0; k < ty->solved; k++)
            worst = fmax(worst, ty->gaps[k]);
        printf("%-9s %4d/%-4d %4d/%-4d %5d (%3.0f%%) %12.3g %12.3g %8.0f %8.2f\n", sm_solver_name(solvers[s]),
               ty->agree, ty->n, ty->solved, feasible_problems, ty->within,
               ty->solved ? 100.0 * ty->within / ty->solved : 0.0, median(ty->gaps, ty->solved), worst,
               median(ty->evals, ty->n), median(ty->ms, ty->n));
    }
    printf("tolerance: exact 1e-9, ga+nlopt and ga 1e-6 (relative gap of the objective)\n");
    sm_planner_destroy(pl);
    sm_planner_destroy(probe);
    return 0;
}
