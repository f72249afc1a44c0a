/* LCM glue of the planar arm: path_request_t, obstacle_set_t and
 * joint_trajectory_t to and from the core's structs, as lcm_arm.c does for
 * the seven-joint arms' types; the rest of the LCM layer reaches them
 * through the table sm_lcm_planar_family alone (lcm_family.h). */
#include <pthread.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "selfmotion_joint_trajectory_t.h"
#include "selfmotion_obstacle_set_t.h"
#include "selfmotion_path_request_t.h"
#include <selfmotion/lcm.h>

#include "lcm_internal.h"
#include "reply_fields.h"
#include "wire.h"

/* Where the counts sit is measured from the generated encoders, so that
 * it follows the .lcm files: encode two messages that differ only in one
 * count (0 and 1, big-endian: the first byte that differs is the count's
 * last) or in the name's length, and the offsets and element sizes fall
 * out.  A message is then a run of stretches: a fixed head, a count (or
 * the name's length) and its elements. */
/* path_request_t: the name, the control points, the waypoints, then a
 * fixed tail.  obstacle_set_t: the obstacles, each an obstacle_t of a
 * fixed head, its vertices and a fixed tail.  joint_trajectory_t: the
 * message, the samples, pre_samples, post_samples and feasible_intervals,
 * then a fixed tail. */
enum { PATH_STRETCHES = 3, REPLY_STRETCHES = 5 };
static struct {
    stretch path[PATH_STRETCHES];
    int path_tail;
    nested set;
    int set_tail;
    stretch reply[REPLY_STRETCHES];
    int reply_tail;
} layout;

static void measure_path(void)
{
    selfmotion_point2_t pt = {0.0, 0.0};
    selfmotion_path_request_t m;
    memset(&m, 0, sizeof m);
    probe base, named, one_point, one_waypoint;
    m.name = "";
    ENCODE_PROBE(selfmotion_path_request_t, &m, &base);
    m.name = "x";
    ENCODE_PROBE(selfmotion_path_request_t, &m, &named);
    m.name = "";
    m.num_control_points = 1;
    m.control_points = &pt;
    ENCODE_PROBE(selfmotion_path_request_t, &m, &one_point);
    m.num_control_points = 0;
    m.num_waypoints = 1;
    m.waypoints = &pt;
    ENCODE_PROBE(selfmotion_path_request_t, &m, &one_waypoint);
    int name_at = count_at(&base, &named), points_at = count_at(&base, &one_point),
        waypoints_at = count_at(&base, &one_waypoint);
    int empty_name = 4 + 1; /* its length and the NUL */
    layout.path[0] = (stretch){name_at, 1};
    layout.path[1] = (stretch){points_at - (name_at + empty_name), one_point.size - base.size};
    layout.path[2] = (stretch){waypoints_at - (points_at + 4), one_waypoint.size - base.size};
    layout.path_tail = base.size - (waypoints_at + 4);
}

static void measure_set(void)
{
    selfmotion_point2_t pt = {0.0, 0.0};
    selfmotion_obstacle_t o;
    selfmotion_obstacle_set_t m;
    memset(&o, 0, sizeof o);
    memset(&m, 0, sizeof m);
    probe none, one, one_vertex;
    ENCODE_PROBE(selfmotion_obstacle_set_t, &m, &none);
    m.num_obstacles = 1;
    m.obstacles = &o;
    ENCODE_PROBE(selfmotion_obstacle_set_t, &m, &one);
    o.num_vertices = 1;
    o.vertices = &pt;
    ENCODE_PROBE(selfmotion_obstacle_set_t, &m, &one_vertex);
    layout.set = nested_measure(&none, &one, &one_vertex, 0);
    layout.set_tail = none.size - (layout.set.outer.head + 4);
}

/* Probe k holds one element more than the base in stretch k (the message
 * "x" for stretch 0, the string): each stretch's head runs from the end of
 * the one before it (4 bytes of count, or of length and the NUL) to its
 * count. */
