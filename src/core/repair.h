/* Repairs: the driver (repair.c) and what every arm's repairs share
 * (repair_search.c). */
#ifndef SM_REPAIR_H
#define SM_REPAIR_H

#include <selfmotion/selfmotion.h>

#include "arm.h"
#include "ga.h"

/* What every arm's repairs share (repair_search.c). */

/* The interval [lo, hi] about theta0 that an end's redundancy can turn
 * through while the arm holds the path's end point. */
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

/* sm_planner_solve for a request with repair set: the plain plan, and when
 * that is infeasible the repairs of sm_repair_kind in turn.  It plans only
 * through sm_planner_solve_plain and sm_planner_evaluate. */
sm_status sm_repair_solve(sm_planner *planner, const sm_request *req, sm_result *res);

#endif /* SM_REPAIR_H */
