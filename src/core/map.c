/* The map: what is proven about a6 for one request, built as the solvers ask.
 *
 * The redundancy depends on a6 linearly (b(r) + a6 w(r)), so a check
 * proven at one a6 with its bounds widened by how far it moves within rho
 * holds for every a6 of that ball (sm_sample_ball, sm_span_ball).  A check is a sample, or
 * with swept checks the motion from one sample to the next, both included.
 *
 * A region is an interval of a6 on which every check is covered by balls
 * (its core), so a candidate there is feasible without an evaluation.  It
 * grows from a feasible a6 outward, each check advancing ball by ball, the
 * least advanced first (a heap).  Where a check can no longer be proven
 * (SM_BOUNDARY_TOL, or a few halvings from what its clearances allow), its
 * own per-candidate test is galloped then bisected for the boundary: the
 * region's end.  Every other check advances to that end and, in the shadow
 * beyond it, a little further: there (the edge) only the stalled checks
 * can fail, and they alone are tested, which also gives the GA's count.
 *
 * Outside regions the per-candidate evaluation runs as before.  A cursor
 * crosses infeasible stretches for exact and the band: by the radius within
 * which the flagged sample stays flagged (sm_sample_blocked), or by the scan
 * resolution where that radius is smaller, which is where a feasible
 * stretch narrower than the resolution can be missed.  exact needs no
 * region: the boundary it finds is bisected on the check that flags it.
 *
 * The proofs are the arm's (sm_arm_model), and so is when they hold (its
 * map_applies): limits that act on unwrapped angles or on derivatives,
 * not on (r, redundancy) alone, are beyond them.  Where the map is off
 * every candidate is evaluated in full.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "arm.h"
#include "map.h"
#include "theta.h"

/* How far beyond a region's end, as a share of the a6 range, the checks
 * that did not stall there are proven too. */
#define SHADOW 0.0025
/* The first ball a check tries moves the redundancy by this much (radians). */
#define FIRST_SWING 0.25

int sm_map_check_count(const sm_problem *pb)
{
    return pb->swept ? pb->num_samples - 1 : pb->num_samples;
}

static int check_ball(const sm_problem *pb, int c, double a6, double rho)
{
    return pb->swept ? sm_span_ball(pb, c, a6, rho) : sm_sample_ball(pb, c, a6, rho);
}

static int check_holds(const sm_problem *pb, int c, double a6) { return check_ball(pb, c, a6, 0.0); }

/* The a6 weight |w(r)| at its largest over the check. */
static double check_weight(const sm_problem *pb, int c)
{
    double a = pb->r[c], b = pb->swept ? pb->r[c + 1] : a;
    return a <= 0.5 && b >= 0.5 ? 1.0 / 64.0 : fmax(fabs(sm_a6_weight(a)), fabs(sm_a6_weight(b)));
}

/* The largest ball about a6, at most guess, down to SM_BOUNDARY_TOL: its
 * radius, or 0. */
static double largest_ball(const sm_problem *pb, int c, double a6, double guess)
{
    return pb->swept ? sm_span_radius(pb, c, a6, guess) : sm_sample_radius(pb, c, a6, guess);
}

static double first_guess(const sm_problem *pb, int c)
{
    double weight = check_weight(pb, c), span = pb->map->hi - pb->map->lo;
    return weight > 0.0 ? fmin(span, FIRST_SWING / weight) : span;
}

/* ---- regions ---- */

static sm_map_region *region_at(const sm_map *map, double a6)
{
    int lo = 0, hi = map->num_regions - 1;
    while (lo <= hi) {
        int mid = (lo + hi) / 2;
        sm_map_region *r = &map->regions[mid];
        if (a6 < r->reach[0])
            hi = mid - 1;
        else if (a6 > r->reach[1])
            lo = mid + 1;
        else
            return r;
    }
    return NULL;
}

/* Whether every edge check of that side holds at a6. */
static int edge_holds(const sm_problem *pb, const sm_map_region *r, int side, double a6)
{
    for (int k = 0; k < r->num_edge[side]; k++)
        if (!check_holds(pb, r->edge_checks[side][k], a6))
            return 0;
    return 1;
}

