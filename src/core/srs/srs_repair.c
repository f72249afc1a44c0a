/* Repair for the seven-joint arm, once the plan as requested is infeasible
 * (repair.c calls it, through the arm's model).  Its relabelling and its end self-motions are turns
 * of the arm angle ψ at a fixed flange pose:
 *
 * 1. Labels.  ψ is an angle, so ψf + 2πk is the same goal pose, and the
 *    elbow then goes round the other way (k = ±1, ±2, the least sweep
 *    first).
 * 2. Self-motion.  At B0 (Bn) the arm can turn ψ while holding the flange;
 *    the interval it can turn through clear of obstacles, limits and the
 *    singular set, up to half a turn each way, is scanned.  The shared
 *    search (repair_search.c) finds (ψi, ψf, a6) there with the least arc length plus the ψ
 *    turned at the ends, and the two turns are planned as paths of their
 *    own: one point, a6 = 0, checked like any plan.
 *
 * Every plan is an sm_planner_solve_plain or sm_planner_evaluate on the
 * caller's planner with the ends' turns set (sm_planner_set_end_turns),
 * which are set back to none after each; the scans and the search read the
 * request's problem on a planner of their own. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "arm.h"
#include "core.h"
#include "ga.h"
#include "planner.h"
#include "repair.h"
#include "srs.h"
#include "srs_model.h"

static void append(char *buf, size_t len, const char *text)
{
    size_t used = strlen(buf);
    if (used + 1 < len)
        snprintf(buf + used, len - used, "%s", text);
}

/* The plan of req with turns whole turns added to ψf, its band too when
 * the request asks for one. */
static sm_status plan_with_turns(sm_planner *pl, const sm_request *req, int turns, sm_result *out, long *evaluations)
{
    sm_request r = *req;
    r.feasible_intervals = 0;
    sm_planner_set_end_turns(pl, 0, turns);
    sm_status st = sm_planner_solve_plain(pl, &r, out);
    *evaluations += out->evaluations;
    if (st == SM_OK && req->feasible_intervals) {
        double a6 = out->a6;
        sm_result_free(out);
        st = sm_planner_evaluate(pl, req, a6, out);
        *evaluations += out->evaluations;
    }
    sm_planner_set_end_turns(pl, 0, 0);
    return st;
}

/* d: ψf - ψi as requested. */
static int try_psi_labels(sm_planner *pl, const sm_request *req, double d, sm_result *res, long *evaluations,
                          char *why, size_t len)
{
    int turns[SM_LABEL_TURNS];
    sm_repair_label_turns(d, turns);
    for (int k = 0; k < SM_LABEL_TURNS && !sm_planner_deadline_passed(pl); k++) {
        sm_result t;
        if (plan_with_turns(pl, req, turns[k], &t, evaluations) != SM_OK) {
            sm_result_free(&t);
            continue;
        }
        sm_result_free(res);
        *res = t;
        res->repaired = 1;
        res->repair = SM_REPAIR_LABELS;
        snprintf(res->message, sizeof res->message,
                 "repaired by relabelling: psi_final taken as %.6g (%+d turn), the same goal pose, so psi sweeps "
                 "%.6g instead of %.6g (the elbow goes round the other way); a6 = %.9g, arc length %.7g",
                 res->theta_g_final, turns[k], d + SM_TWO_PI * turns[k], d, res->a6, res->objective);
        return 1;
    }
    append(why, len, "labels: no other count of whole turns (up to 2) in psi_final - psi_initial is feasible; ");
    return 0;
}

/* ---- the self-motion at the ends ---- */

#define PSI_STEPS 360   /* scan points over half a turn, each way */
#define PSI_TOL 1e-9    /* an interval's ends are bisected to this */

/* One way from psi0 until the first flagged scan point, whose boundary is
 * then bisected. */
static void scan_side(const sm_problem *pb, int i, sm_end_interval *ro, int dir)
{
    double good = ro->theta0, step = SM_PI / PSI_STEPS;
    unsigned cut = 0;
    for (int k = 1; k <= PSI_STEPS && !cut; k++) {
        double psi = ro->theta0 + dir * k * step;
        if (!(cut = sm_srs_pose_flags(pb, i, psi))) {
            good = psi;
            continue;
        }
        for (double bad = psi; fabs(bad - good) > PSI_TOL;) {
            double mid = 0.5 * (good + bad);
            unsigned f = sm_srs_pose_flags(pb, i, mid);
            if (mid == good || mid == bad)
                break;
            if (f)
                bad = mid, cut = f;
            else
                good = mid;
        }
    }
    if (dir > 0)
        ro->hi = good, ro->cut_hi = cut;
    else
        ro->lo = good, ro->cut_lo = cut;
}

/* The interval of ψ about psi0 at sample i's pose (its theta0, lo, hi). */
static void scan_psi(const sm_problem *pb, int i, double psi0, sm_end_interval *ro)
{
    ro->theta0 = ro->lo = ro->hi = psi0;
    ro->flags0 = ro->cut_lo = ro->cut_hi = sm_srs_pose_flags(pb, i, psi0);
    if (ro->flags0)
        return;
    scan_side(pb, i, ro, 1);
    scan_side(pb, i, ro, -1);
}

