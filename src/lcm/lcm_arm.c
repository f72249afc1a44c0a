/* LCM glue of the seven-joint arms: arm_path_request_t, obstacle3_set_t
 * and arm_trajectory_t to and from the core's structs, as lcm_planar.c does
 * for the planar arm's types; the rest of the LCM layer reaches them
 * through the table sm_lcm_arm_family alone (lcm_family.h). */
#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "selfmotion_arm_path_request_t.h"
#include "selfmotion_arm_trajectory_t.h"
#include "selfmotion_joint_trajectory_t.h"
#include "selfmotion_obstacle3_set_t.h"
#include "selfmotion_path_request_t.h"

#include "lcm_internal.h"
#include "reply_fields.h"
#include "wire.h"

/* The shared conversions read the arm's constants as path_request_t's. */
_Static_assert(SELFMOTION_ARM_PATH_REQUEST_T_SOLVER_FIXED == SELFMOTION_PATH_REQUEST_T_SOLVER_FIXED &&
                   SELFMOTION_ARM_PATH_REQUEST_T_SOLVER_EXACT == SELFMOTION_PATH_REQUEST_T_SOLVER_EXACT &&
                   SELFMOTION_ARM_PATH_REQUEST_T_SOLVER_GA_NLOPT == SELFMOTION_PATH_REQUEST_T_SOLVER_GA_NLOPT &&
                   SELFMOTION_ARM_PATH_REQUEST_T_TIMING_LINEAR == SELFMOTION_PATH_REQUEST_T_TIMING_LINEAR &&
                   SELFMOTION_ARM_PATH_REQUEST_T_SWEPT_OFF == SELFMOTION_PATH_REQUEST_T_SWEPT_OFF &&
                   SELFMOTION_ARM_PATH_REQUEST_T_PATH_SPLINE == SELFMOTION_PATH_REQUEST_T_PATH_SPLINE &&
                   SELFMOTION_ARM_TRAJECTORY_T_STATUS_TIMEOUT == SELFMOTION_JOINT_TRAJECTORY_T_STATUS_TIMEOUT &&
                   SELFMOTION_ARM_TRAJECTORY_T_FLAG_ACCEL_LIMIT == SELFMOTION_JOINT_TRAJECTORY_T_FLAG_ACCEL_LIMIT,
               "arm_path_request_t's and arm_trajectory_t's constants are the planar types' values");
/* The robot values are the core's. */
_Static_assert(SELFMOTION_ARM_PATH_REQUEST_T_ROBOT_IIWA14 == SM_ROBOT_IIWA14 &&
                   SELFMOTION_ARM_PATH_REQUEST_T_ROBOT_IIWA7 == SM_ROBOT_IIWA7 &&
                   SELFMOTION_ARM_PATH_REQUEST_T_ROBOT_SRS == SM_ROBOT_SRS,
               "arm_path_request_t.ROBOT_* are sm_robot's values");

enum { ARM_JOINTS = 7, SAMPLE_SETS = 3 };

/* ---- where the counts sit (see lcm_planar.c) ----
 * The request: the name, the points, then the joints (the six arrays of
 * num_joints values, one after the other: a "joint" is six doubles), then
 * nothing.  The obstacle set as the planar one.  The reply: the message,
 * the joints (q_initial and q_final), the samples, pre_samples and
 * post_samples (each sample a head, its joints and nothing after), the
 * intervals, then a tail. */
static struct {
    stretch request[3];
    int request_tail;
    nested set;
    int set_tail;
    stretch message, joints;
    nested samples[SAMPLE_SETS];
    stretch intervals;
    int reply_tail;
} layout;

