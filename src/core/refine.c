/* Local refinement with NLopt: one engine over one or several genes, used
 * by solver ga+nlopt (a6 alone) and by repair (θi, θf and a6).
 *
 * COBYLA minimises the cost subject to a continuous violation measure being
 * <= 0; a 0/1 penalty would give it nothing to follow.  NLopt 2.7's COBYLA
 * returns the last point it evaluated, not the best, so the engine keeps
 * the best feasible point itself, and only points the flag check confirms
 * are feasible count.  Last, for a6, since the objective is convex, moving
 * from that point toward the unconstrained minimiser a* can only improve it:
 * a* itself if feasible, else the feasibility boundary bisected between
 * them; and the same from the best feasible GA finalist on a*'s other side,
 * since the optimum may be the boundary on either side. */
#include <math.h>
#include <string.h>

#include <nlopt.h>

#include "arm.h"
#include "deadline.h"
#include "ga.h"
#include "map.h"
#include "refine.h"
#include "theta.h"

/* Only an evaluation budget: a wall-clock limit (nlopt_set_maxtime) would
 * make the answer depend on the machine's load, and the same request and
 * seed must give the same bits.  Validation bounds each evaluation's cost. */
#define REFINE_MAXEVAL 200

static int finite_point(const sm_refiner *r, const double *x)
{
    for (int g = 0; g < r->space.genes; g++)
        if (!isfinite(x[g]))
            return 0;
    return 1;
}

void sm_refiner_consider(sm_refiner *r, const double *x)
{
    double f = r->cost(r->ctx, x);
    if ((!r->have_best || f < r->best_f) && r->feasible(r->ctx, x, &r->evaluations)) {
        memcpy(r->best_x, x, sizeof *x * (size_t)r->space.genes);
        r->best_f = f;
        r->have_best = 1;
    }
}

/* COBYLA's points are not finite once a cost was not: such a point is
 * refused, uncounted. */
static double cobyla_cost(unsigned n, const double *x, double *grad, void *data)
{
    const sm_refiner *r = data;
    (void)n;
    (void)grad; /* COBYLA asks for none */
    return finite_point(r, x) ? r->cost(r->ctx, x) : HUGE_VAL;
}

/* Past the deadline the run stops at once: a violation measure is a whole
 * pass over the path, and COBYLA would ask for up to maxeval of them. */
static double cobyla_violation(unsigned n, const double *x, double *grad, void *data)
{
    sm_refiner *r = data;
    (void)n;
    (void)grad;
    if (sm_deadline_passed(r->deadline)) {
        nlopt_force_stop(r->opt);
        return HUGE_VAL;
    }
    if (!finite_point(r, x))
        return HUGE_VAL;
    r->evaluations++;
    double g = r->violation(r->ctx, x);
    if (g <= 0.0)
        sm_refiner_consider(r, x);
    return g;
}

int sm_refiner_cobyla(sm_refiner *r, const double *from)
{
    int n = r->space.genes;
    nlopt_opt opt = nlopt_create(NLOPT_LN_COBYLA, (unsigned)n);
    if (!opt)
        return 0;
    double x[SM_GA_MAX_GENES], step[SM_GA_MAX_GENES], fval;
    for (int g = 0; g < n; g++) {
        x[g] = fmin(r->space.hi[g], fmax(r->space.lo[g], from[g]));
        step[g] = fmax(1e-3 * (r->space.hi[g] - r->space.lo[g]), 1e-9);
    }
    nlopt_set_lower_bounds(opt, r->space.lo);
    nlopt_set_upper_bounds(opt, r->space.hi);
    nlopt_set_min_objective(opt, cobyla_cost, r);
    nlopt_add_inequality_constraint(opt, cobyla_violation, r, 0.0);
    nlopt_set_xtol_abs1(opt, SM_BOUNDARY_TOL);
    nlopt_set_initial_step(opt, step);
    nlopt_set_maxeval(opt, r->maxeval);
    r->opt = opt;
    nlopt_result res = nlopt_optimize(opt, x, &fval);
    r->opt = NULL;
    nlopt_destroy(opt);
    return res > 0 || res == NLOPT_ROUNDOFF_LIMITED || (res == NLOPT_FORCED_STOP && sm_deadline_passed(r->deadline));
}

/* ---- a6 alone: solver ga+nlopt ---- */

static double a6_cost(void *ctx, const double *x) { return sm_objective(ctx, x[0]); }

/* In a region of the map only its edge checks' samples count. */
static double a6_violation(void *ctx, const double *x)
{
    double g;
    if (!sm_map_violation(ctx, x[0], &g))
        g = sm_trajectory_violation(ctx, x[0]);
    return g;
}

static int a6_feasible(void *ctx, const double *x, long *evaluations)
{
    return sm_feasible(ctx, x[0], evaluations);
}

/* From a feasible a6, toward the unconstrained optimum. */
static void polish_toward(sm_refiner *r, double from, double target)
{
    if (from != target) {
        double x = sm_feasible_toward(r->ctx, from, target, &r->evaluations);
        sm_refiner_consider(r, &x);
    }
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
    double start = ga->best_x[0], other = start; /* set by other_side when it returns 1 */
    sm_refiner r = {.space = {1, {lo}, {hi}}, .cost = a6_cost, .violation = a6_violation,
                    .feasible = a6_feasible, .ctx = (void *)pb, .maxeval = REFINE_MAXEVAL,
                    .deadline = pb->deadline,
                    .have_best = ga->best.violations == 0, .best_x = {start},
                    .best_f = sm_objective(pb, start)};
    out->nlopt_ok = sm_refiner_cobyla(&r, &start);
    if (r.have_best) {
        double target = sm_theta_g_best_a6(pb->theta_i, pb->theta_f, lo, hi), from = r.best_x[0];
        polish_toward(&r, from, target);
        if (other_side(pb, ga, target, from, &other))
            polish_toward(&r, other, target);
    }
    out->feasible = r.have_best;
    out->a6 = r.have_best ? r.best_x[0] : start;
    out->evaluations = r.evaluations;
}