/* The region a6 lies in (NULL: none) and, outside its core, the side of
 * the edge it is at (-1: in the core, where every check is proven). */
static const sm_map_region *region_side(const sm_problem *pb, double a6, int *side)
{
    const sm_map_region *r = pb->map ? region_at(pb->map, a6) : NULL;
    if (r)
        *side = a6 >= r->core[0] && a6 <= r->core[1] ? -1 : a6 > r->core[1];
    return r;
}

/* Feasible inside a region: in the core, or at an edge where the checks
 * that stalled hold. */
int sm_map_knows(const sm_problem *pb, double a6, int *feasible)
{
    int side;
    const sm_map_region *r = region_side(pb, a6, &side);
    if (!r)
        return 0;
    *feasible = side < 0 || edge_holds(pb, r, side, a6);
    return 1;
}

int sm_map_violation(const sm_problem *pb, double a6, double *violation)
{
    int side;
    const sm_map_region *r = region_side(pb, a6, &side);
    if (!r)
        return 0;
    *violation = 0.0;
    if (side < 0)
        return 1;
    for (int k = 0; k < r->num_edge[side]; k++)
        for (int e = 0; e <= pb->swept; e++)
            *violation = fmax(*violation, sm_sample_violation(pb, r->edge_checks[side][k] + e, a6));
    return 1;
}

/* In a region, only the edge checks can fail: the flagged samples are
 * theirs (with swept checks, a span's ends), and without one, the spans
 * that fail flag their first samples, one each. */
int sm_map_count(const sm_problem *pb, double a6, int *violations)
{
    int side;
    const sm_map_region *r = region_side(pb, a6, &side);
    if (!r)
        return 0;
    *violations = 0;
    if (side < 0)
        return 1;
    int n = r->num_edge[side], flagged[2 * SM_MAP_EDGE_CHECKS], count = 0;
    for (int k = 0; k < n; k++)
        for (int e = 0; e <= pb->swept; e++) {
            int i = r->edge_checks[side][k] + e, seen = 0;
            for (int j = 0; j < count; j++)
                seen |= flagged[j] == i;
            if (!seen && !sm_sample_ball(pb, i, a6, 0.0))
                flagged[count++] = i;
        }
    if (count || !pb->swept) {
        *violations = count;
        return 1;
    }
    for (int k = 0; k < n; k++)
        *violations += !check_holds(pb, r->edge_checks[side][k], a6);
    return 1;
}

static sm_map_region *insert_region(sm_map *map, const sm_map_region *r)
{
    if (map->num_regions == map->region_capacity) {
        int cap = map->region_capacity ? 2 * map->region_capacity : 16;
        sm_map_region *grown = realloc(map->regions, sizeof *grown * (size_t)cap);
        if (!grown)
            return NULL;
        map->regions = grown;
        map->region_capacity = cap;
    }
    int at = 0;
    while (at < map->num_regions && map->regions[at].reach[0] < r->reach[0])
        at++;
    memmove(&map->regions[at + 1], &map->regions[at], sizeof *r * (size_t)(map->num_regions - at));
    map->regions[at] = *r;
    map->num_regions++;
    return &map->regions[at];
}

/* ---- growing a region ---- */

/* A min-heap of checks by how far they have advanced (dir * cover). */
typedef struct {
    int *at, count;
    double *cover;
    double dir;
} check_heap;

static int heap_less(const check_heap *h, int i, int j)
{
    return h->dir * h->cover[h->at[i]] < h->dir * h->cover[h->at[j]];
}

static void heap_down(check_heap *h, int i)
{
    for (;;) {
        int c = 2 * i + 1;
        if (c >= h->count)
            return;
        if (c + 1 < h->count && heap_less(h, c + 1, c))
            c++;
        if (!heap_less(h, c, i))
            return;
        int t = h->at[i];
        h->at[i] = h->at[c];
        h->at[c] = t;
        i = c;
    }
}

static void heap_pop(check_heap *h)
{
    h->at[0] = h->at[--h->count];
    heap_down(h, 0);
}