static void measure_request(void)
{
    selfmotion_point3_t pt = {0.0, 0.0, 0.0};
    double v = 0.0;
    selfmotion_arm_path_request_t m, o;
    memset(&m, 0, sizeof m);
    m.name = "";
    probe base, named, one_point, one_joint;
    ENCODE_PROBE(selfmotion_arm_path_request_t, &m, &base);
    o = m, o.name = "x";
    ENCODE_PROBE(selfmotion_arm_path_request_t, &o, &named);
    o = m, o.num_points = 1, o.points = &pt;
    ENCODE_PROBE(selfmotion_arm_path_request_t, &o, &one_point);
    o = m, o.num_joints = 1;
    o.q_initial = o.q_final = o.joint_min = o.joint_max = o.velocity_max = o.acceleration_max = &v;
    ENCODE_PROBE(selfmotion_arm_path_request_t, &o, &one_joint);
    int name_at = count_at(&base, &named), points_at = count_at(&base, &one_point),
        joints_at = count_at(&base, &one_joint);
    layout.request[0] = (stretch){name_at, 1};
    layout.request[1] = (stretch){points_at - (name_at + 4 + 1), one_point.size - base.size};
    layout.request[2] = (stretch){joints_at - (points_at + 4), one_joint.size - base.size};
    layout.request_tail = base.size - (joints_at + 4);
}

static void measure_set(void)
{
    selfmotion_point3_t pt = {0.0, 0.0, 0.0};
    selfmotion_obstacle3_t o;
    selfmotion_obstacle3_set_t m;
    memset(&o, 0, sizeof o);
    memset(&m, 0, sizeof m);
    probe none, one, one_vertex;
    ENCODE_PROBE(selfmotion_obstacle3_set_t, &m, &none);
    m.num_obstacles = 1;
    m.obstacles = &o;
    ENCODE_PROBE(selfmotion_obstacle3_set_t, &m, &one);
    o.num_vertices = 1;
    o.vertices = &pt;
    ENCODE_PROBE(selfmotion_obstacle3_set_t, &m, &one_vertex);
    layout.set = nested_measure(&none, &one, &one_vertex, 0);
    layout.set_tail = none.size - (layout.set.outer.head + 4);
}

/* The sample set k of m (0: samples, 1: pre, 2: post) holding one sample. */
static void with_sample(selfmotion_arm_trajectory_t *m, int k, selfmotion_arm_sample_t *s)
{
    int32_t *count[SAMPLE_SETS] = {&m->num_samples, &m->num_pre_samples, &m->num_post_samples};
    selfmotion_arm_sample_t **items[SAMPLE_SETS] = {&m->samples, &m->pre_samples, &m->post_samples};
    *count[k] = 1;
    *items[k] = s;
}

static void measure_reply(void)
{
    double v = 0.0;
    selfmotion_a6_interval_t interval = {0.0, 0.0};
    selfmotion_arm_sample_t bare, jointed;
    selfmotion_arm_trajectory_t m, o;
    memset(&bare, 0, sizeof bare);
    memset(&m, 0, sizeof m);
    jointed = bare, jointed.num_joints = 1, jointed.q = jointed.qd = jointed.qdd = &v;
    m.message = "";
    probe base, p, q;
    ENCODE_PROBE(selfmotion_arm_trajectory_t, &m, &base);
    o = m, o.message = "x";
    ENCODE_PROBE(selfmotion_arm_trajectory_t, &o, &p);
    int at = count_at(&base, &p);
    layout.message = (stretch){at, 1};
    int end = at + 4 + 1;
    o = m, o.num_joints = 1, o.q_initial = o.q_final = &v;
    ENCODE_PROBE(selfmotion_arm_trajectory_t, &o, &p);
    at = count_at(&base, &p);
    layout.joints = (stretch){at - end, p.size - base.size};
    end = at + 4;
    for (int k = 0; k < SAMPLE_SETS; k++) {
        o = m;
        with_sample(&o, k, &bare);
        ENCODE_PROBE(selfmotion_arm_trajectory_t, &o, &p);
        with_sample(&o, k, &jointed);
        ENCODE_PROBE(selfmotion_arm_trajectory_t, &o, &q);
        layout.samples[k] = nested_measure(&base, &p, &q, end);
        end += layout.samples[k].outer.head + 4;
    }
    o = m, o.num_intervals = 1, o.feasible_intervals = &interval;
    ENCODE_PROBE(selfmotion_arm_trajectory_t, &o, &p);
    at = count_at(&base, &p);
    layout.intervals = (stretch){at - end, p.size - base.size};
    layout.reply_tail = base.size - (at + 4);
}

static pthread_once_t layout_once = PTHREAD_ONCE_INIT;

static void measure_layout(void)
{
    measure_request();
    measure_set();
    measure_reply();
}

static void measure_layout_once(void) { pthread_once(&layout_once, measure_layout); }

