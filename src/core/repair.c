/* Repair by self-motion: the paper's remedy when the start and goal angles
 * make the path infeasible.  Tried in turn, once the plan as requested is
 * infeasible:
 *
 * 1. Labels.  Without joint limits every joint turns freely, so q and
 *    q + 2πk are one pose, and another count of whole turns in θf - θi
 *    costs no extra motion.
 * 2. Self-motion.  The orientations θg at which the arm holds B0 (Bn) clear
 *    of obstacles, within reach and limits, form an interval around the
 *    requested one; a scan finds it.  The GA searches (θi, θf, a6) over the
 *    two intervals and a6's range for the least arc length plus the θg
 *    turned at the ends, COBYLA refines that, and the two self-motions are
 *    planned as paths of their own: a fixed point and a6 = 0, the same
 *    smooth profile, checked like any plan.
 * 3. The other elbow branch.  The branch cannot change without passing
 *    through s2 = 0, which only an interval's end cut by reach touches.  When
 *    the path is feasible on the other branch from there, that plan is
 *    reported with the crossing flagged SINGULAR, and not applied.
 *
 * The planning core does the work: every plan here is an
 * sm_planner_solve_plain or sm_planner_evaluate of a request derived from
 * the caller's, on the caller's planner.  What the scans and the search read
 * (the request's problem: arm, branch, obstacles) is set up once on a
 * planner of repair's own, which nothing re-solves, so no plan made along
 * the way can change it. */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "sm_internal.h"

#define SNAP_SLACK 1e-9    /* an end that need not move is not moved */
#define REFINE_MAXEVAL 300 /* COBYLA over three genes, per start: more than a6 alone needs */
#define REFINE_STARTS 4
#define SEARCH_RUNS 3 /* GA runs over (θi, θf, a6): one finds the feasible set too rarely */
#define MIN_SEGMENT_SHARE 0.1
#define MIN_SEGMENT_SAMPLES 11

static double angle_sum(const double q[3]) { return q[0] + q[1] + q[2]; }

/* ---- the search over (θi, θf, a6) ---- */

typedef struct {
    const sm_problem *pb;
    sm_problem work; /* pb with the candidate's ends */
    const sm_reorientation *start, *goal;
    double q_start[3], q_goal[3];
    double a6_lo, a6_hi;
    long evaluations; /* the GA's and the polish's; ref counts its own */
    sm_refiner ref;   /* and holds the best feasible (θi, θf, a6) */
} search;

/* x = (θi, θf, a6).  θi and θf are taken as the sums of the labels, as
 * the planner takes them from a request, so the final plan's bits match;
 * a seven-joint arm's as the arm angles of the ends' joints. */
static void set_ends(search *s, const double *x)
{
    if (s->pb->srs) {
        s->work.theta_i = sm_srs_end_psi(s->pb, 0, x[0]);
        s->work.theta_f = sm_srs_end_psi(s->pb, 1, x[1]);
        return;
    }
    sm_reorientation_labels(s->pb, s->start, x[0], s->q_start);
    sm_reorientation_labels(s->pb, s->goal, x[1], s->q_goal);
    memcpy(s->work.q_initial, s->q_start, sizeof s->q_start);
    s->work.theta_i = angle_sum(s->q_start);
    s->work.theta_f = angle_sum(s->q_goal);
}