static void measure_reply(void)
{
    selfmotion_trajectory_sample_t sample;
    selfmotion_a6_interval_t interval = {0.0, 0.0};
    selfmotion_joint_trajectory_t m;
    memset(&sample, 0, sizeof sample);
    memset(&m, 0, sizeof m);
    m.message = "";
    probe base, one[REPLY_STRETCHES];
    ENCODE_PROBE(selfmotion_joint_trajectory_t, &m, &base);
    for (int k = 0; k < REPLY_STRETCHES; k++) {
        selfmotion_joint_trajectory_t o = m;
        if (k == 0)
            o.message = "x";
        int32_t *count[] = {NULL, &o.num_samples, &o.num_pre_samples, &o.num_post_samples, &o.num_intervals};
        if (k > 0)
            *count[k] = 1;
        o.samples = o.pre_samples = o.post_samples = &sample;
        o.feasible_intervals = &interval;
        ENCODE_PROBE(selfmotion_joint_trajectory_t, &o, &one[k]);
    }
    int end = 0;
    for (int k = 0; k < REPLY_STRETCHES; k++) {
        int at = count_at(&base, &one[k]);
        layout.reply[k] = (stretch){at - end, one[k].size - base.size};
        end = at + 4 + (k == 0);
    }
    layout.reply_tail = base.size - end;
}

static pthread_once_t layout_once = PTHREAD_ONCE_INIT;

static void measure_layout(void)
{
    measure_path();
    measure_set();
    measure_reply();
}

static void measure_layout_once(void) { pthread_once(&layout_once, measure_layout); }

/* The decoder does not check that the name ends in a NUL, and leaks what
 * it allocated when the tail is cut short: both are refused here (and a
 * decode that fails anyway is cleaned up; test_lcm_glue cuts every message
 * short). */
static int path_counts_fit(const void *buf, int size)
{
    measure_layout_once();
    return stretches_fit(buf, size, layout.path, PATH_STRETCHES, layout.path_tail);
}

/* A reply read from a log is as untrusted as a request from the bus. */
static int reply_fits(const void *buf, int size)
{
    measure_layout_once();
    return stretches_fit(buf, size, layout.reply, REPLY_STRETCHES, layout.reply_tail);
}

static int obstacle_counts_fit(const void *buf, int size)
{
    wire w = {buf, size, 0};
    measure_layout_once();
    return wire_nested(&w, &layout.set) && wire_skip(&w, layout.set_tail);
}

/* ---- fingerprints ---- */

/* The planar types'; plan_progress_t and daemon_status_t are neither
 * family's (lcm_glue.c). */
static int own_fingerprint(int64_t hash)
{
    return hash == __selfmotion_path_request_t_get_hash() || hash == __selfmotion_obstacle_set_t_get_hash() ||
           hash == __selfmotion_joint_trajectory_t_get_hash();
}

static int64_t request_fingerprint(void) { return __selfmotion_path_request_t_get_hash(); }

/* sm_lcm_prepare's part for the planar types. */
static void prepare(void)
{
    measure_layout_once();
    (void)__selfmotion_path_request_t_get_hash();
    (void)__selfmotion_obstacle_set_t_get_hash();
    (void)__selfmotion_joint_trajectory_t_get_hash();
}

/* ---- obstacle sets ---- */

static void convert_obstacle(const selfmotion_obstacle_t *m, int i, sm_obstacle *o, char *err,
                             size_t len)
{
    memset(o, 0, sizeof *o);
    if (m->kind == SELFMOTION_OBSTACLE_T_CIRCLE) {
        o->kind = SM_OBSTACLE_CIRCLE;
        o->center.x = m->center.x;
        o->center.y = m->center.y;
        o->radius = m->radius;
    } else if (m->kind == SELFMOTION_OBSTACLE_T_CONVEX_POLYGON) {
        o->kind = SM_OBSTACLE_POLYGON;
        if (m->num_vertices < 3 || m->num_vertices > SM_MAX_VERTICES) {
            snprintf(err, len, "obstacles[%d].vertices: a polygon has 3 to %d vertices, got %d", i,
                     SM_MAX_VERTICES, m->num_vertices);
            return;
        }
        o->num_vertices = m->num_vertices;
        for (int k = 0; k < m->num_vertices; k++) {
            o->vertices[k].x = m->vertices[k].x;
            o->vertices[k].y = m->vertices[k].y;
        }
    } else {
        snprintf(err, len, "obstacles[%d].kind: must be CIRCLE (1) or CONVEX_POLYGON (2), got %d", i,
                 m->kind);
    }
}

