/* Local refinement of the GA's answer with NLopt, then a bisection polish.
 *
 * COBYLA minimises the arc length subject to the continuous violation
 * measure being <= 0; a 0/1 penalty would give it nothing to follow.  NLopt
 * 2.7's COBYLA returns the last point it evaluated, not the best, so the
 * best feasible point is kept here, and only points the flag check confirms
 * are feasible count.  Last, since the objective is convex, moving from that
 * point toward the unconstrained minimiser a* can only improve it: a* itself
 * if feasible, else the feasibility boundary bisected between them; and the
 * same from the best feasible GA finalist on a*'s other side, since the
 * optimum may be the boundary on either side. */
#include <math.h>

#include <nlopt.h>

#include "sm_internal.h"

/* Only an evaluation budget: a wall-clock limit (nlopt_set_maxtime) would
 * make the answer depend on the machine's load, and the same request and
 * seed must give the same bits.  Validation bounds each evaluation's cost. */
#define REFINE_MAXEVAL 200

typedef struct {
    const sm_problem *pb;
    double best_x, best_f;
    int have_best;
    long evaluations;
} refine_ctx;

static void consider(refine_ctx *c, double x)
{
    double f = sm_objective(c->pb, x);
    if ((!c->have_best || f < c->best_f) && sm_feasible(c->pb, x, &c->evaluations)) {
        c->best_x = x;
        c->best_f = f;
        c->have_best = 1;
    }
}

static double objective(unsigned n, const double *x, double *grad, void *data)
{
    const refine_ctx *c = data;
    (void)n;
    sm_theta_poly p = sm_theta_g_coeffs(x[0], c->pb->theta_i, c->pb->theta_f);
    double f, df, d2f;
    sm_theta_g_arc_length_derivs(&p, &f, &df, &d2f);
    if (grad)
        grad[0] = df;
    return f;
}

static double violation(unsigned n, const double *x, double *grad, void *data)
{
    refine_ctx *c = data;
    double g;
    (void)n;
    (void)grad; /* COBYLA asks for none */
    c->evaluations++;
    if (!sm_map_violation(c->pb, x[0], &g)) /* in a region only its edge checks' samples count */
        g = sm_trajectory_violation(c->pb, x[0]);
    if (g <= 0.0)
        consider(c, x[0]);
    return g;
}

static int run_cobyla(refine_ctx *c, double lo, double hi, double start)
{
    nlopt_opt opt = nlopt_create(NLOPT_LN_COBYLA, 1);
    if (!opt)
        return 0;
    double x = fmin(hi, fmax(lo, start)), fval, step = fmax(1e-3 * (hi - lo), 1e-9);
    nlopt_set_lower_bounds1(opt, lo);
    nlopt_set_upper_bounds1(opt, hi);
    nlopt_set_min_objective(opt, objective, c);
    nlopt_add_inequality_constraint(opt, violation, c, 0.0);
    nlopt_set_xtol_abs1(opt, SM_BOUNDARY_TOL);
    nlopt_set_initial_step1(opt, step);
    nlopt_set_maxeval(opt, REFINE_MAXEVAL);
    nlopt_result r = nlopt_optimize(opt, &x, &fval);
    nlopt_destroy(opt);
    return r > 0 || r == NLOPT_ROUNDOFF_LIMITED;
}

/* From a feasible point, toward the unconstrained optimum: the optimum
 * itself if feasible, else the boundary bisected between them. */
static void polish_toward(refine_ctx *c, double from, double target)
{
    if (from == target)
        return;
    if (sm_feasible(c->pb, target, &c->evaluations))
        consider(c, target);
    else
        consider(c, sm_bisect_boundary(c->pb, from, target, &c->evaluations));
}

/* The feasible finalist with the least objective on the other side of
 * target than x, if any. */
static int other_side(const sm_problem *pb, const sm_ga_outcome *ga, double target, double x,
                      double *found)
{
    double best_f = INFINITY;
    for (int i = 0; i < ga->finalists; i++) {
        double y = ga->finalist_x[i][0];
        if (ga->finalist_violations[i] != 0 || (y - target) * (x - target) >= 0.0)
            continue;
        double f = sm_objective(pb, y);
        if (f < best_f) {
            best_f = f;
            *found = y;
        }
    }
    return best_f < INFINITY;
}

void sm_refine(const sm_problem *pb, double lo, double hi, const sm_ga_outcome *ga, sm_refine_outcome *out)
{
    double start = ga->best_x[0], other;
    refine_ctx c = {pb, start, sm_objective(pb, start), ga->best.violations == 0, 0};
    out->nlopt_ok = run_cobyla(&c, lo, hi, start);
    if (c.have_best) {
        double target = sm_theta_g_best_a6(pb->theta_i, pb->theta_f, lo, hi), from = c.best_x;
        polish_toward(&c, from, target);
        if (other_side(pb, ga, target, from, &other))
            polish_toward(&c, other, target);
    }
    out->feasible = c.have_best;
    out->a6 = c.have_best ? c.best_x : start;
    out->evaluations = c.evaluations;
}
