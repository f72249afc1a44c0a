/* Request defaults and the one validation step every front end shares. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "sm_internal.h"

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

/* The default link radii and the iiwa's joint limits in degrees
 * (docs/seven-joint.md §2, §6). */
static const double srs_link_radius[4] = {0.10, 0.10, 0.09, 0.07};
static const double iiwa_limit_deg[7] = {170, 120, 170, 120, 170, 120, 175};

void sm_request_set_robot(sm_request *req, sm_robot robot)
{
    sm_srs_request *s = &req->srs;
    req->robot = robot;
    if (robot == SM_ROBOT_PLANAR3R)
        return;
    const sm_srs *arm = robot == SM_ROBOT_IIWA7 ? &SM_IIWA7 : &SM_IIWA14;
    if (robot != SM_ROBOT_SRS) {
        s->d_bs = arm->d_bs, s->d_se = arm->d_se, s->d_ew = arm->d_ew, s->d_wf = arm->d_wf;
        for (int j = 0; j < 7; j++) {
            s->joint_max[j] = iiwa_limit_deg[j] * SM_PI / 180.0;
            s->joint_min[j] = -s->joint_max[j];
        }
    }
    req->has_joint_limits = robot != SM_ROBOT_SRS;
    memcpy(s->link_radius, srs_link_radius, sizeof s->link_radius);
    req->pose_tolerance = 1e-3;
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


static int all_within(const double *v, int n, double limit)
{
    for (int i = 0; i < n; i++)
        if (!sm_within(v[i], limit))
            return 0;
    return 1;
}

static int point_within(sm_vec2 p) { return sm_within(p.x, SM_MAX_LENGTH) && sm_within(p.y, SM_MAX_LENGTH); }

static sm_status validate_obstacle(const sm_obstacle *o, int i, char *msg, size_t len)
{
    char why[160];
    if (o->kind == SM_OBSTACLE_CIRCLE) {
        if (!point_within(o->center))
            FAIL("obstacles[%d].center: must be finite, at most %g in size", i, SM_MAX_LENGTH);
        if (!sm_within(o->radius, SM_MAX_LENGTH) || o->radius <= 0.0)
            FAIL("obstacles[%d].radius: must be > 0 and at most %g, got %g", i, SM_MAX_LENGTH, o->radius);
        return SM_OK;
    }
    if (o->kind != SM_OBSTACLE_POLYGON)
        FAIL("obstacles[%d].kind: must be circle or polygon", i);
    if (o->num_vertices < 3 || o->num_vertices > SM_MAX_VERTICES)
        FAIL("obstacles[%d].vertices: a polygon has 3 to %d vertices, got %d", i, SM_MAX_VERTICES,
             o->num_vertices);
    for (int k = 0; k < o->num_vertices; k++)
        if (!point_within(o->vertices[k]))
            FAIL("obstacles[%d].vertices[%d]: must be finite, at most %g in size", i, k, SM_MAX_LENGTH);
    if (!sm_polygon_is_convex(o->vertices, o->num_vertices, why, sizeof why))
        FAIL("obstacles[%d].vertices: %s", i, why);
    return SM_OK;
}

sm_status sm_obstacles_validate(const sm_obstacle *obstacles, int count, char *msg, size_t len)
{
    if (count < 0 || count > SM_MAX_OBSTACLES)
        FAIL("obstacles: at most %d, got %d", SM_MAX_OBSTACLES, count);
    if (count > 0 && !obstacles)
        FAIL("obstacles: missing");
    for (int i = 0; i < count; i++) {
        sm_status st = validate_obstacle(&obstacles[i], i, msg, len);
        if (st != SM_OK)
            return st;
    }
    return SM_OK;
}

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
 * obstacles' share of a sample's cost (twice that with swept checks): the
 * solver's evaluations (the GA's and the refinement's, or a full scan of a6
 * for exact) plus the band's scan, times the samples, REPAIR_PLANS times
 * over with repair. */