/* The joints at sample i's pose at psi, each at the turn nearest near's. */
static void joints_at(const sm_problem *pb, int i, double psi, const double near[7], double q[7])
{
    sm_srs_joints_at(&sm_srs_of(pb)->pose[i].form, psi, sm_srs_of(pb)->gc, q);
    for (int j = 0; j < 7; j++)
        q[j] += sm_nearest_turn(near[j], q[j]);
}

/* Whole turns that take the arm angle the planner reads from q (in
 * (-pi, pi]) to psi. */
static int turns_to(const sm_problem *pb, const double q[7], double psi)
{
    return (int)nearbyint((psi - sm_srs_arm_angle(&sm_srs_of(pb)->arm, q)) / SM_TWO_PI);
}

/* The arm angle a plan reads at its start (goal 0) or goal held at psi:
 * that of the joints there, the turns that take it to psi added, as the
 * final plan takes it, so that the search's ends are the plan's bits. */
static double end_psi(const sm_problem *pb, int goal, double psi)
{
    double q[7];
    if (psi == (goal ? pb->theta_f : pb->theta_i))
        return psi;
    joints_at(pb, goal ? pb->num_samples - 1 : 0, psi, pb->q_initial, q);
    return sm_srs_arm_angle(&sm_srs_of(pb)->arm, q) + SM_TWO_PI * turns_to(pb, q, psi);
}

/* The self-motion from q_from (arm angle psi_from) to q_to (psi_to),
 * holding `at`: a path of one point with a6 = 0, so ψ follows the same
 * smooth profile, at rest at both ends; timed by sm_repair_segment_timing
 * (at least the shortest duration a request may have), or with rate
 * limits the shortest they allow it. */
static sm_status plan_segment(sm_planner *pl, const sm_request *base, const sm_problem *pb, sm_vec3 at,
                              const double q_from[7], double psi_from, const double q_to[7], double psi_to,
                              sm_result *seg)
{
    sm_request r = *base;
    r.path_kind = SM_PATH_BEZIER;
    r.srs.num_points = 2;
    r.srs.points[0] = r.srs.points[1] = at;
    memcpy(r.srs.q_initial, q_from, sizeof r.srs.q_initial);
    memcpy(r.srs.q_final, q_to, sizeof r.srs.q_final);
    sm_repair_segment_timing(base, fabs(psi_to - psi_from), SM_MIN_DURATION, &r);
    r.auto_duration = base->has_velocity_limits || base->has_acceleration_limits;
    sm_planner_set_end_turns(pl, turns_to(pb, q_from, psi_from), turns_to(pb, q_to, psi_to));
    sm_status st = sm_planner_evaluate(pl, &r, 0.0, seg);
    sm_planner_set_end_turns(pl, 0, 0);
    return st;
}

static int add_segment(sm_planner *pl, const sm_request *req, const sm_problem *pb, sm_vec3 at,
                       const double q_from[7], double psi_from, const double q_to[7], double psi_to, int before,
                       sm_result *res)
{
    sm_result seg;
    sm_status st = plan_segment(pl, req, pb, at, q_from, psi_from, q_to, psi_to, &seg);
    int ok = st >= 0 && seg.num_samples > 0 && sm_repair_attach(res, &seg, before, 0);
    if (!ok && st < 0 && st != SM_INTERNAL) { /* not planned: say why, as the segment's plan does */
        snprintf(res->message, sizeof res->message, "self-motion at %s: %.400s", before ? "B0" : "Bn", seg.message);
        res->status = st;
    } else if (!ok) {
        snprintf(res->message, sizeof res->message, "out of memory planning a self-motion");
        res->status = SM_INTERNAL;
    }
    sm_result_free(&seg);
    return ok;
}

/* The plan for ends x = (ψi, ψf, a6), with its self-motions: the path from
 * the pose of ψi (labels carried from q_initial) to that of ψf (labels
 * toward q_final); status from all three. */