static int request_counts_fit(const void *buf, int size)
{
    measure_layout_once();
    return stretches_fit(buf, size, layout.request, 3, layout.request_tail);
}

static int set_counts_fit(const void *buf, int size)
{
    wire w = {buf, size, 0};
    measure_layout_once();
    return wire_nested(&w, &layout.set) && wire_skip(&w, layout.set_tail);
}

/* A reply read from a log is as untrusted as a request from the bus. */
static int reply_fits(const void *buf, int size)
{
    wire w = {buf, size, 0};
    int32_t n;
    measure_layout_once();
    if (!wire_string(&w, &layout.message) || !wire_stretch(&w, &layout.joints, 1, &n))
        return 0;
    for (int k = 0; k < SAMPLE_SETS; k++)
        if (!wire_nested(&w, &layout.samples[k]))
            return 0;
    return wire_stretch(&w, &layout.intervals, 1, &n) && wire_skip(&w, layout.reply_tail);
}

/* ---- fingerprints ---- */

/* sm_lcm_prepare's part for the seven-joint arms' types. */
static void prepare(void)
{
    measure_layout_once();
    (void)__selfmotion_arm_path_request_t_get_hash();
    (void)__selfmotion_obstacle3_set_t_get_hash();
    (void)__selfmotion_arm_trajectory_t_get_hash();
}

static int own_fingerprint(int64_t hash)
{
    return hash == __selfmotion_arm_path_request_t_get_hash() || hash == __selfmotion_obstacle3_set_t_get_hash() ||
           hash == __selfmotion_arm_trajectory_t_get_hash();
}

static int64_t request_fingerprint(void) { return __selfmotion_arm_path_request_t_get_hash(); }

/* ---- obstacle sets ---- */

static sm_vec3 vec3_of(selfmotion_point3_t p) { return (sm_vec3){p.x, p.y, p.z}; }
static selfmotion_point3_t point3_of(sm_vec3 p) { return (selfmotion_point3_t){p.x, p.y, p.z}; }

static void convert_obstacle(const selfmotion_obstacle3_t *m, int i, sm_obstacle3 *o, char *err, size_t len)
{
    memset(o, 0, sizeof *o);
    if (m->kind != SELFMOTION_OBSTACLE3_T_SPHERE && m->kind != SELFMOTION_OBSTACLE3_T_BOX &&
        m->kind != SELFMOTION_OBSTACLE3_T_HULL) {
        snprintf(err, len, "obstacles[%d].kind: must be SPHERE (1), BOX (2) or HULL (3), got %d", i, m->kind);
        return;
    }
    o->kind = (sm_obstacle3_kind)m->kind; /* the values are the message's */
    o->center = vec3_of(m->center);
    o->radius = m->radius;
    o->half_extents = vec3_of(m->half_extents);
    o->rpy = (sm_vec3){m->rpy[0], m->rpy[1], m->rpy[2]};
    if (m->kind != SELFMOTION_OBSTACLE3_T_HULL)
        return;
    if (m->num_vertices < 4 || m->num_vertices > SM_MAX_VERTICES) {
        snprintf(err, len, "obstacles[%d].vertices: a hull has 4 to %d vertices, got %d", i, SM_MAX_VERTICES,
                 m->num_vertices);
        return;
    }
    o->num_vertices = m->num_vertices;
    for (int k = 0; k < m->num_vertices; k++)
        o->vertices[k] = vec3_of(m->vertices[k]);
}

static void convert_item(const void *items, int i, sm_lcm_obstacles *set)
{
    const selfmotion_obstacle3_t *m = items;
    convert_obstacle(&m[i], i, &set->items3[i], set->error, sizeof set->error);
}

static void validate_items(sm_lcm_obstacles *set)
{
    sm_obstacles3_validate(set->items3, set->count, set->error, sizeof set->error);
}

static const sm_lcm_obstacle_items items_kind = {
    .family = SM_LCM_ARM,
    .item_size = sizeof(sm_obstacle3),
    .convert = convert_item,
    .validate = validate_items,
};