/* Where check c, holding at `from`, first fails going dir (not past
 * limit): the last a6 at which it holds, to SM_BOUNDARY_TOL, and *failed
 * set when it does fail before limit.  Its own test at points step (its
 * last ball's radius), twice that, ... on, at most the scan resolution
 * apart, then bisected: a failing stretch narrower than the resolution can
 * be stepped over, as the per-candidate search could. */
static double check_boundary(const sm_problem *pb, int c, double from, double dir, double limit, double step,
                             int *failed, long *evaluations)
{
    double good = from;
    step = fmin(fmax(step, SM_BOUNDARY_TOL), pb->map->resolution);
    *failed = 0;
    for (;;) {
        double y = good + dir * step;
        if (dir * (y - limit) >= 0.0)
            y = limit;
        (*evaluations)++;
        if (!check_holds(pb, c, y)) {
            while (fabs(y - good) > SM_BOUNDARY_TOL) {
                double mid = 0.5 * (good + y);
                if (mid == good || mid == y)
                    break;
                (*evaluations)++;
                if (check_holds(pb, c, mid))
                    good = mid;
                else
                    y = mid;
            }
            *failed = 1;
            return good;
        }
        good = y;
        if (y == limit)
            return good;
        step = fmin(2.0 * step, pb->map->resolution);
    }
}

/* Advances the checks in the heap until they all cover target, or one
 * stalls: it is popped, and returned (-1 when none stalled). */
static int advance(const sm_problem *pb, check_heap *h, double target)
{
    sm_map *map = pb->map;
    while (h->count && h->dir * (h->cover[h->at[0]] - target) < 0.0) {
        int c = h->at[0];
        double rho = largest_ball(pb, c, h->cover[c],
                                  fmin(2.0 * map->radius[c], fabs(target - h->cover[c]) + SM_BOUNDARY_TOL));
        if (rho == 0.0) {
            heap_pop(h);
            return c;
        }
        h->cover[c] += h->dir * rho;
        map->radius[c] = rho;
        heap_down(h, 0);
    }
    return -1;
}

/* A stalled check on that side is tested at the edge, if it has to be
 * (its cover short of end) and there is room; else end moves back to its
 * cover.  Returns end. */
static double keep_at_edge(sm_map_region *r, int side, const double *cover, double dir, int c, double end)
{
    if (dir * (cover[c] - end) >= 0.0)
        return end;
    if (r->num_edge[side] < SM_MAP_EDGE_CHECKS) {
        r->edge_checks[side][r->num_edge[side]++] = c;
        return end;
    }
    r->bounded[side] = 0;
    return cover[c];
}

/* Advances every check from its cover in direction side (0: down, 1: up)
 * until all of them reach the region's end: the limit, or the boundary of
 * a check that stalls (bounded then, if every edge check holds there).
 * Then, in the shadow beyond the end, those that did not stall a little
 * further (SHADOW of the range), so that there the edge checks alone
 * settle a candidate; the shadow stops short of the cover of any stalled
 * check that is not among them.  Fills that side of r. */
static void grow_side(const sm_problem *pb, sm_map_region *r, int side, double limit, long *evaluations)
{
    sm_map *map = pb->map;
    double dir = side ? 1.0 : -1.0, *cover = side ? map->cover_hi : map->cover_lo;
    check_heap h = {map->heap, map->checks, cover, dir};
    for (int c = 0; c < map->checks; c++)
        h.at[c] = c;
    for (int i = h.count / 2 - 1; i >= 0; i--)
        heap_down(&h, i);
    double end = limit;
    int stalled = 0, failed;
    r->num_edge[side] = 0;
    r->bounded[side] = 0;
    for (int c; (c = advance(pb, &h, end)) >= 0;) {
        map->stalled[stalled++] = c;
        double b = check_boundary(pb, c, cover[c], dir, end, map->radius[c], &failed, evaluations);
        if (dir * (b - end) < 0.0) {
            end = b;
            r->bounded[side] = failed;
        }
        end = keep_at_edge(r, side, cover, dir, c, end);
    }
    r->bounded[side] &= edge_holds(pb, r, side, end); /* an end that moved back, tested at its new place */
    double core = end, shadow = end + dir * SHADOW * (map->hi - map->lo);
    for (int c = 0; c < map->checks; c++)
        core = dir * (cover[c] - core) < 0.0 ? cover[c] : core;
    if (dir * (shadow - limit) > 0.0 || r->num_edge[side] == 0)
        shadow = r->num_edge[side] ? limit : end;
    for (int k = 0; k < stalled; k++) { /* proven no further than their covers */
        int c = map->stalled[k], edge = 0;
        for (int e = 0; e < r->num_edge[side]; e++)
            edge |= r->edge_checks[side][e] == c;
        if (!edge && dir * (cover[c] - shadow) < 0.0)
            shadow = cover[c];
    }
    int c = advance(pb, &h, shadow);
    r->core[side] = core;
    r->end[side] = end;
    r->reach[side] = c >= 0 && dir * (cover[c] - shadow) < 0.0 ? cover[c] : shadow;
}