/* Converts a decoded obstacle_set_t's obstacle i into the set. */
static void convert_item(const void *items, int i, sm_lcm_obstacles *set)
{
    const selfmotion_obstacle_t *m = items;
    convert_obstacle(&m[i], i, &set->items[i], set->error, sizeof set->error);
}

static void validate_items(sm_lcm_obstacles *set)
{
    sm_obstacles_validate(set->items, set->count, set->error, sizeof set->error);
}

static const sm_lcm_obstacle_items items_kind = {
    .family = SM_LCM_PLANAR,
    .item_size = sizeof(sm_obstacle),
    .convert = convert_item,
    .validate = validate_items,
};

sm_lcm_obstacles *sm_lcm_obstacles_decode(const void *buf, int size)
{
    selfmotion_obstacle_set_t m;
    /* Once every count fits, only the fingerprint can fail the decode, and
     * that before it allocates: a cleanup after a failure here would free
     * the unset pointers of the obstacles it had not reached. */
    if (!obstacle_counts_fit(buf, size) || selfmotion_obstacle_set_t_decode(buf, 0, size, &m) < 0)
        return NULL;
    sm_lcm_obstacles *set = sm_lcm_obstacles_convert(&items_kind, m.utime, m.num_obstacles, m.obstacles);
    selfmotion_obstacle_set_t_decode_cleanup(&m);
    return set;
}

/* The set's obstacles where the planner reads the planar arm's. */
static void attach_obstacles(const sm_lcm_obstacles *set, sm_request *req)
{
    req->obstacles = set ? set->items : NULL;
    req->num_obstacles = set ? set->count : 0;
}

/* ---- path requests ---- */

static void convert_path(const selfmotion_path_request_t *m, sm_lcm_path *out)
{
    sm_request *req = &out->req;
    const sm_lcm_shared_fields shared = SHARED_FIELDS(m);
    sm_request_init(req);
    if (m->link_length[0] != 0.0 || m->link_length[1] != 0.0 || m->link_length[2] != 0.0)
        memcpy(req->link_length, m->link_length, sizeof req->link_length);
    req->link_radius = m->link_radius;
    req->clearance = m->clearance;
    req->has_joint_limits = m->has_joint_limits;
    memcpy(req->joint_min, m->joint_min, sizeof req->joint_min);
    memcpy(req->joint_max, m->joint_max, sizeof req->joint_max);
    req->has_velocity_limits = m->has_velocity_limits;
    memcpy(req->velocity_max, m->velocity_max, sizeof req->velocity_max);
    req->has_acceleration_limits = m->has_acceleration_limits;
    memcpy(req->acceleration_max, m->acceleration_max, sizeof req->acceleration_max);
    /* More than the limit is copied no further; validation rejects it. */
    req->path_kind = (sm_path_kind)m->path_kind;
    req->num_control_points = m->num_control_points;
    for (int k = 0; k < m->num_control_points && k < SM_MAX_CONTROL_POINTS; k++) {
        req->control_points[k].x = m->control_points[k].x;
        req->control_points[k].y = m->control_points[k].y;
    }
    req->num_waypoints = m->num_waypoints;
    for (int k = 0; k < m->num_waypoints && k < SM_MAX_WAYPOINTS; k++) {
        req->waypoints[k].x = m->waypoints[k].x;
        req->waypoints[k].y = m->waypoints[k].y;
    }
    memcpy(req->q_initial, m->q_initial, sizeof req->q_initial);
    memcpy(req->q_final, m->q_final, sizeof req->q_final);
    sm_lcm_convert_solver(&shared, req, out->error, sizeof out->error);
    if (!out->error[0] && m->path_kind != SELFMOTION_PATH_REQUEST_T_PATH_BEZIER &&
        m->path_kind != SELFMOTION_PATH_REQUEST_T_PATH_SPLINE)
        snprintf(out->error, sizeof out->error, "path_kind: unknown value %d", m->path_kind);
    if (!out->error[0] && m->path_kind == SELFMOTION_PATH_REQUEST_T_PATH_SPLINE && m->num_control_points)
        snprintf(out->error, sizeof out->error, "control_points: must be empty with PATH_SPLINE (the path is the waypoints)");
    if (!out->error[0] && m->path_kind != SELFMOTION_PATH_REQUEST_T_PATH_SPLINE && m->num_waypoints)
        snprintf(out->error, sizeof out->error, "waypoints: only with PATH_SPLINE");
    sm_lcm_convert_run(&shared, req, out->error, sizeof out->error);
}

