/* What every arm's repairs share (repair.c drives them, the arms' own
 * files try them): the search over the ends and a6 within the ends'
 * intervals, a self-motion's timing and how it joins the plan, the turns
 * a relabelling tries, and the words for intervals, self-motions and the
 * "no repair found" ending.  It knows no arm: an arm hands it its end
 * intervals and a callback that puts ends into a problem. */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "arm.h"
#include "core.h"
#include "deadline.h"
#include "ga.h"
#include "map.h"
#include "planner.h"
#include "refine.h"
#include "repair.h"
#include "rng.h"
#include "theta.h"

#define SNAP_SLACK 1e-9    /* an end that need not move is not moved */
#define REFINE_MAXEVAL 300 /* COBYLA over three genes, per start: more than a6 alone needs */
#define REFINE_STARTS 4
#define SEARCH_RUNS 3 /* GA runs over (θi, θf, a6): one finds the feasible set too rarely */
#define MIN_SEGMENT_SHARE 0.1
#define MIN_SEGMENT_SAMPLES 11

/* ---- the search over (θi, θf, a6) ---- */

typedef struct {
    sm_problem work; /* the request's problem with the candidate's ends */
    sm_end_interval ends[2];
    sm_set_ends_fn set_ends_of;
    void *ends_ctx;
    double a6_lo, a6_hi;
    long evaluations; /* the GA's and the polish's; ref counts its own */
    sm_refiner ref;   /* and holds the best feasible (θi, θf, a6) */
} search;

/* x = (θi, θf, a6): the arm puts the ends into the work problem as its
 * final plan will take them, so that the bits match. */
static void set_ends(search *s, const double *x) { s->set_ends_of(s->ends_ctx, &s->work, x); }

/* The arc length of the path's redundancy plus what it turns at the ends. */
static double total_cost(const search *s, double a6)
{
    return sm_objective(&s->work, a6) + fabs(s->work.theta_i - s->ends[0].theta0) +
           fabs(s->work.theta_f - s->ends[1].theta0);
}

static void search_cost(void *ctx, const double *x, const sm_cost *bar, sm_cost *cost)
{
    search *s = ctx;
    set_ends(s, x);
    cost->objective = total_cost(s, x[2]);
    int give_up_after = sm_give_up_after(bar, cost->objective);
    cost->violations = give_up_after < 0 ? 0 : sm_trajectory_evaluate(&s->work, x[2], NULL, give_up_after, NULL);
}

/* The refinement engine's three callbacks. */
static double ends_cost(void *ctx, const double *x)
{
    search *s = ctx;
    set_ends(s, x);
    return total_cost(s, x[2]);
}

static double ends_violation(void *ctx, const double *x)
{
    search *s = ctx;
    set_ends(s, x);
    return sm_trajectory_violation(&s->work, x[2]);
}

static int ends_feasible(void *ctx, const double *x, long *evaluations)
{
    search *s = ctx;
    set_ends(s, x);
    return sm_feasible(&s->work, x[2], evaluations);
}

/* For fixed ends the cost is convex in a6: from a feasible x, toward the
 * unconstrained optimum as far as feasibility allows. */
static void polish_a6(search *s, double *x)
{
    set_ends(s, x);
    double target = sm_theta_g_best_a6(s->work.theta_i, s->work.theta_f, s->a6_lo, s->a6_hi);
    if (target != x[2])
        x[2] = sm_feasible_toward(&s->work, x[2], target, &s->evaluations);
}

/* An end that has moved a hair is put back when that costs nothing: no
 * self-motion beats a tiny one. */
static void snap_ends(search *s)
{
    for (int e = 0; e < 2; e++) {
        double x[3];
        memcpy(x, s->ref.best_x, sizeof x);
        x[e] = s->ends[e].theta0;
        if (x[e] == s->ref.best_x[e] || !ends_feasible(s, x, &s->evaluations))
            continue;
        polish_a6(s, x);
        double f = ends_cost(s, x);
        if (f <= s->ref.best_f + SNAP_SLACK) {
            memcpy(s->ref.best_x, x, sizeof x);
            s->ref.best_f = f;
        }
    }
}

/* One GA run over the space, then COBYLA from each of its best few
 * finalists: the feasible set is rarely convex here. */
