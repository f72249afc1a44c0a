/* The planar arm's part of request validation (its model's validate and
 * validate_poses slots): every message starts with the field's name as
 * the JSON spells it. */
#include <math.h>
#include <stdio.h>

#include "collision.h"
#include "core.h"
#include "path.h"
#include "planar.h"

#define FAIL(...) return snprintf(msg, len, __VA_ARGS__), SM_INVALID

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
    if (!sm_planar_polygon_is_convex(o->vertices, o->num_vertices, why, sizeof why))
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

sm_status sm_planar_request_validate(const sm_request *req, char *msg, size_t len)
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
    return sm_obstacles_validate(req->obstacles, req->num_obstacles, msg, len);
}

sm_status sm_planar_poses_validate(const sm_request *req, char *msg, size_t len)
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

/* A sample's cost in request_work's units: 1, plus each obstacle's test
 * (a polygon's growing with its vertices), twice with swept checks. */
double sm_planar_sample_work(const sm_request *req)
{
    double per_sample = 1.0;
    for (int j = 0; j < req->num_obstacles; j++)
        per_sample += (req->swept_checks ? 2.0 : 1.0) *
                      (1.0 + (req->obstacles[j].kind == SM_OBSTACLE_POLYGON
                                  ? req->obstacles[j].num_vertices / 8.0
                                  : 0.0));
    return per_sample;
}