static void plan_repaired(sm_planner *pl, const sm_request *req, const sm_problem *pb, const double *x,
                          sm_result *out)
{
    const sm_srs_request *s = &req->srs;
    sm_request main_req = *req;
    int n = pb->num_samples;
    if (x[0] != pb->theta_i) /* an end that does not turn keeps the request's joints */
        joints_at(pb, 0, x[0], s->q_initial, main_req.srs.q_initial);
    if (x[1] != pb->theta_f)
        joints_at(pb, n - 1, x[1], s->q_final, main_req.srs.q_final);
    sm_planner_set_end_turns(pl, turns_to(pb, main_req.srs.q_initial, x[0]), turns_to(pb, main_req.srs.q_final, x[1]));
    sm_planner_evaluate(pl, &main_req, x[2], out);
    sm_planner_set_end_turns(pl, 0, 0);
    if (out->status < 0 || out->num_samples == 0)
        return;
    const sm_sample *first = &out->samples[0], *last = &out->samples[out->num_samples - 1];
    double q_first[7], q_last[7];
    memcpy(q_first, first->q, sizeof q_first);
    memcpy(q_last, last->q, sizeof q_last);
    sm_vec3 b0 = {first->x, first->y, first->z}, bn = {last->x, last->y, last->z};
    if (x[0] != pb->theta_i &&
        !add_segment(pl, req, pb, b0, s->q_initial, pb->theta_i, q_first, x[0], 1, out))
        return;
    if (x[1] != pb->theta_f && !add_segment(pl, req, pb, bn, q_last, x[1], s->q_final, pb->theta_f, 0, out))
        return;
    const double *end = out->num_post_samples ? out->post_samples[out->num_post_samples - 1].q : out->q_final;
    int turns[7];
    out->goal = sm_srs_goal_of(end, s->q_final, turns);
    out->status = out->violations || out->goal == SM_GOAL_OTHER_BRANCH ? SM_INFEASIBLE : SM_OK;
}

/* The search's callback: the ends as the arm angles the plan will read. */
static void set_ends(void *ctx, sm_problem *work, const double *x)
{
    const sm_problem *pb = ctx;
    work->theta_i = end_psi(pb, 0, x[0]);
    work->theta_f = end_psi(pb, 1, x[1]);
}

/* The search and the plan, given the request's problem pb (on a planner
 * of repair's own) and the two intervals; 1 when res is replaced. */
static int search_and_plan(sm_planner *pl, const sm_request *req, const sm_problem *pb, const sm_end_interval *ro,
                           sm_result *res, long *evaluations, char *why, size_t len)
{
    char detail[800], names[96];
    double x[3];
    sm_cost ga_best;
    int found = sm_repair_search_ends(pl, req, pb, ro, set_ends, (void *)pb, x, &ga_best, evaluations);
    if (found < 0)
        return 0;
    if (!found) {
        char a[320], b[320];
        sm_end_interval_describe(&ro[0], "B0", "psi", "half a turn", a, sizeof a);
        sm_end_interval_describe(&ro[1], "Bn", "psi", "half a turn", b, sizeof b);
        snprintf(detail, sizeof detail, "self-motion: %s, %s, and no psi_initial, psi_final, a6 there is feasible "
                 "(the best has %d flagged samples); ", a, b, ga_best.violations);
        append(why, len, detail);
        return 0;
    }
    sm_result t;
    plan_repaired(pl, req, pb, x, &t);
    *evaluations += t.evaluations;
    if (t.status == SM_INVALID) { /* a self-motion that cannot be planned: its own message says why */
        snprintf(detail, sizeof detail, "%.700s; ", t.message);
        append(why, len, detail);
        sm_result_free(&t);
        return 0;
    }
    if (t.status != SM_OK && t.status != SM_INTERNAL) {
        sm_flag_names(t.flags, names, sizeof names);
        snprintf(detail, sizeof detail, "self-motion: the best ends found give a plan flagged %s (%d samples); ",
                 names, t.violations);
        append(why, len, detail);
        sm_result_free(&t);
        return 0;
    }
    sm_result_free(res);
    *res = t;
    if (t.status == SM_OK) {
        res->repaired = 1;
        res->repair = SM_REPAIR_SELF_MOTION;
        sm_repair_describe_self_motion(res, SM_SRS_MODEL.redundancy);
    }
    return 1;
}

static int try_psi_self_motion(sm_planner *pl, const sm_request *req, sm_result *res, long *evaluations,
                               char *why, size_t len)
{
    sm_planner *own = sm_planner_create();
    sm_end_interval ro[2];
    sm_result scratch;
    int ok = 0;
    const sm_problem *pb = NULL;
    if (own)
        sm_planner_share_deadline(own, pl);
    if (own && (pb = sm_planner_problem(own, req, &scratch)) != NULL) {
        scan_psi(pb, 0, pb->theta_i, &ro[0]);
        scan_psi(pb, pb->num_samples - 1, pb->theta_f, &ro[1]);
        if (ro[0].flags0 || ro[1].flags0) {
            char detail[160], names[96];
            int bad = ro[0].flags0 ? 0 : 1;
            sm_flag_names(ro[bad].flags0, names, sizeof names);
            snprintf(detail, sizeof detail, "self-motion: %s itself is flagged %s; ", bad ? "q_final" : "q_initial",
                     names);
            append(why, len, detail);
        } else {
            ok = search_and_plan(pl, req, pb, ro, res, evaluations, why, len);
        }
    }
    if (own)
        sm_planner_return_deadline(pl, own);
    sm_planner_destroy(own);
    return ok;
}

int sm_srs_repair(sm_planner *pl, const sm_request *req, sm_result *res, long *evaluations, char *why, size_t len)
{
    double d = res->theta_g_final - res->theta_g_initial;
    return try_psi_labels(pl, req, d, res, evaluations, why, len) ||
           (!sm_planner_deadline_passed(pl) && try_psi_self_motion(pl, req, res, evaluations, why, len));
}
