/* The planar arm's repairs, once the plan as requested is infeasible
 * (repair.c drives them through the arm's model), tried in turn:
 *
 * 1. Labels.  Without joint limits every joint turns freely, so q and
 *    q + 2πk are one pose, and another count of whole turns in θf - θi
 *    costs no extra motion.
 * 2. Self-motion.  The orientations θg at which the arm holds B0 (Bn) clear
 *    of obstacles, within reach and limits, form an interval around the
 *    requested one; a scan finds it (reorient.c).  The shared search
 *    (repair_search.c) finds (θi, θf, a6) over the two intervals and a6's
 *    range for the least arc length plus the θg turned at the ends, and
 *    the two self-motions are planned as paths of their own: a fixed point
 *    and a6 = 0, the same smooth profile, checked like any plan.
 * 3. The other elbow branch.  The branch cannot change without passing
 *    through s2 = 0, which only an interval's end cut by reach touches.  When
 *    the path is feasible on the other branch from there, that plan is
 *    reported with the crossing flagged SINGULAR, and not applied.
 *
 * Every plan here is an sm_planner_solve_plain or sm_planner_evaluate of a
 * request derived from the caller's, on the caller's planner.  What the
 * scans and the search read (the request's problem: arm, branch,
 * obstacles) is set up once on a planner of the repair's own, which nothing
 * re-solves, so no plan made along the way can change it. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "arm.h"
#include "core.h"
#include "ga.h"
#include "planar.h"
#include "planner.h"
#include "reorient.h"
#include "repair.h"

static double angle_sum(const double q[3]) { return q[0] + q[1] + q[2]; }

/* ---- self-motions at the ends ---- */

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

/* The ends' labels for x = (θi, θf, a6): the poses inside the two
 * reorientations with the labels their self-motions arrive with. */
typedef struct {
    const sm_problem *pb;
    const sm_reorientation *start, *goal;
    double q_start[3], q_goal[3];
} planar_ends;

static void labels_of(planar_ends *e, const double *x)
{
    sm_planar_reorientation_labels(e->pb, e->start, x[0], e->q_start);
    sm_planar_reorientation_labels(e->pb, e->goal, x[1], e->q_goal);
}

/* The search's callback: θi and θf are taken as the sums of the labels,
 * as the planner takes them from a request, so the final plan's bits
 * match. */
static void set_ends(void *ctx, sm_problem *work, const double *x)
{
    planar_ends *e = ctx;
    labels_of(e, x);
    memcpy(work->q_initial, e->q_start, sizeof e->q_start);
    work->theta_i = angle_sum(e->q_start);
    work->theta_f = angle_sum(e->q_goal);
}

/* The plan for ends x, with its self-motions; status from all three. */
static void plan_repaired(sm_planner *pl, const sm_request *req, planar_ends *e, const double *x, sm_result *out)
{
    sm_request main_req = *req;
    labels_of(e, x);
    memcpy(main_req.q_initial, e->q_start, sizeof main_req.q_initial);
    memcpy(main_req.q_final, e->q_goal, sizeof main_req.q_final);
    sm_planner_evaluate(pl, &main_req, x[2], out);
    if (out->status < 0 || out->num_samples == 0)
        return;
    if (x[0] != e->start->span.theta0 &&
        !add_segment(pl, req, sm_path_start(req), req->q_initial, out->samples[0].q, 1, 0, out))
        return;
    if (x[1] != e->goal->span.theta0 &&
        !add_segment(pl, req, sm_path_end(req), out->samples[out->num_samples - 1].q, req->q_final, 0, 0, out))
        return;
    const double *end = out->num_post_samples ? out->post_samples[out->num_post_samples - 1].q : out->q_final;
    int turns[3];
    out->goal = sm_planar_goal_of(sm_elbow_branch(req->q_initial), end, req->q_final, turns);
    out->status = out->violations || out->goal == SM_GOAL_OTHER_BRANCH ? SM_INFEASIBLE : SM_OK;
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
            res->goal = sm_planar_goal_of(at->sigma, res->q_final, req->q_final, k3);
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
    sm_planar_reorientation_scan(at->pb, sm_path_start(req), req->q_initial, &at->ro[0]);
    at->goal_on_branch = sm_elbow_branch(req->q_final) == at->sigma;
    if (at->goal_on_branch)
        sm_planar_reorientation_scan(at->pb, sm_path_end(req), req->q_final, &at->ro[1]);
    return at->ro;
}