int sm_lcm_path_decode(const void *buf, int size, sm_lcm_path *out)
{
    selfmotion_path_request_t m;
    memset(out, 0, sizeof *out);
    memset(&m, 0, sizeof m); /* what a failed decode leaves is then safe to clean up */
    if (!path_counts_fit(buf, size))
        return 0;
    if (selfmotion_path_request_t_decode(buf, 0, size, &m) < 0) {
        selfmotion_path_request_t_decode_cleanup(&m);
        return 0;
    }
    out->request_id = m.request_id;
    out->utime = m.utime;
    out->digest = content_digest(buf, size);
    snprintf(out->name, sizeof out->name, "%s", m.name ? m.name : "");
    convert_path(&m, out);
    selfmotion_path_request_t_decode_cleanup(&m);
    return 1;
}

/* ---- replies ---- */

static void copy_sample(const sm_sample *s, selfmotion_trajectory_sample_t *m)
{
    m->t = s->t;
    m->r = s->r;
    m->position.x = s->x;
    m->position.y = s->y;
    m->theta_g = s->theta_g;
    memcpy(m->q, s->q, sizeof m->q);
    memcpy(m->qd, s->qd, sizeof m->qd);
    memcpy(m->qdd, s->qdd, sizeof m->qdd);
    m->position_error = s->position_error;
    m->flags = (int32_t)s->flags;
}

/* The samples as the message's; NULL (and 1) for none, NULL and 0 when out
 * of memory. */
static int copy_samples(const sm_sample *s, int n, selfmotion_trajectory_sample_t **out)
{
    *out = n ? malloc(sizeof **out * (size_t)n) : NULL;
    if (n && !*out)
        return 0;
    for (int i = 0; i < n; i++)
        copy_sample(&s[i], &(*out)[i]);
    return 1;
}

static int encode_reply(int64_t request_id, int64_t obstacles_utime, int64_t utime, int status,
                        const sm_result *res, double queue_seconds, sm_lcm_bytes *out)
{
    selfmotion_joint_trajectory_t m;
    memset(&m, 0, sizeof m);
    m.utime = utime;
    m.request_id = request_id;
    m.obstacles_utime = obstacles_utime;
    m.status = status;
    m.message = (char *)res->message;
    m.flags = (int32_t)res->flags;
    m.violations = res->violations;
    m.checks = (int32_t)res->checks;
    m.goal = (int8_t)res->goal;
    m.a6 = res->a6;
    m.objective = res->objective;
    m.theta_g_initial = res->theta_g_initial;
    m.theta_g_final = res->theta_g_final;
    memcpy(m.q_initial, res->q_initial, sizeof m.q_initial);
    memcpy(m.q_final, res->q_final, sizeof m.q_final);
    m.evaluations = res->evaluations;
    m.solve_seconds = res->solve_seconds;
    m.deadline_reached = res->deadline_reached != 0;
    m.queue_seconds = queue_seconds;
    m.solver = (int8_t)res->solver;
    m.duration = res->duration;
    m.timing = (int8_t)res->timing; /* the enum values are the message's */
    m.duration_joint = (int8_t)res->duration_joint;
    m.duration_limit = (int32_t)res->duration_limit;
    selfmotion_a6_interval_t intervals[SM_MAX_INTERVALS];
    for (int i = 0; i < res->num_intervals; i++)
        intervals[i] = (selfmotion_a6_interval_t){res->intervals[i].lo, res->intervals[i].hi};
    m.interval_resolution = res->interval_resolution;
    m.intervals_truncated = res->intervals_truncated != 0;
    m.num_intervals = res->num_intervals;
    m.feasible_intervals = intervals;
    m.repaired = res->repaired != 0;
    m.repair = (int8_t)res->repair; /* the enum values are the message's */
    m.num_samples = res->num_samples;
    m.num_pre_samples = res->num_pre_samples;
    m.num_post_samples = res->num_post_samples;
    out->data = NULL;
    out->size = 0;
    if (copy_samples(res->samples, res->num_samples, &m.samples) &&
        copy_samples(res->pre_samples, res->num_pre_samples, &m.pre_samples) &&
        copy_samples(res->post_samples, res->num_post_samples, &m.post_samples)) {
        int size = selfmotion_joint_trajectory_t_encoded_size(&m);
        out->data = malloc((size_t)size);
        if (out->data && selfmotion_joint_trajectory_t_encode(out->data, 0, size, &m) == size)
            out->size = size;
        else
            sm_lcm_bytes_free(out);
    }
    free(m.samples);
    free(m.pre_samples);
    free(m.post_samples);
    return status;
}

