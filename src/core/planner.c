/* The planner: turns a request into a problem, runs the solver, and writes
 * the chosen a6's trajectory into the result. */
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "arm.h"
#include "core.h"
#include "deadline.h"
#include "exact.h"
#include "ga.h"
#include "map.h"
#include "planner.h"
#include "refine.h"
#include "timing.h"

struct sm_planner {
    sm_problem prob;
    int probe_start;
    void *sample_block; /* the per-sample arrays of prob and the map, in one allocation */
    int sample_capacity;
    sm_map map;
    /* each arm's state, created when a request first names that arm */
    struct {
        const sm_arm_model *model;
        void *state;
    } arms[SM_ARM_MODELS];
    int map_off; /* the per-candidate route only (the tests' reference) */
    sm_progress_fn progress;
    void *progress_ctx;
    double time_limit; /* seconds; 0: none */
    sm_deadline deadline;
    atomic_int stop; /* sm_planner_stop: set from another thread */
    int was_stopped, deadline_reached;
    int end_turns[2]; /* sm_planner_set_end_turns: the redundancy's ends, turned */
};

void sm_planner_set_map(sm_planner *pl, int on) { pl->map_off = !on; }

void sm_planner_set_end_turns(sm_planner *pl, int at_start, int at_goal)
{
    pl->end_turns[0] = at_start;
    pl->end_turns[1] = at_goal;
}
const sm_map *sm_planner_map(const sm_planner *pl) { return pl->prob.map; }
const sm_problem *sm_planner_last_problem(const sm_planner *pl) { return &pl->prob; }

void sm_planner_set_progress(sm_planner *pl, sm_progress_fn fn, void *ctx)
{
    pl->progress = fn;
    pl->progress_ctx = ctx;
}

void sm_planner_set_time_limit(sm_planner *pl, double seconds) { pl->time_limit = seconds > 0.0 ? seconds : 0.0; }

void sm_planner_share_deadline(sm_planner *to, const sm_planner *from) { to->deadline = from->deadline; }
void sm_planner_return_deadline(sm_planner *to, sm_planner *from)
{
    if (sm_deadline_passed(&from->deadline))
        to->deadline.passed = 1;
}
int sm_planner_deadline_passed(sm_planner *pl) { return sm_deadline_passed(&pl->deadline); }

void sm_planner_start_deadline(sm_planner *pl, const sm_request *req)
{
    double limit = pl->time_limit, asked = 1e-3 * req->deadline_ms;
    if (req->deadline_ms > 0 && (limit == 0.0 || asked < limit))
        limit = asked;
    pl->deadline = sm_deadline_in(limit, &pl->stop);
}

void sm_planner_stop(sm_planner *pl) { atomic_store(&pl->stop, 1); }
int sm_planner_was_stopped(const sm_planner *pl) { return pl->was_stopped; }
int sm_planner_deadline_reached(const sm_planner *pl) { return pl->deadline_reached; }

/* A search the deadline stopped: its best plan, and a word on how far it
 * got.  The samples were evaluated in full, so an ok plan stays ok. */
sm_status sm_planner_end_deadline(sm_planner *pl, sm_result *res)
{
    int passed = pl->deadline.passed;
    pl->was_stopped = passed && atomic_load(&pl->stop);
    pl->deadline_reached = passed;
    pl->deadline = (sm_deadline){0.0, 0, NULL};
    if (!passed || (res->status != SM_OK && res->status != SM_INFEASIBLE))
        return res->status;
    res->deadline_reached = 1;
    char was[SM_MESSAGE_LEN];
    snprintf(was, sizeof was, "%s", res->message);
    if (res->status == SM_INFEASIBLE) {
        res->status = SM_TIMEOUT;
        snprintf(res->message, sizeof res->message,
                 "deadline: reached after %ld evaluations with no feasible plan found; the best candidate: %.880s",
                 res->evaluations, was);
    } else {
        snprintf(res->message, sizeof res->message,
                 "%.880s; deadline reached after %ld evaluations: the best plan found by then, not "
                 "necessarily the optimum", was, res->evaluations);
    }
    return res->status;
}

sm_planner *sm_planner_create(void) { return calloc(1, sizeof(sm_planner)); }

