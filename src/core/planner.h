/* The planner's entry points for the rest of the core: repairs, tools
 * and tests (planner.c). */
#ifndef SM_PLANNER_H
#define SM_PLANNER_H

#include <selfmotion/selfmotion.h>

#include "arm.h"

/* The deadline (deadline.h) across one solve and a repair's own planners. */
/* A repair's own planner keeps its caller's deadline (share), and gives
 * back whether it passed (return). */
void sm_planner_share_deadline(sm_planner *to, const sm_planner *from);
void sm_planner_return_deadline(sm_planner *to, sm_planner *from);
int sm_planner_deadline_passed(sm_planner *planner);
/* Around one sm_planner_solve: the deadline set from the time limit and
 * the request; then, if it passed, deadline_reached, and an infeasible
 * result becomes SM_TIMEOUT.  Returns res->status. */
void sm_planner_start_deadline(sm_planner *planner, const sm_request *req);
sm_status sm_planner_end_deadline(sm_planner *planner, sm_result *res);

/* sm_planner_solve without repair, whatever req->repair says: the plan
 * for the request as given. */
sm_status sm_planner_solve_plain(sm_planner *planner, const sm_request *req, sm_result *res);

/* Validates req and sets up the planner's problem for it (NULL, with
 * res->message, when invalid): for tools that probe a6 directly. */
const sm_problem *sm_planner_problem(sm_planner *planner, const sm_request *req, sm_result *res);
/* The redundancy's ends (as the arm takes them from q_initial and
 * q_final) get these whole turns added in every later
 * plan of the planner (repair's relabelling and self-motions) until set
 * back to 0. */
void sm_planner_set_end_turns(sm_planner *planner, int at_start, int at_goal);
/* Whether solves use the map (the default) or the per-candidate route
 * alone, the tests' reference. */
void sm_planner_set_map(sm_planner *planner, int on);
/* The map of the planner's last problem, NULL when off. */
const sm_map *sm_planner_map(const sm_planner *planner);
/* The planner's last problem, as its last solve left it (its map grown). */
const sm_problem *sm_planner_last_problem(const sm_planner *planner);
/* The progress callback set on the planner (NULL for none). */
void sm_planner_progress(const sm_planner *planner, sm_progress_fn *fn, void **ctx);

#endif /* SM_PLANNER_H */
