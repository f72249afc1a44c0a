/* The exact solver and the feasible band, both built on the objective's
 * convexity: the optimum is the unconstrained minimiser a* when feasible,
 * else the feasible point nearest a* on one side or the other, which is a
 * boundary of the feasible set.  At the deadline the solver stops with the
 * best it has found (the unconstrained optimum when nothing feasible yet).
 *
 * Where to look: outward from a*, each step past what the map proves
 * infeasible and at least the request's scan resolution (map.c's cursor),
 * then bisection of the boundary to SM_BOUNDARY_TOL.  A feasible interval
 * narrower than the resolution, where the map proves nothing, can fall
 * between two steps and be missed; that is the price of a bounded number
 * of evaluations, and the resolution is the caller's to set. */
#include <math.h>

#include "arm.h"
#include "deadline.h"
#include "exact.h"
#include "map.h"
#include "theta.h"

/* Both sides walk outward together, always the one whose next point has
 * the lower objective.  Since the objective grows outward on each side, a
 * side's boundary, wherever it lies beyond that point, cannot beat a
 * boundary already found once that point's objective does not: the side is
 * then closed. */
void sm_exact_minimize(const sm_problem *pb, double lo, double hi, double resolution,
                       sm_exact_outcome *out)
{
    out->evaluations = 0;
    double best = sm_theta_g_best_a6(pb->theta_i, pb->theta_f, lo, hi);
    out->unconstrained = best;
    out->a6 = best;
    out->feasible = sm_map_test(pb, best, &out->evaluations); /* no region: nothing else is asked */
    if (out->feasible)
        return;
    sm_cursor sides[2];
    sm_cursor_init(&sides[0], best, lo);
    sm_cursor_init(&sides[1], best, hi);
    sm_cursor_skip(pb, &sides[0], resolution); /* best is infeasible: start one step out */
    sm_cursor_skip(pb, &sides[1], resolution);
    double found_f = INFINITY;
    for (;;) {
        double frontier[2];
        for (int k = 0; k < 2; k++) {
            /* the last point found infeasible: a boundary beyond it, before
             * the next point, may still win */
            frontier[k] = sm_objective(pb, sides[k].prev);
            if (sides[k].found && sm_objective(pb, sides[k].boundary) < found_f) {
                found_f = sm_objective(pb, sides[k].boundary);
                out->a6 = sides[k].boundary;
                out->feasible = 1;
            }
            if (sides[k].found || frontier[k] >= found_f)
                sides[k].done = 1;
        }
        if ((sides[0].done && sides[1].done) || sm_deadline_passed(pb->deadline))
            return;
        int k = sides[0].done || (!sides[1].done && frontier[1] < frontier[0]);
        sm_cursor_step(pb, &sides[k], resolution, &out->evaluations);
    }
}

/* The end of the feasible run that x starts (x feasible): its region's far
 * end when that is a boundary; else grid points of the given resolution on
 * from the last a6 known feasible, while feasible, the last gap bisected. */
static double run_end(const sm_problem *pb, double x, double hi, double resolution, long *evaluations)
{
    for (;;) {
        double end;
        int known = sm_map_run_end(pb, x, &end);
        if (known > 0)
            return end;
        if (known < 0)
            x = end;
        double next = fmin(hi, x + resolution);
        if (next == x)
            return x;
        if (!sm_feasible(pb, next, evaluations))
            return sm_bisect_boundary(pb, x, next, evaluations);
        x = next;
        if (sm_deadline_passed(pb->deadline))
            return x;
    }
}

/* Walks lo to hi: each feasible run starts at the feasible a6 nearest the
 * last infeasible one (a cursor), ends where run_end says, and the walk
 * goes on just past it; a run that starts where the last one ended, to
 * the bisection's tolerance, continues it. */
int sm_feasible_band(const sm_problem *pb, double lo, double hi, double resolution,
                     sm_interval *intervals, int max_intervals, long *evaluations, int *truncated)
{
    int count = 0;
    double x = lo;
    *truncated = 0;
    for (;;) {
        sm_cursor cur;
        sm_cursor_init(&cur, x, hi);
        while (!cur.done && !sm_deadline_passed(pb->deadline))
            sm_cursor_step(pb, &cur, resolution, evaluations);
        if (!cur.found || sm_deadline_passed(pb->deadline))
            return count;
        double start = cur.boundary, end = run_end(pb, cur.x, hi, resolution, evaluations);
        if (count && start - intervals[count - 1].hi <= 2.0 * SM_BOUNDARY_TOL) {
            intervals[count - 1].hi = end;
        } else if (count == max_intervals) {
            *truncated = 1;
            return count;
        } else {
            intervals[count++] = (sm_interval){start, end};
        }
        if (end >= hi)
            return count;
        x = fmin(hi, end + (pb->map ? SM_BOUNDARY_TOL : resolution));
    }
}