void sm_planner_destroy(sm_planner *pl)
{
    if (!pl)
        return;
    free(pl->sample_block);
    free(pl->map.regions);
    for (int k = 0; k < SM_ARM_MODELS && pl->arms[k].model; k++)
        pl->arms[k].model->destroy(pl->arms[k].state);
    free(pl);
}

static int reserve(sm_planner *pl, int samples)
{
    sm_problem *pb = &pl->prob;
    if (samples <= pl->sample_capacity)
        return 1;
    /* set-up refills every array, so nothing needs carrying over; all the
     * element types are 8-byte aligned */
    size_t n = (size_t)samples;
    char *block = malloc(n * (2 * sizeof *pb->r + 4 * sizeof *pl->map.radius + 2 * sizeof *pl->map.heap));
    if (!block)
        return 0;
    free(pl->sample_block);
    pl->sample_block = block;
    pb->tau = (double *)block;
    pb->r = pb->tau + n;
    pl->map.cover_lo = pb->r + n;
    pl->map.cover_hi = pl->map.cover_lo + n;
    pl->map.radius = pl->map.cover_hi + n;
    pl->map.seed_radius = pl->map.radius + n;
    pl->map.heap = (int *)(pl->map.seed_radius + n);
    pl->map.stalled = pl->map.heap + n;
    pl->sample_capacity = (int)n;
    return 1;
}

/* The state of the request's arm, created the first time it is asked. */
static void *arm_state(sm_planner *pl, const sm_arm_model *model)
{
    int k = 0;
    while (k < SM_ARM_MODELS && pl->arms[k].model && pl->arms[k].model != model)
        k++;
    if (k == SM_ARM_MODELS)
        return NULL;
    if (!pl->arms[k].model) {
        void *state = model->create();
        if (!state)
            return NULL;
        pl->arms[k].model = model;
        pl->arms[k].state = state;
    }
    return pl->arms[k].state;
}

/* Everything that does not depend on a6: the path is sampled once. */
static sm_status setup(sm_planner *pl, const sm_request *req, sm_result *res)
{
    memset(res, 0, sizeof *res);
    res->status = sm_request_validate(req, res->message, sizeof res->message);
    if (res->status != SM_OK)
        return res->status;
    sm_problem *pb = &pl->prob;
    pb->model = sm_arm_model_of(req->robot);
    void *state = arm_state(pl, pb->model);
    if (!state || !reserve(pl, req->num_samples)) {
        snprintf(res->message, sizeof res->message, "out of memory");
        return res->status = SM_INTERNAL;
    }
    pb->duration = req->auto_duration ? 1.0 : req->duration;
    pb->timing = req->timing;
    pb->rates_proven = 0;
    pb->has_joint_limits = req->has_joint_limits;
    /* the shortest duration takes every a6 within the rate limits: they
     * bind only the final plan (finish) */
    pb->has_velocity_limits = req->has_velocity_limits && !req->auto_duration;
    pb->has_acceleration_limits = req->has_acceleration_limits && !req->auto_duration;
    pb->swept = req->swept_checks != 0;
    pb->num_samples = req->num_samples;
    for (int i = 0; i < req->num_samples; i++) {
        double s[4];
        pb->tau[i] = (double)i / (req->num_samples - 1);
        sm_time_scaling(req->timing, pb->tau[i], s);
        pb->r[i] = s[0];
    }
    pl->probe_start = 0;
    pb->probe_start = &pl->probe_start;
    pb->deadline = &pl->deadline;
    pb->map = NULL;
    if (!pb->model->setup(pb, state, req)) {
        snprintf(res->message, sizeof res->message, "out of memory");
        return res->status = SM_INTERNAL;
    }
    for (int end = 0; end < 2; end++) /* a repair's segment, ending on other labels */
        if (pl->end_turns[end])
            *(end ? &pb->theta_f : &pb->theta_i) += SM_TWO_PI * pl->end_turns[end];
    if (!pl->map_off && sm_map_reset(&pl->map, pb, req->ga.a6_min, req->ga.a6_max, req->scan_resolution))
        pb->map = &pl->map;
    return SM_OK;
}

const sm_problem *sm_planner_problem(sm_planner *pl, const sm_request *req, sm_result *res)
{
    return setup(pl, req, res) == SM_OK ? &pl->prob : NULL;
}

