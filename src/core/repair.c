/* Repair: when the plan as requested is infeasible and the request asks for
 * repair, the request's arm tries its remedies (its model's repair slot:
 * planar/planar_repair.c, srs/srs_repair.c, on what repair_search.c
 * shares), and when none is found the plan's message says why each failed.
 * Every remedy plans through sm_planner_solve_plain and
 * sm_planner_evaluate, within the request's deadline. */
#include <stdio.h>
#include <string.h>

#include "arm.h"
#include "planner.h"
#include "repair.h"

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
    long evaluations = res->evaluations;
    char why[SM_MESSAGE_LEN] = "";
    if (!sm_arm_model_of(req->robot)->repair(pl, &plain, res, &evaluations, why, sizeof why))
        sm_repair_none_found(res, why);
    res->evaluations = evaluations;
    res->solve_seconds = sm_seconds_now() - start;
    return res->status;
}
