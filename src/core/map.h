/* What is proven about a6 for one request, and the feasibility tests
 * through it (map.c). */
#ifndef SM_MAP_H
#define SM_MAP_H

#include "arm.h"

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
 * apply (the arm's map_applies). */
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

#endif /* SM_MAP_H */
