/* The exact solver and the feasible band, both built on the objective's
 * convexity: the optimum is the unconstrained minimiser a* when feasible,
 * else the feasible point nearest a* on one side or the other, which is a
 * boundary of the feasible set.
 *
 * Where to look: outward from a*, on a grid of the request's scan
 * resolution, then bisection of each boundary to SM_BOUNDARY_TOL.  A feasible
 * interval narrower than the resolution can fall between two grid points and
 * be missed; that is the price of a bounded number of evaluations, and the
 * resolution is the caller's to set. */
#include <math.h>

#include "sm_internal.h"

int sm_feasible(const sm_problem *pb, double a6, long *evaluations)
{
    (*evaluations)++;
    return sm_trajectory_evaluate(pb, a6, NULL, 0, NULL) == 0;
}

double sm_bisect_boundary(const sm_problem *pb, double good, double bad, long *evaluations)
{
    while (fabs(good - bad) > SM_BOUNDARY_TOL) {
        double mid = 0.5 * (good + bad);
        if (mid == good || mid == bad)
            break;
        if (sm_feasible(pb, mid, evaluations))
            good = mid;
        else
            bad = mid;
    }
    return good;
}

/* One direction of the outward search: grid points start + dir k step,
 * the last one clamped to the limit. */
typedef struct {
    double start, limit, dir, step, prev;
    long k;
    int open;
} side;

static side make_side(double start, double limit, double step)
{
    side s = {start, limit, limit > start ? 1.0 : -1.0, step, start, 0, limit != start};
    return s;
}

static double next_point(const side *s)
{
    double x = s->start + s->dir * s->step * (double)(s->k + 1);
    return s->dir > 0 ? fmin(x, s->limit) : fmax(x, s->limit);
}

/* Both sides advance together, always the one whose last infeasible point
 * has the lower objective.  Since the objective grows outward on each side,
 * a side's boundary, wherever it lies beyond that point, cannot beat a
 * boundary already found once that point's objective does not: the side is
 * then closed. */
void sm_exact_minimize(const sm_problem *pb, double lo, double hi, double resolution,
                       sm_exact_outcome *out)
{
    out->evaluations = 0;
    double best = sm_theta_g_best_a6(pb->theta_i, pb->theta_f, lo, hi);
    out->unconstrained = best;
    out->a6 = best;
    out->feasible = sm_feasible(pb, best, &out->evaluations);
    if (out->feasible)
        return;
    side sides[2] = {make_side(best, lo, resolution), make_side(best, hi, resolution)};
    double found_f = INFINITY, frontier[2] = {sm_objective(pb, best), sm_objective(pb, best)};
    for (;;) {
        for (int k = 0; k < 2; k++)
            if (frontier[k] >= found_f)
                sides[k].open = 0;
        if (!sides[0].open && !sides[1].open)
            return;
        int k = !sides[0].open || (sides[1].open && frontier[1] < frontier[0]);
        side *s = &sides[k];
        double x = next_point(s);
        s->k++;
        if (sm_feasible(pb, x, &out->evaluations)) {
            double b = sm_bisect_boundary(pb, x, s->prev, &out->evaluations), fb = sm_objective(pb, b);
            if (fb < found_f) {
                found_f = fb;
                out->a6 = b;
                out->feasible = 1;
            }
            s->open = 0;
        } else {
            s->prev = x;
            frontier[k] = sm_objective(pb, x);
            s->open = x != s->limit;
        }
    }
}

/* Grid points lo, lo + step, ..., hi; every run of feasible ones becomes an
 * interval whose ends are bisected against their infeasible neighbours. */
int sm_feasible_band(const sm_problem *pb, double lo, double hi, double resolution,
                     sm_interval *intervals, int max_intervals, long *evaluations, int *truncated)
{
    long steps = (long)ceil((hi - lo) / resolution);
    int count = 0, in_run = 0;
    double prev = lo;
    *truncated = 0;
    for (long k = 0; k <= steps; k++) {
        double x = k == steps ? hi : lo + resolution * (double)k;
        int ok = sm_feasible(pb, x, evaluations);
        if (ok && !in_run) {
            if (count == max_intervals) {
                *truncated = 1;
                break;
            }
            intervals[count].lo = k == 0 ? x : sm_bisect_boundary(pb, x, prev, evaluations);
            in_run = 1;
        } else if (!ok && in_run) {
            intervals[count++].hi = sm_bisect_boundary(pb, prev, x, evaluations);
            in_run = 0;
        }
        prev = x;
    }
    if (in_run)
        intervals[count++].hi = hi;
    return count;
}