sm_lcm_obstacles *sm_lcm_arm_obstacles_decode(const void *buf, int size)
{
    selfmotion_obstacle3_set_t m;
    /* Once every count fits only the fingerprint can fail, before any allocation. */
    if (!set_counts_fit(buf, size) || selfmotion_obstacle3_set_t_decode(buf, 0, size, &m) < 0)
        return NULL;
    sm_lcm_obstacles *set = sm_lcm_obstacles_convert(&items_kind, m.utime, m.num_obstacles, m.obstacles);
    selfmotion_obstacle3_set_t_decode_cleanup(&m);
    return set;
}

/* The set's obstacles where the planner reads a seven-joint arm's. */
static void attach_obstacles(const sm_lcm_obstacles *set, sm_request *req)
{
    req->srs.obstacles = set ? set->items3 : NULL;
    req->srs.num_obstacles = set ? set->count : 0;
}

/* ---- requests ---- */

#define ERROR_IF(cond, ...)                                                                                     \
    do {                                                                                                        \
        if (!out->error[0] && (cond))                                                                           \
            snprintf(out->error, sizeof out->error, __VA_ARGS__);                                              \
    } while (0)

static void convert_robot(const selfmotion_arm_path_request_t *m, sm_lcm_path *out)
{
    sm_request *req = &out->req;
    sm_srs_request *s = &req->srs;
    int named = m->robot == SELFMOTION_ARM_PATH_REQUEST_T_ROBOT_IIWA14 ||
                m->robot == SELFMOTION_ARM_PATH_REQUEST_T_ROBOT_IIWA7;
    ERROR_IF(!named && m->robot != SELFMOTION_ARM_PATH_REQUEST_T_ROBOT_SRS,
             "robot: must be ROBOT_IIWA14 (1), ROBOT_IIWA7 (2) or ROBOT_SRS (3), got %d", m->robot);
    sm_request_set_robot(req, out->error[0] ? SM_ROBOT_IIWA14 : (sm_robot)m->robot);
    int lengths = m->link_length[0] != 0.0 || m->link_length[1] != 0.0 || m->link_length[2] != 0.0 ||
                  m->link_length[3] != 0.0;
    ERROR_IF(named && lengths, "link_length: only with ROBOT_SRS (robot %s has its own); leave it 0",
             sm_robot_name(req->robot));
    if (m->robot == SELFMOTION_ARM_PATH_REQUEST_T_ROBOT_SRS)
        s->d_bs = m->link_length[0], s->d_se = m->link_length[1], s->d_ew = m->link_length[2],
        s->d_wf = m->link_length[3];
    if (m->link_radius[0] != 0.0 || m->link_radius[1] != 0.0 || m->link_radius[2] != 0.0 || m->link_radius[3] != 0.0)
        memcpy(s->link_radius, m->link_radius, sizeof s->link_radius);
    req->clearance = m->clearance;
}

static void convert_joints(const selfmotion_arm_path_request_t *m, sm_lcm_path *out)
{
    sm_request *req = &out->req;
    sm_srs_request *s = &req->srs;
    ERROR_IF(m->num_joints != ARM_JOINTS,
             "num_joints: robot %s has %d joints, got %d (q_initial, q_final and the limits hold num_joints "
             "values each)",
             sm_robot_name(req->robot), ARM_JOINTS, m->num_joints);
    ERROR_IF(m->joint_limits < SELFMOTION_ARM_PATH_REQUEST_T_JOINT_LIMITS_ROBOT ||
                 m->joint_limits > SELFMOTION_ARM_PATH_REQUEST_T_JOINT_LIMITS_NONE,
             "joint_limits: unknown value %d", m->joint_limits);
    if (out->error[0])
        return;
    size_t bytes = sizeof(double) * ARM_JOINTS;
    memcpy(s->q_initial, m->q_initial, bytes);
    memcpy(s->q_final, m->q_final, bytes);
    if (m->joint_limits == SELFMOTION_ARM_PATH_REQUEST_T_JOINT_LIMITS_GIVEN) {
        memcpy(s->joint_min, m->joint_min, bytes);
        memcpy(s->joint_max, m->joint_max, bytes);
    }
    if (m->joint_limits != SELFMOTION_ARM_PATH_REQUEST_T_JOINT_LIMITS_ROBOT)
        req->has_joint_limits = m->joint_limits == SELFMOTION_ARM_PATH_REQUEST_T_JOINT_LIMITS_GIVEN;
    req->has_velocity_limits = m->has_velocity_limits;
    req->has_acceleration_limits = m->has_acceleration_limits;
    memcpy(s->velocity_max, m->velocity_max, bytes);
    memcpy(s->acceleration_max, m->acceleration_max, bytes);
}

