/* The public entry point: a plain plan, or repair above it, both within
 * the deadline.  The plain
 * planner (planner.c) never calls repair, and repair (repair.c) calls only
 * the plain planner, so the layers run one way. */
#include "planner.h"
#include "repair.h"

sm_status sm_planner_solve(sm_planner *pl, const sm_request *req, sm_result *res)
{
    sm_planner_start_deadline(pl, req);
    if (req->repair)
        sm_repair_solve(pl, req, res);
    else
        sm_planner_solve_plain(pl, req, res);
    return sm_planner_end_deadline(pl, res);
}