/* A candidate the map proves feasible costs no evaluation; one found
 * feasible otherwise grows the map about it.  With the map, or for an arm
 * that asks for it (samples_first), an infeasible candidate is ranked by
 * its flagged samples alone, a fraction of the cost of checking the motion between
 * them too, which only a candidate whose samples are all clear needs. */
static void a6_cost(void *ctx, const double *a6, const sm_cost *bar, sm_cost *cost)
{
    const sm_problem *pb = ctx;
    cost->objective = sm_objective(pb, a6[0]);
    int give_up_after = sm_give_up_after(bar, cost->objective);
    cost->violations = 0;
    if (give_up_after < 0 || sm_map_count(pb, a6[0], &cost->violations))
        return;
    if ((pb->map || pb->model->samples_first) && pb->swept)
        cost->violations = sm_samples_evaluate(pb, a6[0], NULL, give_up_after, NULL);
    if (cost->violations == 0)
        cost->violations = sm_trajectory_evaluate(pb, a6[0], NULL, give_up_after, NULL);
    if (cost->violations == 0)
        sm_map_note_feasible(pb, a6[0]);
}

static void describe_flags(const sm_result *res, char *buf, size_t len)
{
    int first = -1, last = -1;
    char names[128];
    for (int i = 0; i < res->num_samples; i++)
        if (res->samples[i].flags) {
            if (first < 0)
                first = i;
            last = i;
        }
    sm_flag_names(res->flags, names, sizeof names);
    snprintf(buf, len, "%d of %d samples flagged %s, between r = %.4g and r = %.4g",
             res->violations, res->num_samples, names, res->samples[first].r,
             res->samples[last].r);
}

static void describe_turns(const int *turns, int n, char *buf, size_t len)
{
    size_t used = 0;
    for (int j = 0; j < n && used < len; j++)
        used += (size_t)snprintf(buf + used, len - used, "%s%d", j ? ", " : "", turns[j]);
}

static void summarise(const sm_problem *pb, const sm_request *req, int searched, sm_result *res)
{
    int turns[SM_MAX_JOINTS];
    char detail[256];
    res->goal = pb->model->goal(pb, req, res->q_final, turns);
    if (res->violations) {
        describe_flags(res, detail, sizeof detail);
        res->status = SM_INFEASIBLE;
        if (searched && req->solver == SM_SOLVER_EXACT)
            snprintf(res->message, sizeof res->message,
                     "no feasible a6 in [%g, %g] at scan resolution %g; a6 = %.9g, the "
                     "unconstrained optimum: %s",
                     req->ga.a6_min, req->ga.a6_max, req->scan_resolution, res->a6, detail);
        else if (searched)
            snprintf(res->message, sizeof res->message,
                     "no feasible a6 found in [%g, %g]; best a6 = %.9g: %s", req->ga.a6_min,
                     req->ga.a6_max, res->a6, detail);
        else
            snprintf(res->message, sizeof res->message, "a6 = %.9g is infeasible: %s", res->a6,
                     detail);
    } else if (res->goal == SM_GOAL_OTHER_BRANCH) {
        res->status = SM_INFEASIBLE;
        pb->model->goal_missed(res, res->message, sizeof res->message);
    } else if (res->goal == SM_GOAL_WRAPPED) {
        res->status = SM_OK;
        char which[64];
        describe_turns(turns, res->num_joints, which, sizeof which);
        snprintf(res->message, sizeof res->message,
                 "q_final: reached as the same pose with other angle labels: q_final + 2pi * (%s)", which);
    } else {
        res->status = SM_OK;
        snprintf(res->message, sizeof res->message, "ok");
    }
}

/* With auto_duration: the rate limits, left out of the search, now bind
 * at the shortest duration they allow the chosen a6, which is proven for
 * the whole motion. */
static int shortest_duration(sm_problem *pb, const sm_request *req, double a6, sm_result *res, double *lower)
{
    double duration;
    pb->has_velocity_limits = req->has_velocity_limits;
    pb->has_acceleration_limits = req->has_acceleration_limits;
    pb->rates_proven = pb->model->shortest_duration(pb, a6, &duration, lower, &res->duration_joint,
                                                    &res->duration_limit);
    pb->duration = fmax(duration, SM_MIN_DURATION);
    return pb->rates_proven || !pb->model->proves_rates;
}