static void convert_request(const selfmotion_arm_path_request_t *m, sm_lcm_path *out)
{
    sm_request *req = &out->req;
    const sm_lcm_shared_fields shared = SHARED_FIELDS(m);
    sm_request_init(req);
    convert_robot(m, out);
    convert_joints(m, out);
    ERROR_IF(m->path_kind != SELFMOTION_ARM_PATH_REQUEST_T_PATH_BEZIER &&
                 m->path_kind != SELFMOTION_ARM_PATH_REQUEST_T_PATH_SPLINE,
             "path_kind: unknown value %d", m->path_kind);
    req->path_kind = (sm_path_kind)m->path_kind;
    /* More than the limit is copied no further; validation rejects it. */
    req->srs.num_points = m->num_points;
    for (int k = 0; k < m->num_points && k < SM_MAX_WAYPOINTS; k++)
        req->srs.points[k] = vec3_of(m->points[k]);
    sm_lcm_convert_solver(&shared, req, out->error, sizeof out->error);
    sm_lcm_convert_run(&shared, req, out->error, sizeof out->error);
}

int sm_lcm_arm_path_decode(const void *buf, int size, sm_lcm_path *out)
{
    selfmotion_arm_path_request_t m;
    memset(out, 0, sizeof *out);
    memset(&m, 0, sizeof m); /* what a failed decode leaves is then safe to clean up */
    out->family = SM_LCM_ARM;
    if (!request_counts_fit(buf, size))
        return 0;
    if (selfmotion_arm_path_request_t_decode(buf, 0, size, &m) < 0) {
        selfmotion_arm_path_request_t_decode_cleanup(&m);
        return 0;
    }
    out->request_id = m.request_id;
    out->utime = m.utime;
    out->digest = content_digest(buf, size);
    snprintf(out->name, sizeof out->name, "%s", m.name ? m.name : "");
    convert_request(&m, out);
    selfmotion_arm_path_request_t_decode_cleanup(&m);
    return 1;
}

/* The core's JSON names of a seven-joint arm's fields, as
 * arm_path_request_t spells them. */
static const sm_lcm_field_name arm_field_names[] = {
    {"robot.d_bs", "link_length[0]"},
    {"robot.d_se", "link_length[1]"},
    {"robot.d_ew", "link_length[2]"},
    {"robot.d_wf", "link_length[3]"},
    {"link_radii[", "link_radius["},
    {"joint_limits.min", "joint_min"},
    {"joint_limits.max", "joint_max"},
    {"velocity_limits", "velocity_max"},
    {"acceleration_limits", "acceleration_max"},
    {"path.control_points", "points"},
    {"path.points", "points"},
    {"path.kind", "path_kind"},
    {"ga.", ""},
};

/* ---- replies ---- */

static void copy_sample(const sm_sample *s, int joints, selfmotion_arm_sample_t *m)
{
    m->t = s->t;
    m->r = s->r;
    m->position = (selfmotion_point3_t){s->x, s->y, s->z};
    memcpy(m->orientation, s->orientation, sizeof m->orientation);
    m->psi = s->theta_g;
    m->position_error = s->position_error;
    m->flags = (int32_t)s->flags;
    m->num_joints = joints;
    /* the encoder only reads them */
    m->q = (double *)s->q;
    m->qd = (double *)s->qd;
    m->qdd = (double *)s->qdd;
}

/* NULL (and 1) for none, NULL and 0 when out of memory. */
static int copy_samples(const sm_sample *s, int n, int joints, selfmotion_arm_sample_t **out)
{
    *out = n ? malloc(sizeof **out * (size_t)n) : NULL;
    if (n && !*out)
        return 0;
    for (int i = 0; i < n; i++)
        copy_sample(&s[i], joints, &(*out)[i]);
    return 1;
}

