/* Request defaults and the one validation step every front end shares. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "arm.h"
#include "core.h"

const char *sm_status_name(sm_status status)
{
    switch (status) {
    case SM_OK: return "ok";
    case SM_INFEASIBLE: return "infeasible";
    case SM_TIMEOUT: return "timeout";
    case SM_INVALID: return "invalid";
    default: return "internal";
    }
}

const char *sm_solver_name(sm_solver solver)
{
    switch (solver) {
    case SM_SOLVER_GA: return "ga";
    case SM_SOLVER_GA_NLOPT: return "ga+nlopt";
    case SM_SOLVER_EXACT: return "exact";
    case SM_SOLVER_FIXED: return "fixed";
    default: return "unknown";
    }
}

int sm_solver_from_name(const char *name, sm_solver *out)
{
    static const sm_solver all[] = {SM_SOLVER_GA, SM_SOLVER_GA_NLOPT, SM_SOLVER_EXACT, SM_SOLVER_FIXED};
    for (size_t k = 0; name && k < sizeof all / sizeof all[0]; k++)
        if (strcmp(name, sm_solver_name(all[k])) == 0) {
            *out = all[k];
            return 1;
        }
    return 0;
}

/* Bit k of bits named names[k], joined by '|'. */
static void bit_names(unsigned bits, const char *const *names, unsigned count, char *buf, size_t len)
{
    size_t used = 0;
    buf[0] = '\0';
    for (unsigned k = 0; k < count; k++)
        if (bits & (1u << k) && used < len)
            used += (size_t)snprintf(buf + used, len - used, "%s%s", used ? "|" : "", names[k]);
}

void sm_flag_names(unsigned flags, char *buf, size_t len)
{
    static const char *const names[] = {"UNREACHABLE", "COLLISION", "JOINT_LIMIT", "SINGULAR",
                                        "SWEPT_COLLISION", "VELOCITY_LIMIT", "ACCEL_LIMIT"};
    bit_names(flags, names, sizeof names / sizeof names[0], buf, len);
}

void sm_check_names(unsigned checks, char *buf, size_t len)
{
    static const char *const names[] = {"samples", "joint_limits", "swept", "velocity", "acceleration", "swept_rates"};
    bit_names(checks, names, sizeof names / sizeof names[0], buf, len);
}

void sm_request_init(sm_request *req)
{
    memset(req, 0, sizeof *req);
    req->link_length[0] = 30.0;
    req->link_length[1] = 30.0;
    req->link_length[2] = 20.0;
    req->pose_tolerance = 0.05;
    req->num_samples = 201;
    req->duration = 1.0;
    req->solver = SM_SOLVER_GA_NLOPT;
    req->scan_resolution = SM_DEFAULT_SCAN_RESOLUTION;
    req->swept_checks = 1;
    req->ga.population = 20;
    req->ga.generations = 100;
    req->ga.selection_rate = 0.5;
    req->ga.mutation_rate = 0.4;
    req->ga.a6_min = -200.0;
    req->ga.a6_max = 200.0;
    req->ga.seed = 0;
}

void sm_request_set_robot(sm_request *req, sm_robot robot)
{
    req->robot = robot;
    const sm_arm_model *model = sm_arm_model_of(robot);
    if (model && model->robot_defaults)
        model->robot_defaults(req);
}

const char *sm_repair_name(sm_repair_kind kind)
{
    switch (kind) {
    case SM_REPAIR_NONE: return "none";
    case SM_REPAIR_LABELS: return "labels";
    case SM_REPAIR_SELF_MOTION: return "self_motion";
    default: return "other_branch";
    }
}

void sm_result_free(sm_result *res)
{
    free(res->samples);
    free(res->pre_samples);
    free(res->post_samples);
    res->samples = res->pre_samples = res->post_samples = NULL;
    res->num_samples = res->num_pre_samples = res->num_post_samples = 0;
}

#define FAIL(...) return snprintf(msg, len, __VA_ARGS__), SM_INVALID

#define MAX_A6 1e6
/* Work one request may ask for, in sample evaluations weighted by what the
 * obstacles add to a sample (see request_work): about two minutes on the
 * 2-core machine this was measured on (some 40 ns a unit). */
#define MAX_WORK 3e9
/* What a repair may cost, in plans: the request's own, four relabellings,
 * three GA runs over the ends, and all of it again on the other branch. */
#define REPAIR_PLANS 16.0




static sm_status validate_ga(const sm_ga_params *ga, char *msg, size_t len)
{
    if (ga->population < 2 || ga->population > 10000)
        FAIL("ga.population: must be 2 to 10000, got %d", ga->population);
    if (ga->generations < 1 || ga->generations > 1000000)
        FAIL("ga.generations: must be 1 to 1000000, got %d", ga->generations);
    if ((double)ga->population * ga->generations > SM_MAX_GA_EVALUATIONS)
        FAIL("ga.generations: population x generations must be at most %g, got %d x %d",
             (double)SM_MAX_GA_EVALUATIONS, ga->population, ga->generations);

    if (!(ga->selection_rate > 0.0 && ga->selection_rate <= 1.0))
        FAIL("ga.selection_rate: must be in (0, 1], got %g", ga->selection_rate);
    if (!(ga->mutation_rate >= 0.0 && ga->mutation_rate <= 1.0))
        FAIL("ga.mutation_rate: must be in [0, 1], got %g", ga->mutation_rate);
    if (!sm_within(ga->a6_max, MAX_A6) && sm_within(ga->a6_min, MAX_A6))
        FAIL("ga.a6_max: a6_min < a6_max, both within +-%g, got %g", MAX_A6, ga->a6_max);
    if (!sm_within(ga->a6_min, MAX_A6) || !(ga->a6_min < ga->a6_max))
        FAIL("ga.a6_min: a6_min < a6_max, both within +-%g, got %g", MAX_A6, ga->a6_min);
    return SM_OK;
}