static void search_run(sm_planner *pl, const sm_ga_params *params, search *s, sm_cost *ga_best)
{
    sm_ga_outcome ga;
    sm_progress_fn progress;
    void *progress_ctx;
    sm_planner_progress(pl, &progress, &progress_ctx);
    if (sm_ga_minimize(params, &s->ref.space, search_cost, s, s->work.deadline, progress, progress_ctx, &ga) !=
        SM_OK)
        return;
    s->evaluations += ga.evaluations;
    if (sm_cost_better(&ga.best, ga_best))
        *ga_best = ga.best;
    for (int i = 0, starts = 0; i < ga.finalists && starts < REFINE_STARTS; i++) {
        if (i > 0 && ga.finalist_violations[i] != 0)
            continue;
        if (ga.finalist_violations[i] == 0)
            sm_refiner_consider(&s->ref, ga.finalist_x[i]);
        sm_refiner_cobyla(&s->ref, ga.finalist_x[i]);
        starts++;
    }
}

/* The best feasible (θi, θf, a6) within the two intervals, if any, from
 * SEARCH_RUNS GA runs with seeds drawn from the request's. */
static int search_ends(sm_planner *pl, const sm_request *req, const sm_problem *pb, search *s,
                       sm_cost *ga_best)
{
    sm_ga_space sp = {3, {s->ends[0].lo, s->ends[1].lo, req->ga.a6_min}, {s->ends[0].hi, s->ends[1].hi, req->ga.a6_max}};
    sm_ga_params params = req->ga;
    sm_rng seeds;
    sm_rng_seed(&seeds, req->ga.seed);
    s->work = *pb;
    s->work.map = NULL; /* what pb's map proves holds for pb's own ends only */
    s->a6_lo = req->ga.a6_min;
    s->a6_hi = req->ga.a6_max;
    s->ref = (sm_refiner){.space = sp, .cost = ends_cost, .violation = ends_violation,
                          .feasible = ends_feasible, .ctx = s, .maxeval = REFINE_MAXEVAL,
                          .deadline = s->work.deadline};
    ga_best->violations = INT32_MAX;
    ga_best->objective = INFINITY;
    for (int run = 0; run < SEARCH_RUNS && !sm_deadline_passed(s->work.deadline); run++) {
        params.seed = run == 0 ? req->ga.seed : sm_rng_next(&seeds) >> 11;
        search_run(pl, &params, s, ga_best);
    }
    if (!s->ref.have_best)
        return 0;
    polish_a6(s, s->ref.best_x);
    s->ref.best_f = ends_cost(s, s->ref.best_x);
    snap_ends(s);
    return 1;
}

int sm_repair_search_ends(sm_planner *pl, const sm_request *req, const sm_problem *pb,
                          const sm_end_interval ends[2], sm_set_ends_fn set_ends_of, void *ctx, double best_x[3],
                          sm_cost *ga_best, long *evaluations)
{
    search *s = calloc(1, sizeof *s);
    if (!s)
        return -1;
    memcpy(s->ends, ends, sizeof s->ends);
    s->set_ends_of = set_ends_of;
    s->ends_ctx = ctx;
    int found = search_ends(pl, req, pb, s, ga_best);
    *evaluations += s->evaluations + s->ref.evaluations;
    if (found)
        memcpy(best_x, s->ref.best_x, 3 * sizeof *best_x);
    free(s);
    return found;
}

/* ---- segments and results ---- */

/* The self-motion from q_from to q_to holding `at`: a path of one point
 * with a6 = 0, so θg follows the same smooth profile, zero rates at both
 * ends, timed by sm_repair_segment_timing. */
void sm_repair_segment_timing(const sm_request *base, double turn, double min_duration, sm_request *r)
{
    r->duration = fmax(base->duration * fmax(MIN_SEGMENT_SHARE, turn / SM_PI), min_duration);
    double n = ceil((base->num_samples - 1) * r->duration / base->duration) + 1.0;
    r->num_samples = n < MIN_SEGMENT_SAMPLES ? MIN_SEGMENT_SAMPLES : n > SM_MAX_SAMPLES ? SM_MAX_SAMPLES : (int)n;
    r->feasible_intervals = 0;
    r->repair = 0;
    r->ga.population = 2; /* nothing is searched: keeps the work estimate small */
    r->ga.generations = 1;
}

static void shift_times(sm_sample *s, int n, double dt)
{
    for (int i = 0; i < n; i++)
        s[i].t += dt;
}

/* Moves seg's samples into res beside the path, on one clock: before its
 * pre-samples (at B0) or after its post-samples (at Bn).  crossing: the
 * elbow changes branch where the two meet, which is flagged SINGULAR on the
 * sample before (a sample's flags cover the motion to the next).  0 when
 * out of memory. */