static void reply_summary(const sm_result *res, selfmotion_arm_trajectory_t *m)
{
    m->robot = (int8_t)res->robot;
    m->flags = (int32_t)res->flags;
    m->violations = res->violations;
    m->checks = (int32_t)res->checks;
    m->goal = (int8_t)res->goal;
    m->a6 = res->a6;
    m->objective = res->objective;
    m->psi_initial = res->theta_g_initial;
    m->psi_final = res->theta_g_final;
    m->evaluations = res->evaluations;
    m->solve_seconds = res->solve_seconds;
    m->deadline_reached = res->deadline_reached != 0;
    m->solver = (int8_t)res->solver;
    m->duration = res->duration;
    m->timing = (int8_t)res->timing;
    m->duration_joint = (int8_t)res->duration_joint;
    m->duration_limit = (int32_t)res->duration_limit;
    m->interval_resolution = res->interval_resolution;
    m->intervals_truncated = res->intervals_truncated != 0;
    m->repaired = res->repaired != 0;
    m->repair = (int8_t)res->repair;
}

static int encode_reply(int64_t request_id, int64_t obstacles_utime, int64_t utime, int status,
                        const sm_result *res, double queue_seconds, sm_lcm_bytes *out)
{
    selfmotion_arm_trajectory_t m;
    memset(&m, 0, sizeof m);
    m.utime = utime;
    m.request_id = request_id;
    m.obstacles_utime = obstacles_utime;
    m.status = status;
    m.message = (char *)res->message;
    reply_summary(res, &m);
    m.queue_seconds = queue_seconds;
    /* a refusal has no plan, and no joints */
    int joints = res->num_samples > 0 ? res->num_joints : 0;
    m.num_joints = joints;
    m.q_initial = (double *)res->q_initial;
    m.q_final = (double *)res->q_final;
    selfmotion_a6_interval_t intervals[SM_MAX_INTERVALS];
    for (int i = 0; i < res->num_intervals; i++)
        intervals[i] = (selfmotion_a6_interval_t){res->intervals[i].lo, res->intervals[i].hi};
    m.num_intervals = res->num_intervals;
    m.feasible_intervals = intervals;
    m.num_samples = res->num_samples;
    m.num_pre_samples = res->num_pre_samples;
    m.num_post_samples = res->num_post_samples;
    out->data = NULL;
    out->size = 0;
    if (copy_samples(res->samples, res->num_samples, joints, &m.samples) &&
        copy_samples(res->pre_samples, res->num_pre_samples, joints, &m.pre_samples) &&
        copy_samples(res->post_samples, res->num_post_samples, joints, &m.post_samples))
        ENCODE_INTO(selfmotion_arm_trajectory_t, &m, out);
    free(m.samples);
    free(m.pre_samples);
    free(m.post_samples);
    return status;
}

/* ---- replies read back ---- */

#define ARM_SAMPLE(f, kind, n) SM_LCM_FIELD(selfmotion_arm_sample_t, f, kind, n)
#define ARM_SAMPLE_JOINTS(f) SM_LCM_DOUBLES(selfmotion_arm_sample_t, f, num_joints)
static const sm_lcm_field arm_sample_fields[] = {
    ARM_SAMPLE(t, DOUBLE, 1),          ARM_SAMPLE(r, DOUBLE, 1),
    ARM_SAMPLE(position.x, DOUBLE, 1), ARM_SAMPLE(position.y, DOUBLE, 1),
    ARM_SAMPLE(position.z, DOUBLE, 1), ARM_SAMPLE(orientation, DOUBLE, 4),
    ARM_SAMPLE(psi, DOUBLE, 1),        ARM_SAMPLE(position_error, DOUBLE, 1),
    ARM_SAMPLE(flags, INT32, 1),       ARM_SAMPLE(num_joints, INT32, 1),
    ARM_SAMPLE_JOINTS(q),              ARM_SAMPLE_JOINTS(qd),
    ARM_SAMPLE_JOINTS(qdd),
};
static const sm_lcm_fields arm_samples = SM_LCM_FIELDS(selfmotion_arm_sample_t, arm_sample_fields);