/* The proof holds, but could not close on what the poses need: say so. */
static void duration_loose(sm_result *res, double lower)
{
    snprintf(res->message, sizeof res->message,
             "ok; duration %.6g s is proven, but the poses found need only %.6g s: between samples the motion "
             "passes near a singular pose, where the proof's bounds on the rates are loose",
             res->duration, lower);
}

/* A plan whose samples pass but whose shortest duration has no proof is
 * not one a controller can run at any duration the planner can vouch for. */
static void duration_unproven(const sm_arm_model *model, sm_result *res)
{
    res->status = SM_INFEASIBLE;
    snprintf(res->message, sizeof res->message,
             "duration: no shortest duration is proven: between two samples the motion passes too near a "
             "singular pose (%s below %g) or out of reach to bound its rates; %.6g s is what the samples "
             "alone need", model->singular_measure, model->singular_guard, res->duration);
}

/* Back to the search's problem (the band reads it after finish). */
static void search_problem(sm_problem *pb, const sm_request *req)
{
    pb->has_velocity_limits = pb->has_acceleration_limits = 0;
    pb->rates_proven = 0;
    pb->duration = req->auto_duration ? 1.0 : req->duration;
}

static unsigned checks_of(const sm_problem *pb)
{
    int rates = pb->has_velocity_limits || pb->has_acceleration_limits;
    return SM_CHECK_SAMPLES | (pb->has_joint_limits ? SM_CHECK_JOINT_LIMITS : 0u) |
           (pb->swept ? SM_CHECK_SWEPT : 0u) | (pb->has_velocity_limits ? SM_CHECK_VELOCITY : 0u) |
           (pb->has_acceleration_limits ? SM_CHECK_ACCELERATION : 0u) |
           (rates && pb->model->proves_rates && (pb->swept || pb->rates_proven) ? SM_CHECK_SWEPT_RATES : 0u);
}

static sm_status finish(sm_planner *pl, const sm_request *req, double a6, int searched,
                        sm_result *res)
{
    sm_problem *pb = &pl->prob;
    res->duration_joint = -1;
    double lower = 0.0;
    int unproven = req->auto_duration && !shortest_duration(pb, req, a6, res, &lower);
    res->duration = pb->duration;
    res->timing = pb->timing;
    res->samples = calloc((size_t)pb->num_samples, sizeof *res->samples);
    if (!res->samples) {
        if (req->auto_duration)
            search_problem(pb, req);
        snprintf(res->message, sizeof res->message, "out of memory");
        return res->status = SM_INTERNAL;
    }
    res->num_samples = pb->num_samples;
    res->robot = req->robot;
    res->num_joints = pb->model->joints;
    res->a6 = a6;
    res->violations = sm_trajectory_evaluate(pb, a6, res->samples, INT_MAX, &res->flags);
    res->objective = sm_objective(pb, a6);
    res->checks = checks_of(pb);
    if (req->auto_duration)
        search_problem(pb, req);
    res->theta_g_initial = pb->theta_i;
    res->theta_g_final = pb->theta_f;
    memcpy(res->q_initial, res->samples[0].q, sizeof res->q_initial);
    memcpy(res->q_final, res->samples[pb->num_samples - 1].q, sizeof res->q_final);
    double q_sum = 0.0; /* non-finite when any joint is */
    for (int j = 0; j < res->num_joints; j++)
        q_sum += res->q_final[j];
    if (!isfinite(res->a6) || !isfinite(res->objective) || !isfinite(q_sum)) {
        snprintf(res->message, sizeof res->message, "the plan has non-finite values (a6 = %g)", res->a6);
        return res->status = SM_INTERNAL;
    }
    summarise(pb, req, searched, res);
    if (unproven && res->status == SM_OK)
        duration_unproven(pb->model, res);
    else if (req->auto_duration && res->status == SM_OK && res->duration > lower * (1.0 + 1e-6) && res->duration > 1e-6)
        duration_loose(res, lower);
    return res->status;
}