static sm_status validate_solver(const sm_request *req, char *msg, size_t len)
{
    if (req->solver != SM_SOLVER_GA && req->solver != SM_SOLVER_GA_NLOPT && req->solver != SM_SOLVER_EXACT &&
        req->solver != SM_SOLVER_FIXED)
        FAIL("solver: unknown solver %d", (int)req->solver);
    if (req->solver != SM_SOLVER_FIXED)
        return SM_OK;
    if (!sm_within(req->a6, MAX_A6))
        FAIL("a6: must be finite, within +-%g, got %g", MAX_A6, req->a6);
    /* A repair searches the ends together with a6; a fixed a6 leaves it
     * nothing to search with, so asking for both is a contradiction. */
    if (req->repair)
        FAIL("repair: needs a solver that searches a6 (ga, ga+nlopt or exact), not fixed");
    return SM_OK;
}

/* What a request costs, in sample evaluations, each weighted by the
 * arm's weight of a sample (sample_work: its obstacles' share): the
 * solver's evaluations (the GA's and the refinement's, or a full scan of a6
 * for exact) plus the band's scan, times the samples, REPAIR_PLANS times
 * over with repair. */
static double request_work(const sm_arm_model *model, const sm_request *req, double *scans)
{
    double per_sample = model->sample_work(req);
    double grid = (req->ga.a6_max - req->ga.a6_min) / req->scan_resolution + 1.0;
    double ga = req->solver == SM_SOLVER_EXACT   ? 0.0
                : req->solver == SM_SOLVER_FIXED ? 1.0
                                                 : (double)req->ga.population * req->ga.generations + 300.0;
    *scans = (req->solver == SM_SOLVER_EXACT ? grid : 0.0) + (req->feasible_intervals ? grid : 0.0);
    return (ga + *scans) * req->num_samples * per_sample * (req->repair ? REPAIR_PLANS : 1.0);
}

static sm_status validate_work(const sm_arm_model *model, const sm_request *req, char *msg, size_t len)
{
    double scans, work = request_work(model, req, &scans);
    if (work <= MAX_WORK)
        return SM_OK;
    FAIL("%s: the request would take some %.3g weighted sample evaluations, more than %g: fewer "
         "samples, generations or obstacles, or a coarser scan_resolution",
         scans * req->num_samples > work / 2 ? "scan_resolution" : "ga.generations", work, MAX_WORK);
}




sm_status sm_request_validate(const sm_request *req, char *msg, size_t len)
{
    sm_status st;
    const sm_arm_model *model = sm_arm_model_of(req->robot);
    if (!model)
        FAIL("robot: unknown robot %d", (int)req->robot);
    if ((st = model->validate(req, msg, len)) != SM_OK)
        return st;
    if (!sm_within(req->pose_tolerance, SM_MAX_LENGTH) || req->pose_tolerance <= 0.0)
        FAIL("pose_tolerance: must be > 0 and at most %g, got %g", SM_MAX_LENGTH, req->pose_tolerance);
    if (req->num_samples < 2 || req->num_samples > SM_MAX_SAMPLES)
        FAIL("num_samples: must be 2 to %d, got %d", SM_MAX_SAMPLES, req->num_samples);
    if (req->timing != SM_TIMING_REST_TO_REST && req->timing != SM_TIMING_LINEAR)
        FAIL("timing: must be rest_to_rest or linear, got %d", (int)req->timing);
    if (req->auto_duration && !req->has_velocity_limits && !req->has_acceleration_limits)
        FAIL("duration: \"auto\" needs velocity_limits or acceleration_limits to bound it");
    if (!req->auto_duration && !(req->duration >= SM_MIN_DURATION && req->duration <= 1e6))
        FAIL("duration: must be 1e-6 to 1e6 s, got %g", req->duration);
    if ((st = validate_solver(req, msg, len)) != SM_OK)
        return st;
    if ((st = validate_ga(&req->ga, msg, len)) != SM_OK)
        return st;
    if (!(req->scan_resolution > 0.0) || !sm_within(req->scan_resolution, MAX_A6))
        FAIL("scan_resolution: must be > 0, got %g", req->scan_resolution);
    if (req->deadline_ms < 0 || req->deadline_ms > SM_MAX_DEADLINE_MS)
        FAIL("deadline_ms: must be 0 (none) to %d ms, got %d", SM_MAX_DEADLINE_MS, req->deadline_ms);
    if ((st = validate_work(model, req, msg, len)) != SM_OK)
        return st;
    return model->validate_poses(req, msg, len);
}