#define ARM(f, kind, n) SM_LCM_FIELD(selfmotion_arm_trajectory_t, f, kind, n)
#define ARM_ARRAY(f, count, elements) SM_LCM_ARRAY(selfmotion_arm_trajectory_t, f, count, elements)
static const sm_lcm_field arm_reply_fields[] = {
    ARM(request_id, INT64, 1),
    ARM(obstacles_utime, INT64, 1),
    ARM(status, INT32, 1),
    ARM(message, STRING, 1),
    ARM(robot, INT8, 1),
    ARM(flags, INT32, 1),
    ARM(violations, INT32, 1),
    ARM(checks, INT32, 1),
    ARM(goal, INT8, 1),
    ARM(a6, DOUBLE, 1),
    ARM(objective, DOUBLE, 1),
    ARM(psi_initial, DOUBLE, 1),
    ARM(psi_final, DOUBLE, 1),
    ARM(evaluations, INT64, 1),
    ARM(deadline_reached, INT8, 1),
    ARM(solver, INT8, 1),
    ARM(duration, DOUBLE, 1),
    ARM(timing, INT8, 1),
    ARM(duration_joint, INT8, 1),
    ARM(duration_limit, INT32, 1),
    ARM(interval_resolution, DOUBLE, 1),
    ARM(intervals_truncated, INT8, 1),
    ARM(repaired, INT8, 1),
    ARM(repair, INT8, 1),
    ARM(num_joints, INT32, 1),
    SM_LCM_DOUBLES(selfmotion_arm_trajectory_t, q_initial, num_joints),
    SM_LCM_DOUBLES(selfmotion_arm_trajectory_t, q_final, num_joints),
    ARM(num_samples, INT32, 1),
    ARM_ARRAY(samples, num_samples, &arm_samples),
    ARM(num_pre_samples, INT32, 1),
    ARM_ARRAY(pre_samples, num_pre_samples, &arm_samples),
    ARM(num_post_samples, INT32, 1),
    ARM_ARRAY(post_samples, num_post_samples, &arm_samples),
    ARM(num_intervals, INT32, 1),
    ARM_ARRAY(feasible_intervals, num_intervals, &sm_lcm_interval_fields),
};
static const sm_lcm_fields reply_table = SM_LCM_FIELDS(selfmotion_arm_trajectory_t, arm_reply_fields);

static void reply_destroy(void *reply)
{
    selfmotion_arm_trajectory_t_decode_cleanup(reply);
    free(reply);
}

static void *reply_create(const void *buf, int size)
{
    selfmotion_arm_trajectory_t *m = NULL;
    if (reply_fits(buf, size))
        DECODE_NEW(selfmotion_arm_trajectory_t, buf, size, m);
    return m;
}

static void reply_info(const void *reply, sm_lcm_reply_info *info)
{
    *info = SM_LCM_REPLY_INFO(*(const selfmotion_arm_trajectory_t *)reply, SM_LCM_ARM);
}

static int64_t reply_fingerprint(void) { return __selfmotion_arm_trajectory_t_get_hash(); }

/* ---- the client's side ---- */