static int try_self_motion(attempt *at, sm_result *res)
{
    const sm_request *req = at->req;
    const sm_reorientation *ro = scan_ends(at);
    const sm_problem *pb = at->pb;
    char detail[800], names[96];
    if (!ro)
        return 0;
    if (!at->goal_on_branch) {
        note_why(at, "self-motion: q_final is on the other elbow branch; ");
        return 0;
    }
    if (ro[0].span.flags0 || ro[1].span.flags0) {
        int bad = ro[0].span.flags0 ? 0 : 1;
        sm_flag_names(ro[bad].span.flags0, names, sizeof names);
        snprintf(detail, sizeof detail, "self-motion: %s itself is flagged %s; ",
                 bad ? "q_final" : "q_initial", names);
        note_why(at, detail);
        return 0;
    }
    planar_ends e = {.pb = pb, .start = &ro[0], .goal = &ro[1]};
    const sm_end_interval ends[2] = {ro[0].span, ro[1].span};
    double x[3];
    sm_cost ga_best;
    int found = sm_repair_search_ends(at->pl, req, pb, ends, set_ends, &e, x, &ga_best, &at->evaluations);
    if (found < 0)
        return 0;
    if (!found) {
        char a[320], b[320];
        sm_end_interval_describe(&ro[0].span, "B0", "theta_g", "a whole turn", a, sizeof a);
        sm_end_interval_describe(&ro[1].span, "Bn", "theta_g", "a whole turn", b, sizeof b);
        snprintf(detail, sizeof detail,
                 "self-motion: %s, %s, and no theta_i, theta_f, a6 there is feasible (the best has %d "
                 "flagged samples); ", a, b, ga_best.violations);
        note_why(at, detail);
        return 0;
    }
    sm_result t;
    plan_repaired(at->pl, req, &e, x, &t);
    at->evaluations += t.evaluations;
    if (t.status == SM_INTERNAL) { /* out of memory: nothing more to try */
        sm_result_free(res);
        *res = t;
        return 1;
    }
    if (t.status != SM_OK) {
        sm_flag_names(t.flags, names, sizeof names);
        snprintf(detail, sizeof detail,
                 "self-motion: the best ends found give a plan flagged %s (%d samples); ", names,
                 t.violations);
        note_why(at, detail);
        sm_result_free(&t);
        return 0;
    }
    sm_result_free(res);
    *res = t;
    res->repaired = 1;
    res->repair = SM_REPAIR_SELF_MOTION;
    sm_repair_describe_self_motion(res, "theta_g");
    return 1;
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
    if (ro[0].span.flags0 || !sm_planar_reorientation_crossing(pb, &ro[0], q_in, q_alt_i, &c2_in) ||
        (goal_switch &&
         (ro[1].span.flags0 || !sm_planar_reorientation_crossing(pb, &ro[1], q_out, q_alt_f, &c2_out)))) {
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
        (goal_switch && !add_segment(at->pl, req, sm_path_end(req), q_out, req->q_final, 0, 1, &plan))) {
        sm_result_free(res);
        *res = plan;
        return 1;
    }
    int turns[3];
    const double *end = plan.num_post_samples ? plan.post_samples[plan.num_post_samples - 1].q : plan.q_final;
    plan.goal = sm_planar_goal_of(at->sigma, end, req->q_final, turns);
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

int sm_planar_repair(sm_planner *pl, const sm_request *req, sm_result *res, long *evaluations, char *why,
                     size_t len)
{
    attempt at;
    if (!attempt_start(&at, pl, req, *evaluations)) {
        attempt_end(&at);
        sm_result_free(res);
        memset(res, 0, sizeof *res);
        snprintf(res->message, sizeof res->message, "out of memory");
        res->status = SM_INTERNAL;
        return 1;
    }
    /* Each repair is tried only while the deadline has not passed: one cut
     * short says no more than "none found by then", so nothing is said. */
    int none = !try_labels(&at, res) && !sm_planner_deadline_passed(at.own) && !try_self_motion(&at, res) &&
               !sm_planner_deadline_passed(at.own) && !try_other_branch(&at, res);
    if (none)
        snprintf(why, len, "%s", at.why);
    *evaluations = at.evaluations;
    attempt_end(&at);
    return !none;
}
