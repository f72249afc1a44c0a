/* selfmotion-quality: how close each solver comes to the true optimum.
 *
 * Random problems from a fixed seed (random_problem.c, shared with
 * test_swept).  The reference is slow and dense: every a6 on a grid 5 times
 * finer than the solvers' default resolution, each feasibility boundary
 * bisected, the best interval end (or the unconstrained optimum) taken.
 * A benchmark, not a test.
 *
 * usage: selfmotion-quality [--problems N] [--seed S] [--dump DIR] */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "random_problem.h"
#include "sm_internal.h"

#define REFERENCE_STEP (SM_DEFAULT_SCAN_RESOLUTION / 5)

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

static void dump_problem(const char *dir, int index, const sm_random_problem_t *pr)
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
        sm_random_problem_t pr;
        sm_result res;
        sm_random_problem(&rng, &pr);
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
            double t0 = sm_seconds_now();
            sm_status st = sm_planner_solve(pl, &pr.req, &res);
            tally *ty = &t[s];
            ty->ms[ty->n] = 1e3 * (sm_seconds_now() - t0);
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