/* The paper's GA, optionally refined by NLopt: returns the chosen a6. */
static sm_status solve_ga(sm_planner *pl, const sm_request *req, double *a6, long *evaluations)
{
    sm_ga_outcome ga;
    sm_ga_space space = {1, {req->ga.a6_min}, {req->ga.a6_max}};
    if (sm_ga_minimize(&req->ga, &space, a6_cost, &pl->prob, &pl->deadline, pl->progress, pl->progress_ctx,
                       &ga) != SM_OK)
        return SM_INTERNAL;
    *a6 = ga.best_x[0];
    *evaluations = ga.evaluations;
    if (req->solver == SM_SOLVER_GA_NLOPT && !sm_deadline_passed(&pl->deadline)) {
        sm_refine_outcome ref;
        sm_refine(&pl->prob, req->ga.a6_min, req->ga.a6_max, &ga, &ref);
        *evaluations += ref.evaluations;
        if (ref.feasible)
            *a6 = ref.a6;
    }
    return SM_OK;
}

/* A band the deadline cut short would be wrong (its later intervals
 * missing, or ended early), so none is given then. */
static void feasible_band(sm_planner *pl, const sm_request *req, sm_result *res)
{
    long evaluations = 0;
    if (sm_deadline_passed(&pl->deadline))
        return;
    int count = sm_feasible_band(&pl->prob, req->ga.a6_min, req->ga.a6_max, req->scan_resolution,
                                 res->intervals, SM_MAX_INTERVALS, &evaluations, &res->intervals_truncated);
    res->evaluations += evaluations;
    if (sm_deadline_passed(&pl->deadline)) {
        memset(res->intervals, 0, sizeof res->intervals);
        res->intervals_truncated = 0;
        return;
    }
    res->num_intervals = count;
    res->interval_resolution = req->scan_resolution;
}

void sm_planner_progress(const sm_planner *pl, sm_progress_fn *fn, void **ctx)
{
    *fn = pl->progress;
    *ctx = pl->progress_ctx;
}

/* The request's solver's a6, with its evaluations added to *evaluations. */
static sm_status search(sm_planner *pl, const sm_request *req, double *a6, long *evaluations)
{
    long used = 0;
    if (req->solver == SM_SOLVER_FIXED) {
        *a6 = req->a6;
        used = 1;
    } else if (req->solver == SM_SOLVER_EXACT) {
        sm_exact_outcome ex;
        sm_exact_minimize(&pl->prob, req->ga.a6_min, req->ga.a6_max, req->scan_resolution, &ex);
        *a6 = ex.a6;
        used = ex.evaluations;
    } else if (solve_ga(pl, req, a6, &used) != SM_OK) {
        return SM_INTERNAL;
    }
    *evaluations += used;
    return SM_OK;
}

/* When the arm finds that the plan's search tested less than the plan
 * itself (recheck), the search runs once more, as the arm has set it to,
 * without the map, whose proofs do not cover what the arm added. */
static int search_again(sm_planner *pl, const sm_request *req, double a6, sm_result *res)
{
    sm_problem *pb = &pl->prob;
    if (!pb->model->recheck || req->solver == SM_SOLVER_FIXED || !pb->model->recheck(pb, a6, res))
        return 0;
    pb->map = NULL;
    pl->probe_start = 0;
    sm_result_free(res);
    memset(res, 0, sizeof *res);
    return 1;
}

sm_status sm_planner_solve_plain(sm_planner *pl, const sm_request *req, sm_result *res)
{
    double start = sm_seconds_now(), a6 = 0.0;
    long evaluations = 0;
    if (setup(pl, req, res) != SM_OK)
        return res->status;
    do {
        if (search(pl, req, &a6, &evaluations) != SM_OK) {
            snprintf(res->message, sizeof res->message, "out of memory");
            return res->status = SM_INTERNAL;
        }
        finish(pl, req, a6, req->solver != SM_SOLVER_FIXED, res);
    } while (search_again(pl, req, a6, res));
    res->solver = req->solver;
    res->evaluations = evaluations;
    if (req->feasible_intervals)
        feasible_band(pl, req, res);
    res->solve_seconds = sm_seconds_now() - start;
    return res->status;
}

sm_status sm_planner_evaluate(sm_planner *pl, const sm_request *req, double a6, sm_result *res)
{
    double start = sm_seconds_now();
    if (setup(pl, req, res) != SM_OK)
        return res->status;
    if (!isfinite(a6)) {
        snprintf(res->message, sizeof res->message, "a6: must be finite");
        return res->status = SM_INVALID;
    }
    finish(pl, req, a6, 0, res);
    res->solver = req->solver;
    res->evaluations = 1;
    if (req->feasible_intervals)
        feasible_band(pl, req, res);
    res->solve_seconds = sm_seconds_now() - start;
    return res->status;
}