int sm_lcm_encode_result(int64_t request_id, int64_t obstacles_utime, int64_t utime, const sm_result *res,
                         sm_lcm_bytes *out)
{
    return encode_reply(request_id, obstacles_utime, utime, sm_lcm_status_of(res->status), res, 0.0, out);
}

int sm_lcm_encode_bare_reply(int64_t request_id, int64_t obstacles_utime, int64_t utime, int status,
                             const char *message, sm_lcm_bytes *out)
{
    return sm_lcm_encode_bare(encode_reply, request_id, obstacles_utime, utime, status, message, out);
}

/* The core's messages name a field as JSON spells it; a client over LCM
 * reads the names of its own message.  Where they differ: */
static const sm_lcm_field_name planar_field_names[] = {
    {"links[", "link_length["},
    {"joint_limits.min", "joint_min"},
    {"joint_limits.max", "joint_max"},
    {"velocity_limits", "velocity_max"},
    {"acceleration_limits", "acceleration_max"},
    {"path.points", "waypoints"},
    {"path.kind", "path_kind"},
    {"ga.", ""}, /* the GA's fields are the request's own */
};

/* ---- replies read back ---- */

#define SAMPLE(f, kind, n) SM_LCM_FIELD(selfmotion_trajectory_sample_t, f, kind, n)
static const sm_lcm_field sample_fields[] = {
    SAMPLE(t, DOUBLE, 1),          SAMPLE(r, DOUBLE, 1),       SAMPLE(position.x, DOUBLE, 1),
    SAMPLE(position.y, DOUBLE, 1), SAMPLE(theta_g, DOUBLE, 1), SAMPLE(q, DOUBLE, 3),
    SAMPLE(qd, DOUBLE, 3),         SAMPLE(qdd, DOUBLE, 3),     SAMPLE(position_error, DOUBLE, 1),
    SAMPLE(flags, INT32, 1),
};
static const sm_lcm_fields samples = SM_LCM_FIELDS(selfmotion_trajectory_sample_t, sample_fields);

/* utime, solve_seconds and queue_seconds are left out: they differ from one
 * run to the next. */