/* The region about a feasible a6 (NULL when out of memory), up to its
 * neighbours and the range. */
static const sm_map_region *grow(const sm_problem *pb, double a6, long *evaluations)
{
    sm_map *map = pb->map;
    double limit[2] = {map->lo, map->hi};
    for (int k = 0; k < map->num_regions; k++) {
        const sm_map_region *n = &map->regions[k];
        if (n->reach[1] < a6)
            limit[0] = fmax(limit[0], n->reach[1]);
        else if (n->reach[0] > a6)
            limit[1] = fmin(limit[1], n->reach[0]);
    }
    for (int c = 0; c < map->checks; c++) { /* one that cannot be proven at a6 stalls at once */
        double rho = largest_ball(pb, c, a6, first_guess(pb, c));
        map->radius[c] = rho;
        map->cover_lo[c] = a6 - rho;
        map->cover_hi[c] = a6 + rho;
    }
    sm_map_region r;
    memset(&r, 0, sizeof r);
    memcpy(map->seed_radius, map->radius, sizeof(double) * (size_t)map->checks);
    for (int side = 0; side < 2; side++) {
        memcpy(map->radius, map->seed_radius, sizeof(double) * (size_t)map->checks);
        grow_side(pb, &r, side, limit[side], evaluations);
    }
    return insert_region(map, &r);
}

/* ---- what the solvers call ---- */

int sm_map_feasible(const sm_problem *pb, double a6, long *evaluations)
{
    int feasible;
    (*evaluations)++;
    if (sm_map_knows(pb, a6, &feasible))
        return feasible;
    if (sm_trajectory_evaluate(pb, a6, NULL, 0, NULL) != 0)
        return 0;
    if (pb->map)
        grow(pb, a6, evaluations);
    return 1;
}

int sm_map_test(const sm_problem *pb, double a6, long *evaluations)
{
    int feasible;
    (*evaluations)++;
    if (sm_map_knows(pb, a6, &feasible))
        return feasible;
    return sm_trajectory_evaluate(pb, a6, NULL, 0, NULL) == 0;
}

void sm_map_note_feasible(const sm_problem *pb, double a6)
{
    int known;
    long evaluations = 0; /* the GA counts its candidates itself */
    if (pb->map && !sm_map_knows(pb, a6, &known))
        grow(pb, a6, &evaluations);
}

/* The largest radius within which what flags a6 near sample i stays: the
 * samples of the flagged check and its neighbours. */
static double blocked_radius(const sm_problem *pb, double a6)
{
    int n = pb->num_samples, at = *pb->probe_start;
    double rho = 0.0;
    for (int i = at - 1; i <= at + 2; i++)
        if (i >= 0 && i < n)
            rho = fmax(rho, sm_sample_blocked(pb, i, a6));
    return rho;
}

void sm_cursor_init(sm_cursor *cur, double start, double limit)
{
    cur->x = start;
    cur->start = start;
    cur->limit = limit;
    cur->dir = limit >= start ? 1.0 : -1.0;
    cur->prev = start;
    cur->found = cur->done = 0;
}

/* The check that flags a6, which the per-candidate probe just found
 * infeasible (its flagged sample is in probe_start): -1 if none does. */
static int flagged_check(const sm_problem *pb, double a6)
{
    int at = *pb->probe_start, last = sm_map_check_count(pb) - 1;
    for (int c = at; c >= at - 1 && c >= 0; c--) /* a sample's own flags are both its spans' */
        if (c <= last && !check_holds(pb, c, a6))
            return c;
    return -1;
}

