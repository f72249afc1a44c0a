/* The seven-joint arm's part of request validation (its model's slots):
 * every message starts with the field's name as the JSON spells it. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "core.h"
#include "path.h"
#include "srs.h"
#include "srs_model.h"
#include "vec3.h"

#define FAIL(...) return snprintf(msg, len, __VA_ARGS__), SM_INVALID

static int point_within(sm_vec3 p) { return sm_within(p.x, SM_MAX_LENGTH) && sm_within(p.y, SM_MAX_LENGTH) && sm_within(p.z, SM_MAX_LENGTH); }

static sm_status validate_lengths(const sm_request *req, char *msg, size_t len)
{
    const sm_srs_request *s = &req->srs;
    const double d[4] = {s->d_bs, s->d_se, s->d_ew, s->d_wf};
    static const char *const names[4] = {"d_bs", "d_se", "d_ew", "d_wf"};
    for (int k = 0; k < 4 && req->robot == SM_ROBOT_SRS; k++)
        if (!sm_within(d[k], SM_MAX_LENGTH) || d[k] < 0.0 || (d[k] == 0.0 && (k == 1 || k == 2)))
            FAIL("robot.%s: must be %s and at most %g, got %g", names[k], k == 1 || k == 2 ? "> 0" : ">= 0",
                 SM_MAX_LENGTH, d[k]);
    for (int k = 0; k < 4; k++)
        if (!sm_within(s->link_radius[k], SM_MAX_LENGTH) || s->link_radius[k] < 0.0)
            FAIL("link_radii[%d]: must be >= 0 and at most %g, got %g", k, SM_MAX_LENGTH, s->link_radius[k]);
    if (!sm_within(req->clearance, SM_MAX_LENGTH) || req->clearance < 0.0)
        FAIL("clearance: must be >= 0 and at most %g, got %g", SM_MAX_LENGTH, req->clearance);
    return SM_OK;
}

static const char *points_key(const sm_request *req)
{
    return req->path_kind == SM_PATH_SPLINE ? "path.points" : "path.control_points";
}

static sm_status validate_path3(const sm_request *req, char *msg, size_t len)
{
    const sm_srs_request *s = &req->srs;
    int spline = req->path_kind == SM_PATH_SPLINE, max = spline ? SM_MAX_WAYPOINTS : SM_MAX_CONTROL_POINTS;
    char why[128];
    if (!spline && req->path_kind != SM_PATH_BEZIER)
        FAIL("path.kind: must be bezier or spline, got %d", (int)req->path_kind);
    if (s->num_points < 2 || s->num_points > max)
        FAIL("%s: need 2 to %d [x, y, z] points, got %d", points_key(req), max, s->num_points);
    for (int k = 0; k < s->num_points; k++)
        if (!point_within(s->points[k]))
            FAIL("%s[%d]: must be finite, at most %g in size", points_key(req), k, SM_MAX_LENGTH);
    int bad = spline ? sm_waypoints3_check(s->points, s->num_points, why, sizeof why) : -2;
    if (bad >= 0)
        FAIL("path.points[%d]: %s", bad, why);
    return SM_OK;
}

static sm_status validate_limits(const char *field, const double *v, int positive, const double *below, char *msg,
                                 size_t len)
{
    for (int j = 0; j < 7; j++) {
        if (!sm_within(v[j], positive ? SM_MAX_LENGTH : SM_MAX_ANGLE) || (positive && !(v[j] > 0.0)))
            FAIL("%s[%d]: must be %s, got %g", field, j, positive ? "> 0 and finite" : "finite, within +-1e3 rad",
                 v[j]);
        if (below && !(below[j] < v[j]))
            FAIL("joint_limits.min[%d]: must be below joint_limits.max[%d]", j, j);
    }
    return SM_OK;
}

static sm_status validate_obstacle3(const sm_obstacle3 *o, int i, char *msg, size_t len)
{
    if (o->kind == SM_OBSTACLE3_SPHERE || o->kind == SM_OBSTACLE3_BOX) {
        if (!point_within(o->center))
            FAIL("obstacles[%d].center: must be finite, at most %g in size", i, SM_MAX_LENGTH);
    }
    if (o->kind == SM_OBSTACLE3_SPHERE) {
        if (!sm_within(o->radius, SM_MAX_LENGTH) || !(o->radius > 0.0))
            FAIL("obstacles[%d].radius: must be > 0 and at most %g, got %g", i, SM_MAX_LENGTH, o->radius);
        return SM_OK;
    }
    if (o->kind == SM_OBSTACLE3_BOX) {
        sm_vec3 h = o->half_extents;
        if (!point_within(h) || !(h.x > 0.0 && h.y > 0.0 && h.z > 0.0))
            FAIL("obstacles[%d].half_extents: must be > 0 and at most %g", i, SM_MAX_LENGTH);
        if (!(sm_within(o->rpy.x, SM_MAX_ANGLE) && sm_within(o->rpy.y, SM_MAX_ANGLE) && sm_within(o->rpy.z, SM_MAX_ANGLE)))
            FAIL("obstacles[%d].rpy: must be finite, within +-%g rad", i, SM_MAX_ANGLE);
        return SM_OK;
    }
    if (o->kind != SM_OBSTACLE3_HULL)
        FAIL("obstacles[%d].kind: must be sphere, box or hull", i);
    if (o->num_vertices < 4 || o->num_vertices > SM_MAX_VERTICES)
        FAIL("obstacles[%d].vertices: a hull has 4 to %d vertices, got %d", i, SM_MAX_VERTICES, o->num_vertices);
    for (int k = 0; k < o->num_vertices; k++)
        if (!point_within(o->vertices[k]))
            FAIL("obstacles[%d].vertices[%d]: must be finite, at most %g in size", i, k, SM_MAX_LENGTH);
    return SM_OK;
}

sm_status sm_obstacles3_validate(const sm_obstacle3 *obstacles, int count, char *msg, size_t len)
{
    if (count < 0 || count > SM_MAX_OBSTACLES)
        FAIL("obstacles: at most %d, got %d", SM_MAX_OBSTACLES, count);
    if (count > 0 && !obstacles)
        FAIL("obstacles: missing");
    for (int i = 0; i < count; i++) {
        sm_status st = validate_obstacle3(&obstacles[i], i, msg, len);
        if (st != SM_OK)
            return st;
    }
    return SM_OK;
}

static sm_status validate_obstacles3(const sm_request *req, char *msg, size_t len)
{
    if (req->num_obstacles)
        FAIL("obstacles: robot %s takes spheres, boxes and hulls (sm_srs_request.obstacles), not the planar "
             "arm's circles and polygons", sm_robot_name(req->robot));
    return sm_obstacles3_validate(req->srs.obstacles, req->srs.num_obstacles, msg, len);
}

static char sign_char(int g) { return g < 0 ? '-' : '+'; }

sm_status sm_srs_request_validate(const sm_request *req, char *msg, size_t len)
{
    const sm_srs_request *s = &req->srs;
    sm_status st;
    if ((st = validate_lengths(req, msg, len)) != SM_OK || (st = validate_path3(req, msg, len)) != SM_OK)
        return st;
    for (int j = 0; j < 7; j++) {
        if (!sm_within(s->q_initial[j], SM_MAX_ANGLE))
            FAIL("q_initial[%d]: must be finite, within +-%g rad", j, SM_MAX_ANGLE);
        if (!sm_within(s->q_final[j], SM_MAX_ANGLE))
            FAIL("q_final[%d]: must be finite, within +-%g rad", j, SM_MAX_ANGLE);
    }
    sm_srs_config a = sm_srs_config_of(s->q_initial), b = sm_srs_config_of(s->q_final);
    if (a.gc2 != b.gc2 || a.gc4 != b.gc4 || a.gc6 != b.gc6)
        FAIL("q_final: its global configuration (the signs of q2, q4, q6) is (%c, %c, %c), q_initial's (%c, %c, %c): "
             "a plan keeps its start's, since changing one passes a singular pose",
             sign_char(b.gc2), sign_char(b.gc4), sign_char(b.gc6), sign_char(a.gc2), sign_char(a.gc4), sign_char(a.gc6));
    if (req->has_joint_limits && ((st = validate_limits("joint_limits.min", s->joint_min, 0, NULL, msg, len)) != SM_OK ||
                                  (st = validate_limits("joint_limits.max", s->joint_max, 0, s->joint_min, msg, len)) != SM_OK))
        return st;
    if (req->has_velocity_limits && (st = validate_limits("velocity_limits", s->velocity_max, 1, NULL, msg, len)) != SM_OK)
        return st;
    if (req->has_acceleration_limits &&
        (st = validate_limits("acceleration_limits", s->acceleration_max, 1, NULL, msg, len)) != SM_OK)
        return st;
    return validate_obstacles3(req, msg, len);
}

static sm_srs arm_of(const sm_request *req)
{
    const sm_srs_request *s = &req->srs;
    if (req->robot == SM_ROBOT_IIWA14)
        return SM_IIWA14;
    if (req->robot == SM_ROBOT_IIWA7)
        return SM_IIWA7;
    return (sm_srs){s->d_bs, s->d_se, s->d_ew, s->d_wf};
}

/* The flange of q must be on the path's end point k. */
static sm_status validate_pose3(const sm_request *req, const double q[7], int k, const char *field, char *msg,
                                size_t len)
{
    sm_srs arm = arm_of(req);
    sm_srs_skeleton sk;
    sm_srs_fk(&arm, q, &sk);
    sm_vec3 target = req->srs.points[k], d = sm_v3_sub(sk.flange.p, target);
    double miss = sqrt(sm_v3_dot(d, d));
    if (!(miss <= req->pose_tolerance))
        FAIL("%s: puts the flange at (%.6g, %.6g, %.6g), %.4g from %s[%d] = (%.6g, %.6g, %.6g); pose_tolerance is %g",
             field, sk.flange.p.x, sk.flange.p.y, sk.flange.p.z, miss, points_key(req), k, target.x, target.y,
             target.z, req->pose_tolerance);
    return SM_OK;
}

sm_status sm_srs_poses_validate(const sm_request *req, char *msg, size_t len)
{
    sm_status st = validate_pose3(req, req->srs.q_initial, 0, "q_initial", msg, len);
    return st != SM_OK ? st : validate_pose3(req, req->srs.q_final, req->srs.num_points - 1, "q_final", msg, len);
}

/* A seven-joint sample costs some five planar ones, and each obstacle
 * four links' tests, twice with swept checks. */
double sm_srs_sample_work(const sm_request *req)
{
    return 5.0 + (req->swept_checks ? 2.0 : 1.0) * 4.0 * req->srs.num_obstacles;
}

/* The default link radii and the iiwa's joint limits in degrees
 * (docs/seven-joint.md §2, §6). */
static const double srs_link_radius[4] = {0.10, 0.10, 0.09, 0.07};
static const double iiwa_limit_deg[7] = {170, 120, 170, 120, 170, 120, 175};

void sm_srs_robot_defaults(sm_request *req)
{
    sm_srs_request *s = &req->srs;
    sm_robot robot = req->robot;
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