static double request_work(const sm_request *req, double *scans)
{
    double per_sample = 1.0;
    for (int j = 0; j < req->num_obstacles && req->robot == SM_ROBOT_PLANAR3R; j++)
        per_sample += (req->swept_checks ? 2.0 : 1.0) *
                      (1.0 + (req->obstacles[j].kind == SM_OBSTACLE_POLYGON ? req->obstacles[j].num_vertices / 8.0 : 0.0));
    /* a seven-joint sample costs some five planar ones, and each obstacle
     * four links' tests */
    if (req->robot != SM_ROBOT_PLANAR3R)
        per_sample = 5.0 + (req->swept_checks ? 2.0 : 1.0) * 4.0 * req->srs.num_obstacles;
    double grid = (req->ga.a6_max - req->ga.a6_min) / req->scan_resolution + 1.0;
    double ga = req->solver == SM_SOLVER_EXACT   ? 0.0
                : req->solver == SM_SOLVER_FIXED ? 1.0
                                                 : (double)req->ga.population * req->ga.generations + 300.0;
    *scans = (req->solver == SM_SOLVER_EXACT ? grid : 0.0) + (req->feasible_intervals ? grid : 0.0);
    return (ga + *scans) * req->num_samples * per_sample * (req->repair ? REPAIR_PLANS : 1.0);
}

static sm_status validate_work(const sm_request *req, char *msg, size_t len)
{
    double scans, work = request_work(req, &scans);
    if (work <= MAX_WORK)
        return SM_OK;
    FAIL("%s: the request would take some %.3g weighted sample evaluations, more than %g: fewer "
         "samples, generations or obstacles, or a coarser scan_resolution",
         scans * req->num_samples > work / 2 ? "scan_resolution" : "ga.generations", work, MAX_WORK);
}

sm_vec2 sm_path_start(const sm_request *req)
{
    return req->path_kind == SM_PATH_SPLINE ? req->waypoints[0] : req->control_points[0];
}

sm_vec2 sm_path_end(const sm_request *req)
{
    return req->path_kind == SM_PATH_SPLINE ? req->waypoints[req->num_waypoints - 1]
                                            : req->control_points[req->num_control_points - 1];
}


static sm_status validate_path(const sm_request *req, char *msg, size_t len)
{
    char why[128];
    if (req->path_kind == SM_PATH_SPLINE) {
        int bad = sm_waypoints_check(req->waypoints, req->num_waypoints, why, sizeof why);
        if (bad == -1)
            FAIL("path.points: %s", why);
        if (bad >= 0)
            FAIL("path.points[%d]: %s", bad, why);
        return SM_OK;
    }
    if (req->path_kind != SM_PATH_BEZIER)
        FAIL("path.kind: must be bezier or spline, got %d", (int)req->path_kind);
    if (req->num_control_points < 2 || req->num_control_points > SM_MAX_CONTROL_POINTS)
        FAIL("control_points: need 2 to %d points (degree 1 to %d), got %d", SM_MAX_CONTROL_POINTS,
             SM_MAX_CONTROL_POINTS - 1, req->num_control_points);
    for (int k = 0; k < req->num_control_points; k++)
        if (!point_within(req->control_points[k]))
            FAIL("control_points[%d]: must be finite, at most %g in size", k, SM_MAX_LENGTH);
    return SM_OK;
}

/* The start (goal) configuration must put the end effector on the path's
 * first (last) point. */
static sm_status validate_pose(const sm_request *req, const double q[3], sm_vec2 target,
                               const char *field, const char *point, char *msg, size_t len)
{
    sm_arm arm = {req->link_length[0], req->link_length[1], req->link_length[2]};
    sm_vec2 at = sm_fk(&arm, q, NULL);
    double miss = hypot(at.x - target.x, at.y - target.y);
    if (miss > req->pose_tolerance)
        FAIL("%s: puts the end effector at (%.6g, %.6g), %.4g from %s = (%.6g, %.6g); "
             "pose_tolerance is %g",
             field, at.x, at.y, miss, point, target.x, target.y, req->pose_tolerance);
    return SM_OK;
}

static sm_status validate_rate_limits(const char *field, const double *max, char *msg, size_t len)
{
    for (int j = 0; j < 3; j++)
        if (!(max[j] > 0.0) || !sm_within(max[j], SM_MAX_LENGTH))
            FAIL("%s[%d]: must be > 0 and at most %g, got %g", field, j, SM_MAX_LENGTH, max[j]);
    return SM_OK;
}