#define REPLY(f, kind, n) SM_LCM_FIELD(selfmotion_joint_trajectory_t, f, kind, n)
#define REPLY_ARRAY(f, count, elements) SM_LCM_ARRAY(selfmotion_joint_trajectory_t, f, count, elements)
static const sm_lcm_field reply_fields[] = {
    REPLY(request_id, INT64, 1),
    REPLY(obstacles_utime, INT64, 1),
    REPLY(status, INT32, 1),
    REPLY(message, STRING, 1),
    REPLY(flags, INT32, 1),
    REPLY(violations, INT32, 1),
    REPLY(checks, INT32, 1),
    REPLY(goal, INT8, 1),
    REPLY(a6, DOUBLE, 1),
    REPLY(objective, DOUBLE, 1),
    REPLY(theta_g_initial, DOUBLE, 1),
    REPLY(theta_g_final, DOUBLE, 1),
    REPLY(q_initial, DOUBLE, 3),
    REPLY(q_final, DOUBLE, 3),
    REPLY(evaluations, INT64, 1),
    REPLY(deadline_reached, INT8, 1),
    REPLY(solver, INT8, 1),
    REPLY(duration, DOUBLE, 1),
    REPLY(timing, INT8, 1),
    REPLY(duration_joint, INT8, 1),
    REPLY(duration_limit, INT32, 1),
    REPLY(num_samples, INT32, 1),
    REPLY_ARRAY(samples, num_samples, &samples),
    REPLY(repaired, INT8, 1),
    REPLY(repair, INT8, 1),
    REPLY(num_pre_samples, INT32, 1),
    REPLY_ARRAY(pre_samples, num_pre_samples, &samples),
    REPLY(num_post_samples, INT32, 1),
    REPLY_ARRAY(post_samples, num_post_samples, &samples),
    REPLY(interval_resolution, DOUBLE, 1),
    REPLY(intervals_truncated, INT8, 1),
    REPLY(num_intervals, INT32, 1),
    REPLY_ARRAY(feasible_intervals, num_intervals, &sm_lcm_interval_fields),
};
static const sm_lcm_fields reply_table = SM_LCM_FIELDS(selfmotion_joint_trajectory_t, reply_fields);

static void reply_destroy(void *reply)
{
    selfmotion_joint_trajectory_t_decode_cleanup(reply);
    free(reply);
}

static void *reply_create(const void *buf, int size)
{
    selfmotion_joint_trajectory_t *m = NULL;
    if (reply_fits(buf, size))
        DECODE_NEW(selfmotion_joint_trajectory_t, buf, size, m);
    return m;
}

static void reply_info(const void *reply, sm_lcm_reply_info *info)
{
    *info = SM_LCM_REPLY_INFO(*(const selfmotion_joint_trajectory_t *)reply, SM_LCM_PLANAR);
}

static int64_t reply_fingerprint(void) { return __selfmotion_joint_trajectory_t_get_hash(); }

/* ---- the client's side ---- */

int sm_lcm_encode_request(int64_t request_id, int64_t utime, const char *name, const sm_request *req,
                          sm_lcm_bytes *out)
{
    selfmotion_point2_t pts[SM_MAX_CONTROL_POINTS], way[SM_MAX_WAYPOINTS];
    int spline = req->path_kind == SM_PATH_SPLINE;
    int n = spline ? 0 : req->num_control_points < SM_MAX_CONTROL_POINTS ? req->num_control_points : SM_MAX_CONTROL_POINTS;
    int nw = !spline ? 0 : req->num_waypoints < SM_MAX_WAYPOINTS ? req->num_waypoints : SM_MAX_WAYPOINTS;
    for (int k = 0; k < n; k++)
        pts[k] = (selfmotion_point2_t){req->control_points[k].x, req->control_points[k].y};
    for (int k = 0; k < nw; k++)
        way[k] = (selfmotion_point2_t){req->waypoints[k].x, req->waypoints[k].y};
    selfmotion_path_request_t m = {
        .utime = utime,
        .request_id = request_id,
        .name = (char *)(name ? name : ""),
        .link_radius = req->link_radius,
        .clearance = req->clearance,
        .has_joint_limits = req->has_joint_limits != 0,
        .has_velocity_limits = req->has_velocity_limits != 0,
        .has_acceleration_limits = req->has_acceleration_limits != 0,
        .swept_checks = req->swept_checks ? SELFMOTION_PATH_REQUEST_T_SWEPT_ON : SELFMOTION_PATH_REQUEST_T_SWEPT_OFF,
        .num_control_points = n,
        .control_points = pts,
        .path_kind = spline ? SELFMOTION_PATH_REQUEST_T_PATH_SPLINE : SELFMOTION_PATH_REQUEST_T_PATH_BEZIER,
        .num_waypoints = nw,
        .waypoints = way,
        .pose_tolerance = req->pose_tolerance,
        .num_samples = req->num_samples,
        .duration = req->duration,
        .duration_auto = req->auto_duration != 0,
        .timing = (int8_t)req->timing,
        .solver = (int8_t)req->solver,
        .a6 = req->a6,
        .repair = req->repair != 0,
        .deadline_ms = req->deadline_ms,
        .scan_resolution = req->scan_resolution,
        .feasible_intervals = req->feasible_intervals != 0,
        .population = req->ga.population,
        .generations = req->ga.generations,
        .selection_rate = req->ga.selection_rate,
        .mutation_rate = req->ga.mutation_rate,
        .a6_min = req->ga.a6_min,
        .a6_max = req->ga.a6_max,
        .seed = (int64_t)req->ga.seed,
    };
    memcpy(m.link_length, req->link_length, sizeof m.link_length);
    memcpy(m.joint_min, req->joint_min, sizeof m.joint_min);
    memcpy(m.joint_max, req->joint_max, sizeof m.joint_max);
    memcpy(m.velocity_max, req->velocity_max, sizeof m.velocity_max);
    memcpy(m.acceleration_max, req->acceleration_max, sizeof m.acceleration_max);
    memcpy(m.q_initial, req->q_initial, sizeof m.q_initial);
    memcpy(m.q_final, req->q_final, sizeof m.q_final);
    ENCODE_INTO(selfmotion_path_request_t, &m, out);
    return out->data != NULL;
}