/* The arc length of the path's θg plus the θg turned at its two ends. */
static double total_cost(const search *s, double a6)
{
    return sm_objective(&s->work, a6) + fabs(s->work.theta_i - s->start->theta0) +
           fabs(s->work.theta_f - s->goal->theta0);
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
        x[e] = e ? s->goal->theta0 : s->start->theta0;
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
    sm_ga_space sp = {3, {s->start->lo, s->goal->lo, req->ga.a6_min}, {s->start->hi, s->goal->hi, req->ga.a6_max}};
    sm_ga_params params = req->ga;
    sm_rng seeds;
    sm_rng_seed(&seeds, req->ga.seed);
    s->pb = pb;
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
                          const sm_reorientation *start, const sm_reorientation *goal, double best_x[3],
                          sm_cost *ga_best, long *evaluations)
{
    search *s = calloc(1, sizeof *s);
    if (!s)
        return -1;
    s->start = start;
    s->goal = goal;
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

static sm_status plan_segment(sm_planner *pl, const sm_request *base, sm_vec2 at, const double q_from[3],
                              const double q_to[3], sm_result *seg)
{
    sm_request r = *base;
    r.path_kind = SM_PATH_BEZIER;
    r.num_control_points = 2;
    r.control_points[0] = r.control_points[1] = at;
    memcpy(r.q_initial, q_from, sizeof r.q_initial);
    memcpy(r.q_final, q_to, sizeof r.q_final);
    sm_repair_segment_timing(base, fabs(angle_sum(q_to) - angle_sum(q_from)), 0.0, &r);
    return sm_planner_evaluate(pl, &r, 0.0, seg);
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

/* Plans the self-motion from q_from to q_to at `at` and attaches it. */
static int add_segment(sm_planner *pl, const sm_request *req, sm_vec2 at, const double q_from[3],
                       const double q_to[3], int before, int crossing, sm_result *res)
{
    sm_result seg;
    int ok = plan_segment(pl, req, at, q_from, q_to, &seg) >= 0 && seg.num_samples > 0 &&
             sm_repair_attach(res, &seg, before, crossing);
    sm_result_free(&seg);
    if (!ok) {
        snprintf(res->message, sizeof res->message, "out of memory planning a self-motion");
        res->status = SM_INTERNAL;
    }
    return ok;
}

static sm_vec2 last_point(const sm_request *req) { return sm_path_end(req); }

/* The plan for ends x of s, with its self-motions; status from all three. */
static void plan_repaired(sm_planner *pl, const sm_request *req, search *s, const double *x, sm_result *out)
{
    sm_request main_req = *req;
    set_ends(s, x);
    memcpy(main_req.q_initial, s->q_start, sizeof main_req.q_initial);
    memcpy(main_req.q_final, s->q_goal, sizeof main_req.q_final);
    sm_planner_evaluate(pl, &main_req, x[2], out);
    if (out->status < 0 || out->num_samples == 0)
        return;
    if (x[0] != s->start->theta0 &&
        !add_segment(pl, req, sm_path_start(req), req->q_initial, out->samples[0].q, 1, 0, out))
        return;
    if (x[1] != s->goal->theta0 &&
        !add_segment(pl, req, last_point(req), out->samples[out->num_samples - 1].q, req->q_final, 0, 0, out))
        return;
    const double *end = out->num_post_samples ? out->post_samples[out->num_post_samples - 1].q : out->q_final;
    int turns[3];
    out->goal = sm_goal_of(sm_elbow_branch(req->q_initial), end, req->q_final, turns);
    out->status = out->violations || out->goal == SM_GOAL_OTHER_BRANCH ? SM_INFEASIBLE : SM_OK;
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

/* ---- the three repairs ---- */

typedef struct {
    sm_planner *pl;        /* the caller's: every plan */
    sm_planner *own;       /* repair's: the request's problem, for the scans */
    const sm_request *req; /* the caller's, with repair off */
    int sigma;             /* q_initial's elbow branch */
    /* Once scanned (scan_ends): the request's problem, on own; the
     * reorientations at B0 and, when the goal is on q_initial's branch, Bn. */
    const sm_problem *pb;
    sm_reorientation *ro;
    int goal_on_branch;
    long evaluations;
    char why[SM_MESSAGE_LEN];
} attempt;

/* 0 when out of memory. */
static int attempt_start(attempt *at, sm_planner *pl, const sm_request *req, long evaluations)
{
    *at = (attempt){.pl = pl, .own = sm_planner_create(), .req = req, .sigma = sm_elbow_branch(req->q_initial),
                    .evaluations = evaluations};
    if (at->own)
        sm_planner_share_deadline(at->own, pl);
    return at->own != NULL;
}

static void attempt_end(attempt *at)
{
    if (at->own)
        sm_planner_return_deadline(at->pl, at->own);
    free(at->ro);
    sm_planner_destroy(at->own);
}

static void note_why(attempt *at, const char *reason)
{
    size_t used = strlen(at->why);
    if (used + 2 < sizeof at->why)
        snprintf(at->why + used, sizeof at->why - used, "%s", reason);
}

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

/* The end whose θg lands nearer zero carries the turn. */
static int try_labels(attempt *at, sm_result *res)
{
    const sm_request *req = at->req;
    if (req->has_joint_limits) {
        note_why(at, "labels: with joint limits each angle's label is physical; ");
        return 0;
    }
    double ti = angle_sum(req->q_initial), tf = angle_sum(req->q_final), d = tf - ti;
    int turns[SM_LABEL_TURNS];
    sm_repair_label_turns(d, turns);
    for (int k = 0; k < SM_LABEL_TURNS; k++) {
        double turn = SM_TWO_PI * turns[k];
        int at_goal = fabs(ti) + fabs(tf + turn) < fabs(ti - turn) + fabs(tf);
        sm_request r = *req;
        sm_result t;
        if (at_goal)
            r.q_final[2] += turn;
        else
            r.q_initial[2] -= turn;
        r.feasible_intervals = 0;
        sm_status st = sm_planner_solve_plain(at->pl, &r, &t);
        at->evaluations += t.evaluations;
        if (st == SM_OK && req->feasible_intervals) {
            double a6 = t.a6;
            sm_result_free(&t);
            r.feasible_intervals = 1;
            st = sm_planner_evaluate(at->pl, &r, a6, &t);
            at->evaluations += t.evaluations;
        }
        if (st == SM_OK) {
            int k3[3];
            sm_result_free(res);
            *res = t;
            res->goal = sm_goal_of(at->sigma, res->q_final, req->q_final, k3);
            res->repaired = 1;
            res->repair = SM_REPAIR_LABELS;
            snprintf(res->message, sizeof res->message,
                     "repaired by relabelling: %s[2] taken as %.6g (%+d turn), the same pose, so "
                     "theta_g sweeps %.6g instead of %.6g; a6 = %.9g, arc length %.7g",
                     at_goal ? "q_final" : "q_initial", at_goal ? r.q_final[2] : r.q_initial[2],
                     at_goal ? turns[k] : -turns[k], d + turn, d, res->a6, res->objective);
            return 1;
        }
        sm_result_free(&t);
    }
    note_why(at, "labels: no other count of whole turns (up to 2) in theta_f - theta_i is feasible; ");
    return 0;
}

/* Sets up the request's problem and scans the reorientation at B0, and at
 * Bn when q_final is on q_initial's branch, the first time it is asked:
 * both repairs that need them read the same.  NULL when out of memory. */
static const sm_reorientation *scan_ends(attempt *at)
{
    const sm_request *req = at->req;
    sm_result scratch;
    if (at->ro)
        return at->ro;
    if (!(at->pb = sm_planner_problem(at->own, req, &scratch)) || !(at->ro = malloc(2 * sizeof *at->ro)))
        return NULL;
    sm_reorientation_scan(at->pb, sm_path_start(req), req->q_initial, &at->ro[0]);
    at->goal_on_branch = sm_elbow_branch(req->q_final) == at->sigma;
    if (at->goal_on_branch)
        sm_reorientation_scan(at->pb, last_point(req), req->q_final, &at->ro[1]);
    return at->ro;
}

static int try_self_motion(attempt *at, sm_result *res)
{
    const sm_request *req = at->req;
    int ok = 0;
    const sm_reorientation *ro = scan_ends(at);
    const sm_problem *pb = at->pb;
    search *s = calloc(1, sizeof *s);
    char detail[800], names[96];
    if (!ro || !s)
        goto done;
    if (!at->goal_on_branch) {
        note_why(at, "self-motion: q_final is on the other elbow branch; ");
        goto done;
    }
    if (ro[0].flags0 || ro[1].flags0) {
        int bad = ro[0].flags0 ? 0 : 1;
        sm_flag_names(ro[bad].flags0, names, sizeof names);
        snprintf(detail, sizeof detail, "self-motion: %s itself is flagged %s; ",
                 bad ? "q_final" : "q_initial", names);
        note_why(at, detail);
        goto done;
    }
    s->start = &ro[0];
    s->goal = &ro[1];
    sm_cost ga_best;
    int found = search_ends(at->pl, req, pb, s, &ga_best);
    at->evaluations += s->evaluations + s->ref.evaluations;
    if (!found) {
        char a[320], b[320];
        sm_reorientation_describe(&ro[0], "B0", "theta_g", "a whole turn", a, sizeof a);
        sm_reorientation_describe(&ro[1], "Bn", "theta_g", "a whole turn", b, sizeof b);
        snprintf(detail, sizeof detail,
                 "self-motion: %s, %s, and no theta_i, theta_f, a6 there is feasible (the best has %d "
                 "flagged samples); ", a, b, ga_best.violations);
        note_why(at, detail);
        goto done;
    }
    sm_result t;
    plan_repaired(at->pl, req, s, s->ref.best_x, &t);
    at->evaluations += t.evaluations;
    if (t.status == SM_INTERNAL) { /* out of memory: nothing more to try */
        sm_result_free(res);
        *res = t;
        ok = 1;
        goto done;
    }
    if (t.status != SM_OK) {
        sm_flag_names(t.flags, names, sizeof names);
        snprintf(detail, sizeof detail,
                 "self-motion: the best ends found give a plan flagged %s (%d samples); ", names,
                 t.violations);
        note_why(at, detail);
        sm_result_free(&t);
        goto done;
    }
    sm_result_free(res);
    *res = t;
    res->repaired = 1;
    res->repair = SM_REPAIR_SELF_MOTION;
    sm_repair_describe_self_motion(res, "theta_g");
    ok = 1;
done:
    free(s);
    return ok;
}

/* ---- the other elbow branch ---- */

/* The request's plan, repaired on its own branch if need be (with a
 * planner of its own for the scans, so the caller's problem stays put). */
static int plan_or_repair(sm_planner *pl, const sm_request *req, sm_result *res, long *evaluations)
{
    sm_status st = sm_planner_solve_plain(pl, req, res);
    *evaluations += res->evaluations;
    if (st != SM_INFEASIBLE)
        return st == SM_OK;
    attempt at;
    int ok = attempt_start(&at, pl, req, 0) && (try_labels(&at, res) || try_self_motion(&at, res));
    attempt_end(&at);
    *evaluations += at.evaluations;
    return ok;
}

static const char *elbow_word(double c2) { return c2 > 0.0 ? "straight" : "folded"; }

/* Appends text to the message in buf, cut where buf ends: the reasons,
 * which come last, may not all fit. */
static void append_cut(char *buf, size_t len, const char *text)
{
    size_t used = strlen(buf);
    if (used + 1 < len)
        snprintf(buf + used, len - used, "%s", text);
}

static int try_other_branch(attempt *at, sm_result *res)
{
    const sm_request *req = at->req;
    const sm_reorientation *ro = scan_ends(at);
    const sm_problem *pb = at->pb;
    int goal_switch = at->goal_on_branch; /* the goal's branch changes too */
    double q_in[3], q_alt_i[3], q_out[3], q_alt_f[3], c2_in = 0.0, c2_out = 0.0;
    sm_request alt = *req;
    sm_result plan;
    if (!ro)
        return 0;
    if (ro[0].flags0 || !sm_reorientation_crossing(pb, &ro[0], q_in, q_alt_i, &c2_in) ||
        (goal_switch && (ro[1].flags0 || !sm_reorientation_crossing(pb, &ro[1], q_out, q_alt_f, &c2_out)))) {
        note_why(at, "other branch: reach cuts neither end of the reorientation at B0 or at Bn, "
                     "so the elbow cannot pass straight or folded there; ");
        return 0;
    }
    memcpy(alt.q_initial, q_alt_i, sizeof alt.q_initial);
    if (goal_switch)
        memcpy(alt.q_final, q_alt_f, sizeof alt.q_final);
    if (!plan_or_repair(at->pl, &alt, &plan, &at->evaluations)) {
        note_why(at, "other branch: not feasible either; ");
        sm_result_free(&plan);
        return 0;
    }
    if (!add_segment(at->pl, req, sm_path_start(req), req->q_initial, q_in, 1, 1, &plan) ||
        (goal_switch && !add_segment(at->pl, req, last_point(req), q_out, req->q_final, 0, 1, &plan))) {
        sm_result_free(res);
        *res = plan;
        return 1;
    }
    int turns[3];
    const double *end = plan.num_post_samples ? plan.post_samples[plan.num_post_samples - 1].q : plan.q_final;
    plan.goal = sm_goal_of(at->sigma, end, req->q_final, turns);
    plan.status = SM_INFEASIBLE;
    plan.repaired = 0;
    plan.repair = SM_REPAIR_OTHER_BRANCH;
    snprintf(plan.message, sizeof plan.message,
             "not applied: on the other elbow branch the path is feasible (a6 = %.9g, arc length %.7g); "
             "the samples show it, the branch changed at B0 with the elbow %s (theta_g %.6g)%s%s, a "
             "singular pose, flagged SINGULAR; on q_initial's branch: ",
             plan.a6, plan.objective, elbow_word(c2_in), angle_sum(q_in), goal_switch ? " and back at Bn with it " : "",
             goal_switch ? elbow_word(c2_out) : "");
    append_cut(plan.message, sizeof plan.message, at->why);
    sm_result_free(res);
    *res = plan;
    return 1;
}

/* The repairs of the seven-joint arm (srs_repair.c), and the message that
 * says why none was found. */
static sm_status srs_repair(sm_planner *pl, const sm_request *req, sm_result *res, double start)
{
    long evaluations = res->evaluations;
    char why[SM_MESSAGE_LEN] = "";
    if (!sm_srs_repair(pl, req, res, &evaluations, why, sizeof why)) {
        size_t used = strlen(res->message), n = strlen(why);
        if (n >= 2)
            why[n - 2] = '\0'; /* the last reason's "; " */
        if (used + 2 < sizeof res->message)
            snprintf(res->message + used, sizeof res->message - used, "; no repair found: %s", why);
    }
    res->evaluations = evaluations;
    res->solve_seconds = sm_seconds_now() - start;
    return res->status;
}

sm_status sm_repair_solve(sm_planner *pl, const sm_request *req, sm_result *res)
{
    double start = sm_seconds_now();
    sm_request plain = *req;
    plain.repair = 0;
    /* What only a repair request can get wrong is checked with repair on. */
    memset(res, 0, sizeof *res);
    if ((res->status = sm_request_validate(req, res->message, sizeof res->message)) != SM_OK)
        return res->status;
    if (sm_planner_solve_plain(pl, &plain, res) != SM_INFEASIBLE || sm_planner_deadline_passed(pl))
        return res->status;
    if (req->robot != SM_ROBOT_PLANAR3R)
        return srs_repair(pl, &plain, res, start);
    attempt at;
    if (!attempt_start(&at, pl, &plain, res->evaluations)) {
        attempt_end(&at);
        sm_result_free(res);
        memset(res, 0, sizeof *res);
        snprintf(res->message, sizeof res->message, "out of memory");
        return res->status = SM_INTERNAL;
    }
    /* Each repair is tried only while the deadline has not passed: one cut
     * short says no more than "none found by then". */
    if (!try_labels(&at, res) && !sm_planner_deadline_passed(at.own) && !try_self_motion(&at, res) &&
        !sm_planner_deadline_passed(at.own) && !try_other_branch(&at, res)) {
        size_t used = strlen(res->message), why = strlen(at.why);
        if (why >= 2)
            at.why[why - 2] = '\0'; /* the last reason's "; " */
        if (used + 2 < sizeof res->message)
            snprintf(res->message + used, sizeof res->message - used, "; no repair found: %s", at.why);
    }
    attempt_end(&at);
    res->evaluations = at.evaluations;
    res->solve_seconds = sm_seconds_now() - start;
    return res->status;
}