int sm_lcm_encode_arm_request(int64_t request_id, int64_t utime, const char *name, const sm_request *req,
                              sm_lcm_bytes *out)
{
    const sm_srs_request *s = &req->srs;
    selfmotion_point3_t points[SM_MAX_WAYPOINTS];
    int n = s->num_points < 0 ? 0 : s->num_points < SM_MAX_WAYPOINTS ? s->num_points : SM_MAX_WAYPOINTS;
    for (int k = 0; k < n; k++)
        points[k] = point3_of(s->points[k]);
    int srs = req->robot == SM_ROBOT_SRS;
    selfmotion_arm_path_request_t m = {
        .utime = utime,
        .request_id = request_id,
        .name = (char *)(name ? name : ""),
        .robot = (int8_t)req->robot,
        .link_length = {srs ? s->d_bs : 0.0, srs ? s->d_se : 0.0, srs ? s->d_ew : 0.0, srs ? s->d_wf : 0.0},
        .clearance = req->clearance,
        /* the limits in use, given: the robot's own default is then explicit */
        .joint_limits = req->has_joint_limits ? SELFMOTION_ARM_PATH_REQUEST_T_JOINT_LIMITS_GIVEN
                                              : SELFMOTION_ARM_PATH_REQUEST_T_JOINT_LIMITS_NONE,
        .has_velocity_limits = req->has_velocity_limits != 0,
        .has_acceleration_limits = req->has_acceleration_limits != 0,
        .path_kind = req->path_kind == SM_PATH_SPLINE ? SELFMOTION_ARM_PATH_REQUEST_T_PATH_SPLINE
                                                      : SELFMOTION_ARM_PATH_REQUEST_T_PATH_BEZIER,
        .pose_tolerance = req->pose_tolerance,
        .num_samples = req->num_samples,
        .duration = req->duration,
        .duration_auto = req->auto_duration != 0,
        .timing = (int8_t)req->timing,
        .solver = (int8_t)req->solver,
        .a6 = req->a6,
        .repair = req->repair != 0,
        .deadline_ms = req->deadline_ms,
        .population = req->ga.population,
        .generations = req->ga.generations,
        .selection_rate = req->ga.selection_rate,
        .mutation_rate = req->ga.mutation_rate,
        .a6_min = req->ga.a6_min,
        .a6_max = req->ga.a6_max,
        .seed = (int64_t)req->ga.seed,
        .scan_resolution = req->scan_resolution,
        .feasible_intervals = req->feasible_intervals != 0,
        .swept_checks = req->swept_checks ? SELFMOTION_ARM_PATH_REQUEST_T_SWEPT_ON : SELFMOTION_ARM_PATH_REQUEST_T_SWEPT_OFF,
        .num_points = n,
        .points = points,
        .num_joints = ARM_JOINTS,
        /* the encoder only reads them */
        .q_initial = (double *)s->q_initial,
        .q_final = (double *)s->q_final,
        .joint_min = (double *)s->joint_min,
        .joint_max = (double *)s->joint_max,
        .velocity_max = (double *)s->velocity_max,
        .acceleration_max = (double *)s->acceleration_max,
    };
    memcpy(m.link_radius, s->link_radius, sizeof m.link_radius);
    ENCODE_INTO(selfmotion_arm_path_request_t, &m, out);
    return out->data != NULL;
}

int sm_lcm_encode_arm_obstacles(int64_t utime, const sm_obstacle3 *obstacles, int count, sm_lcm_bytes *out)
{
    selfmotion_obstacle3_t *items = calloc((size_t)(count > 0 ? count : 1), sizeof *items);
    selfmotion_point3_t *verts = calloc((size_t)(count > 0 ? count : 1) * SM_MAX_VERTICES, sizeof *verts);
    out->data = NULL;
    out->size = 0;
    if (items && verts) {
        for (int i = 0; i < count; i++) {
            const sm_obstacle3 *o = &obstacles[i];
            int hull = o->kind == SM_OBSTACLE3_HULL;
            selfmotion_point3_t *v = verts + (size_t)i * SM_MAX_VERTICES;
            for (int k = 0; hull && k < o->num_vertices && k < SM_MAX_VERTICES; k++)
                v[k] = point3_of(o->vertices[k]);
            items[i] = (selfmotion_obstacle3_t){
                .kind = (int8_t)o->kind,
                .center = point3_of(o->center),
                .radius = o->radius,
                .half_extents = point3_of(o->half_extents),
                .rpy = {o->rpy.x, o->rpy.y, o->rpy.z},
                .num_vertices = hull ? o->num_vertices : 0,
                .vertices = v,
            };
        }
        selfmotion_obstacle3_set_t m = {.utime = utime, .num_obstacles = count, .obstacles = items};
        ENCODE_INTO(selfmotion_obstacle3_set_t, &m, out);
    }
    free(items);
    free(verts);
    return out->data != NULL;
}

const sm_lcm_family_ops sm_lcm_arm_family = {
    .family = SM_LCM_ARM,
    .request_type = "arm_path_request_t",
    .obstacles_type = "obstacle3_set_t",
    .request_label = "arm request", /* it may share its request_id with a planar one */
    .prepare = prepare,
    .own_fingerprint = own_fingerprint,
    .request_fingerprint = request_fingerprint,
    .decode_path = sm_lcm_arm_path_decode,
    .decode_obstacles = sm_lcm_arm_obstacles_decode,
    .attach_obstacles = attach_obstacles,
    .encode_reply = encode_reply,
    .field_names = arm_field_names,
    .num_field_names = sizeof arm_field_names / sizeof *arm_field_names,
    .reply_type = "arm_trajectory_t",
    .reply_fingerprint = reply_fingerprint,
    .reply_create = reply_create,
    .reply_destroy = reply_destroy,
    .reply_info = reply_info,
    .reply_fields = &reply_table,
};