int sm_lcm_encode_obstacles(int64_t utime, const sm_obstacle *obstacles, int count, sm_lcm_bytes *out)
{
    selfmotion_obstacle_t *items = calloc((size_t)(count > 0 ? count : 1), sizeof *items);
    selfmotion_point2_t *verts = calloc((size_t)(count > 0 ? count : 1) * SM_MAX_VERTICES, sizeof *verts);
    out->data = NULL;
    out->size = 0;
    if (items && verts) {
        for (int i = 0; i < count; i++) {
            const sm_obstacle *o = &obstacles[i];
            selfmotion_point2_t *v = verts + (size_t)i * SM_MAX_VERTICES;
            for (int k = 0; k < o->num_vertices; k++)
                v[k] = (selfmotion_point2_t){o->vertices[k].x, o->vertices[k].y};
            items[i] = (selfmotion_obstacle_t){
                .kind = o->kind == SM_OBSTACLE_CIRCLE ? SELFMOTION_OBSTACLE_T_CIRCLE
                                                      : SELFMOTION_OBSTACLE_T_CONVEX_POLYGON,
                .center = {o->center.x, o->center.y},
                .radius = o->radius,
                .num_vertices = o->kind == SM_OBSTACLE_CIRCLE ? 0 : o->num_vertices,
                .vertices = v,
            };
        }
        selfmotion_obstacle_set_t m = {.utime = utime, .num_obstacles = count, .obstacles = items};
        ENCODE_INTO(selfmotion_obstacle_set_t, &m, out);
    }
    free(items);
    free(verts);
    return out->data != NULL;
}

const sm_lcm_family_ops sm_lcm_planar_family = {
    .family = SM_LCM_PLANAR,
    .request_type = "path_request_t",
    .obstacles_type = "obstacle_set_t",
    .request_label = "request",
    .prepare = prepare,
    .own_fingerprint = own_fingerprint,
    .request_fingerprint = request_fingerprint,
    .decode_path = sm_lcm_path_decode,
    .decode_obstacles = sm_lcm_obstacles_decode,
    .attach_obstacles = attach_obstacles,
    .encode_reply = encode_reply,
    .field_names = planar_field_names,
    .num_field_names = sizeof planar_field_names / sizeof *planar_field_names,
    .reply_type = "joint_trajectory_t",
    .reply_fingerprint = reply_fingerprint,
    .reply_create = reply_create,
    .reply_destroy = reply_destroy,
    .reply_info = reply_info,
    .reply_fields = &reply_table,
};