static sm_status validate_arm(const sm_request *req, char *msg, size_t len)
{
    for (int j = 0; j < 3; j++)
        if (!sm_within(req->link_length[j], SM_MAX_LENGTH) || req->link_length[j] <= 0.0)
            FAIL("links[%d]: must be > 0 and at most %g, got %g", j, SM_MAX_LENGTH, req->link_length[j]);
    if (!sm_within(req->link_radius, SM_MAX_LENGTH) || req->link_radius < 0.0)
        FAIL("link_radius: must be >= 0 and at most %g, got %g", SM_MAX_LENGTH, req->link_radius);
    if (!sm_within(req->clearance, SM_MAX_LENGTH) || req->clearance < 0.0)
        FAIL("clearance: must be >= 0 and at most %g, got %g", SM_MAX_LENGTH, req->clearance);
    for (int j = 0; j < 3 && req->has_joint_limits; j++) {
        if (!sm_within(req->joint_min[j], SM_MAX_ANGLE))
            FAIL("joint_limits.min[%d]: must be finite, within +-%g rad, got %g", j, SM_MAX_ANGLE, req->joint_min[j]);
        if (!sm_within(req->joint_max[j], SM_MAX_ANGLE))
            FAIL("joint_limits.max[%d]: must be finite, within +-%g rad, got %g", j, SM_MAX_ANGLE, req->joint_max[j]);
        if (!(req->joint_min[j] < req->joint_max[j]))
            FAIL("joint_limits.min[%d]: must be below joint_limits.max[%d]", j, j);
    }
    if (req->has_velocity_limits &&
        validate_rate_limits("velocity_limits", req->velocity_max, msg, len) != SM_OK)
        return SM_INVALID;
    if (req->has_acceleration_limits &&
        validate_rate_limits("acceleration_limits", req->acceleration_max, msg, len) != SM_OK)
        return SM_INVALID;
    return SM_OK;
}

static sm_status validate_planar(const sm_request *req, char *msg, size_t len)
{
    sm_status st;
    if ((st = validate_arm(req, msg, len)) != SM_OK)
        return st;
    if ((st = validate_path(req, msg, len)) != SM_OK)
        return st;
    if (!all_within(req->q_initial, 3, SM_MAX_ANGLE))
        FAIL("q_initial: must be finite, within +-%g rad", SM_MAX_ANGLE);
    if (!all_within(req->q_final, 3, SM_MAX_ANGLE))
        FAIL("q_final: must be finite, within +-%g rad", SM_MAX_ANGLE);
    return SM_OK;
}

static sm_status validate_planar_poses(const sm_request *req, char *msg, size_t len)
{
    sm_status st;
    int spline = req->path_kind == SM_PATH_SPLINE;
    if ((st = validate_pose(req, req->q_initial, sm_path_start(req), "q_initial", spline ? "path.points[0]" : "B0",
                            msg, len)) != SM_OK)
        return st;
    char end[32];
    snprintf(end, sizeof end, spline ? "path.points[%d]" : "B%d",
             (spline ? req->num_waypoints : req->num_control_points) - 1);
    return validate_pose(req, req->q_final, sm_path_end(req), "q_final", end, msg, len);
}

sm_status sm_request_validate(const sm_request *req, char *msg, size_t len)
{
    sm_status st;
    if (req->robot != SM_ROBOT_PLANAR3R && req->robot != SM_ROBOT_IIWA14 && req->robot != SM_ROBOT_IIWA7 &&
        req->robot != SM_ROBOT_SRS)
        FAIL("robot: unknown robot %d", (int)req->robot);
    int planar = req->robot == SM_ROBOT_PLANAR3R;
    if ((st = planar ? validate_planar(req, msg, len) : sm_srs_request_validate(req, msg, len)) != SM_OK)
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
    if (planar && (st = sm_obstacles_validate(req->obstacles, req->num_obstacles, msg, len)) != SM_OK)
        return st;
    if ((st = validate_solver(req, msg, len)) != SM_OK)
        return st;
    if ((st = validate_ga(&req->ga, msg, len)) != SM_OK)
        return st;
    if (!(req->scan_resolution > 0.0) || !sm_within(req->scan_resolution, MAX_A6))
        FAIL("scan_resolution: must be > 0, got %g", req->scan_resolution);
    if (req->deadline_ms < 0 || req->deadline_ms > SM_MAX_DEADLINE_MS)
        FAIL("deadline_ms: must be 0 (none) to %d ms, got %d", SM_MAX_DEADLINE_MS, req->deadline_ms);
    if ((st = validate_work(req, msg, len)) != SM_OK)
        return st;
    return planar ? validate_planar_poses(req, msg, len) : sm_srs_poses_validate(req, msg, len);
}