int sm_repair_attach(sm_result *res, sm_result *seg, int before, int crossing)
{
    int n = seg->num_samples, m = before ? res->num_pre_samples : res->num_post_samples;
    sm_sample *old = before ? res->pre_samples : res->post_samples, *junction;
    sm_sample *all = malloc(sizeof *all * (size_t)(n + m));
    if (!all)
        return 0;
    if (before) {
        shift_times(seg->samples, n, (m ? old[0].t : 0.0) - seg->samples[n - 1].t);
        memcpy(all, seg->samples, sizeof *all * (size_t)n);
        if (m) /* memcpy from NULL is undefined, even for no bytes */
            memcpy(all + n, old, sizeof *all * (size_t)m);
        junction = &all[n - 1];
        res->pre_samples = all;
        res->num_pre_samples = n + m;
    } else {
        junction = m ? &all[m - 1] : &res->samples[res->num_samples - 1];
        shift_times(seg->samples, n, (m ? old[m - 1] : *junction).t);
        if (m)
            memcpy(all, old, sizeof *all * (size_t)m);
        memcpy(all + m, seg->samples, sizeof *all * (size_t)n);
        res->post_samples = all;
        res->num_post_samples = n + m;
    }
    free(old);
    res->flags |= seg->flags;
    res->violations += seg->violations;
    res->evaluations += seg->evaluations;
    if (crossing) {
        res->violations += junction->flags == 0;
        junction->flags |= SM_FLAG_SINGULAR;
        res->flags |= SM_FLAG_SINGULAR;
    }
    return 1;
}

void sm_repair_describe_self_motion(sm_result *res, const char *redundancy)
{
    char *buf = res->message;
    size_t len = sizeof res->message, used = (size_t)snprintf(buf, len, "repaired by self-motion:");
    if (res->num_pre_samples) {
        const sm_sample *a = &res->pre_samples[0], *b = &res->pre_samples[res->num_pre_samples - 1];
        used += (size_t)snprintf(buf + used, len - used,
                                 " first %s turns from %.6g to %.6g at B0 (pre_samples, %.3g s);", redundancy,
                                 a->theta_g, b->theta_g, b->t - a->t);
    }
    if (res->num_post_samples && used < len) {
        const sm_sample *a = &res->post_samples[0], *b = &res->post_samples[res->num_post_samples - 1];
        used += (size_t)snprintf(buf + used, len - used,
                                 " last it turns from %.6g to %.6g at Bn (post_samples, %.3g s);",
                                 a->theta_g, b->theta_g, b->t - a->t);
    }
    if (used < len)
        snprintf(buf + used, len - used, " the path runs with a6 = %.9g, arc length %.7g",
                 res->a6, res->objective);
}

/* ---- what is said ---- */

void sm_repair_label_turns(double d, int turns[SM_LABEL_TURNS])
{
    static const int tried[SM_LABEL_TURNS] = {1, -1, 2, -2};
    memcpy(turns, tried, sizeof tried);
    for (int a = 1; a < SM_LABEL_TURNS; a++) /* insertion sort on the sweep */
        for (int b = a; b > 0 && fabs(d + SM_TWO_PI * turns[b]) < fabs(d + SM_TWO_PI * turns[b - 1]); b--) {
            int t = turns[b];
            turns[b] = turns[b - 1];
            turns[b - 1] = t;
        }
}

void sm_end_interval_describe(const sm_end_interval *e, const char *point, const char *redundancy,
                              const char *uncut, char *buf, size_t len)
{
    char lo[96], hi[96]; /* every flag's name, joined */
    sm_flag_names(e->cut_lo, lo, sizeof lo);
    sm_flag_names(e->cut_hi, hi, sizeof hi);
    snprintf(buf, len, "at %s %s can turn within [%.6g, %.6g] (%s below, %s above)", point, redundancy,
             e->lo, e->hi, e->cut_lo ? lo : uncut, e->cut_hi ? hi : uncut);
}

void sm_repair_none_found(sm_result *res, char *why)
{
    size_t used = strlen(res->message), n = strlen(why);
    if (n >= 2)
        why[n - 2] = '\0'; /* the last reason's "; " */
    if (used + 2 < sizeof res->message)
        snprintf(res->message + used, sizeof res->message - used, "; no repair found: %s", why);
}