/* The feasible a6 nearest bad, good being feasible and bad not: the
 * check that flags bad is bisected alone to where it holds, and that point
 * tested in full; if another check flags it, that one next, and so on. */
static double nearest_feasible(const sm_problem *pb, double good, double bad, long *evaluations)
{
    for (int c; (c = flagged_check(pb, bad)) >= 0;) {
        double holds = good;
        while (fabs(holds - bad) > SM_BOUNDARY_TOL) {
            double mid = 0.5 * (holds + bad);
            if (mid == holds || mid == bad)
                break;
            (*evaluations)++;
            if (check_holds(pb, c, mid))
                holds = mid;
            else
                bad = mid;
        }
        (*evaluations)++;
        if (sm_trajectory_evaluate(pb, holds, NULL, 0, NULL) == 0)
            return holds;
        bad = holds;
    }
    return sm_bisect_boundary(pb, good, bad, evaluations);
}

/* The region in whose feasible part [end[0], end[1]] a6 lies, if any. */
static const sm_map_region *run_at(const sm_problem *pb, double a6)
{
    const sm_map_region *r = pb->map ? region_at(pb->map, a6) : NULL;
    return r && a6 >= r->end[0] && a6 <= r->end[1] ? r : NULL;
}

/* The feasible a6 nearest the cursor's start, x being feasible and the
 * cursor's last point not: the end of x's region toward that point when
 * that end is a boundary between the two, else the nearest feasible a6
 * after that point. */
static double near_end(const sm_problem *pb, sm_cursor *cur, long *evaluations)
{
    if (cur->x == cur->start)
        return cur->x;
    const sm_map_region *r = run_at(pb, cur->x);
    int side = cur->dir > 0 ? 0 : 1;
    if (r && r->bounded[side] && cur->dir * (r->end[side] - cur->prev) > 0.0)
        return r->end[side];
    if (!pb->map)
        return sm_bisect_boundary(pb, cur->x, cur->prev, evaluations);
    sm_trajectory_evaluate(pb, cur->prev, NULL, 0, NULL); /* for its flagged sample */
    return nearest_feasible(pb, cur->x, cur->prev, evaluations);
}

void sm_cursor_skip(const sm_problem *pb, sm_cursor *cur, double resolution)
{
    if (cur->x == cur->limit) {
        cur->done = 1;
        return;
    }
    double step = pb->map ? fmax(resolution, blocked_radius(pb, cur->x)) : resolution;
    cur->prev = cur->x;
    cur->x += cur->dir * step;
    if (cur->dir * (cur->x - cur->limit) > 0.0)
        cur->x = cur->limit;
}

void sm_cursor_step(const sm_problem *pb, sm_cursor *cur, double resolution, long *evaluations)
{
    if (cur->done)
        return;
    if (sm_map_test(pb, cur->x, evaluations)) {
        cur->boundary = near_end(pb, cur, evaluations);
        cur->found = cur->done = 1;
        return;
    }
    sm_cursor_skip(pb, cur, resolution);
}

int sm_map_run_end(const sm_problem *pb, double a6, double *end)
{
    const sm_map_region *r = run_at(pb, a6);
    if (!r)
        return 0;
    *end = r->end[1];
    return r->bounded[1] || r->end[1] == pb->map->hi ? 1 : -1;
}

int sm_map_reset(sm_map *map, const sm_problem *pb, double lo, double hi, double resolution)
{
    map->resolution = resolution;
    map->num_regions = 0;
    map->lo = lo;
    map->hi = hi;
    map->checks = sm_map_check_count(pb);
    return pb->model->map_applies(pb);
}

/* ---- feasibility of one a6, through the map ---- */

int sm_feasible(const sm_problem *pb, double a6, long *evaluations)
{
    return sm_map_feasible(pb, a6, evaluations);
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

double sm_feasible_toward(const sm_problem *pb, double from, double target, long *evaluations)
{
    if (sm_feasible(pb, target, evaluations))
        return target;
    return sm_bisect_boundary(pb, from, target, evaluations);
}
