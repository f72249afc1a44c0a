/* Repair for the seven-joint arm, once the plan as requested is infeasible
 * (repair.c calls it).  Its relabelling is of the arm angle: ψ is an
 * angle, so ψf + 2πk is the same goal pose, and the elbow then goes round
 * the other way (k = ±1, ±2, the least sweep first).  Every plan is an
 * sm_planner_solve_plain or sm_planner_evaluate on the caller's planner
 * with the ends' turns set (sm_planner_set_end_turns), which are set back
 * to none after each. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "sm_internal.h"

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
    int turns[4] = {1, -1, 2, -2};
    for (int a = 1; a < 4; a++) /* by the sweep they give, least first */
        for (int b = a; b > 0 && fabs(d + SM_TWO_PI * turns[b]) < fabs(d + SM_TWO_PI * turns[b - 1]); b--) {
            int t = turns[b];
            turns[b] = turns[b - 1];
            turns[b - 1] = t;
        }
    for (int k = 0; k < 4 && !sm_planner_deadline_passed(pl); k++) {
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

int sm_srs_repair(sm_planner *pl, const sm_request *req, sm_result *res, long *evaluations, char *why, size_t len)
{
    double d = res->theta_g_final - res->theta_g_initial;
    return try_psi_labels(pl, req, d, res, evaluations, why, len);
}
