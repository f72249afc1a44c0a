/* LCM glue: selfmotion's LCM types to and from the core's structs.  Nothing
 * else encodes or decodes them. */
#include <math.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "selfmotion_daemon_status_t.h"
#include "selfmotion_joint_trajectory_t.h"
#include "selfmotion_obstacle_set_t.h"
#include "selfmotion_path_request_t.h"
#include "selfmotion_plan_progress_t.h"
#include <selfmotion/lcm.h>

struct sm_lcm_obstacles {
    atomic_int refs;
    int64_t utime;
    int count;
    sm_obstacle *items;
    char error[SM_MESSAGE_LEN];
};

static void measure_layout_once(void);

void sm_lcm_prepare(void)
{
    measure_layout_once();
    (void)__selfmotion_path_request_t_get_hash();
    (void)__selfmotion_obstacle_set_t_get_hash();
    (void)__selfmotion_joint_trajectory_t_get_hash();
    (void)__selfmotion_plan_progress_t_get_hash();
    (void)__selfmotion_daemon_status_t_get_hash();
}

void sm_lcm_bytes_free(sm_lcm_bytes *b)
{
    free(b->data);
    b->data = NULL;
    b->size = 0;
}

sm_lcm_bytes sm_lcm_bytes_copy(const sm_lcm_bytes *b)
{
    sm_lcm_bytes copy = {malloc((size_t)b->size), b->size};
    if (copy.data)
        memcpy(copy.data, b->data, (size_t)b->size);
    else
        copy.size = 0;
    return copy;
}

/* ---- untrusted bytes ----
 * The generated decoders allocate count x element bytes before they check
 * that the message holds that many elements, and write through the pointer
 * even when that allocation failed: a packet announcing 2^31 points crashes
 * them.  So the counts are read off the wire first, and a count that is
 * negative or cannot fit in the bytes left is refused as undecodable. */

typedef struct {
    const unsigned char *p;
    int size, pos;
} wire;

static int wire_skip(wire *w, int64_t n)
{
    if (n < 0 || w->size - w->pos < n)
        return 0;
    w->pos += (int)n;
    return 1;
}

static int wire_int32(wire *w, int32_t *v)
{
    if (w->size - w->pos < 4)
        return 0;
    const unsigned char *b = w->p + w->pos;
    *v = (int32_t)((uint32_t)b[0] << 24 | (uint32_t)b[1] << 16 | (uint32_t)b[2] << 8 | b[3]);
    w->pos += 4;
    return 1;
}

static int wire_int64(wire *w, int64_t *v)
{
    int32_t hi, lo;
    if (!wire_int32(w, &hi) || !wire_int32(w, &lo))
        return 0;
    *v = (int64_t)((uint64_t)(uint32_t)hi << 32 | (uint32_t)lo);
    return 1;
}

/* A count of elements that take at least element_size bytes each. */
static int wire_count(wire *w, int element_size, int32_t *n)
{
    return wire_int32(w, n) && *n >= 0 && *n <= (w->size - w->pos) / element_size;
}

/* Where the counts sit is measured from the generated encoders, so that
 * it follows the .lcm files: encode two messages that differ only in one
 * count (0 and 1, big-endian: the first byte that differs is the count's
 * last) or in the name's length, and the offsets and element sizes fall
 * out.  A message is then a run of stretches: a fixed head, a count (or
 * the name's length) and its elements. */
typedef struct {
    int head;    /* bytes before the count: fixed fields */
    int element; /* bytes per element (1 for the name) */
} stretch;

/* path_request_t: the name, the control points, the waypoints, then a
 * fixed tail.  obstacle_set_t: the obstacles, each an obstacle_t of a
 * fixed head, its vertices and a fixed tail.  joint_trajectory_t: the
 * message, the samples, pre_samples, post_samples and feasible_intervals,
 * then a fixed tail. */
enum { PATH_STRETCHES = 3, REPLY_STRETCHES = 5 };
static struct {
    stretch path[PATH_STRETCHES];
    int path_tail;
    stretch set, obstacle;
    int set_tail, obstacle_tail;
    stretch reply[REPLY_STRETCHES];
    int reply_tail;
} layout;

/* The first byte at which a and b differ, of n. */
static int first_difference(const unsigned char *a, const unsigned char *b, int n)
{
    int i = 0;
    while (i < n && a[i] == b[i])
        i++;
    return i;
}

typedef struct {
    unsigned char bytes[512];
    int size;
} probe;

static void encode_path(const selfmotion_path_request_t *m, probe *out)
{
    out->size = selfmotion_path_request_t_encoded_size(m);
    if (out->size > (int)sizeof out->bytes || selfmotion_path_request_t_encode(out->bytes, 0, out->size, m) < 0)
        abort(); /* the types changed beyond this probe's room: make it larger */
}

static void encode_set(const selfmotion_obstacle_set_t *m, probe *out)
{
    out->size = selfmotion_obstacle_set_t_encoded_size(m);
    if (out->size > (int)sizeof out->bytes || selfmotion_obstacle_set_t_encode(out->bytes, 0, out->size, m) < 0)
        abort();
}

static void encode_trajectory(const selfmotion_joint_trajectory_t *m, probe *out)
{
    out->size = selfmotion_joint_trajectory_t_encoded_size(m);
    if (out->size > (int)sizeof out->bytes ||
        selfmotion_joint_trajectory_t_encode(out->bytes, 0, out->size, m) < 0)
        abort();
}

/* The offset of the count in which b differs from a (a: 0, b: 1). */
static int count_at(const probe *a, const probe *b)
{
    return first_difference(a->bytes, b->bytes, a->size < b->size ? a->size : b->size) - 3;
}

static void measure_path(void)
{
    selfmotion_point2_t pt = {0.0, 0.0};
    selfmotion_path_request_t m;
    memset(&m, 0, sizeof m);
    probe base, named, one_point, one_waypoint;
    m.name = "";
    encode_path(&m, &base);
    m.name = "x";
    encode_path(&m, &named);
    m.name = "";
    m.num_control_points = 1;
    m.control_points = &pt;
    encode_path(&m, &one_point);
    m.num_control_points = 0;
    m.num_waypoints = 1;
    m.waypoints = &pt;
    encode_path(&m, &one_waypoint);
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
    encode_set(&m, &none);
    m.num_obstacles = 1;
    m.obstacles = &o;
    encode_set(&m, &one);
    o.num_vertices = 1;
    o.vertices = &pt;
    encode_set(&m, &one_vertex);
    int obstacles_at = count_at(&none, &one), vertices_at = count_at(&one, &one_vertex);
    layout.set = (stretch){obstacles_at, one.size - none.size};
    layout.set_tail = none.size - (obstacles_at + 4);
    layout.obstacle = (stretch){vertices_at - (obstacles_at + 4), one_vertex.size - one.size};
    layout.obstacle_tail = one.size - (vertices_at + 4);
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
    encode_trajectory(&m, &base);
    for (int k = 0; k < REPLY_STRETCHES; k++) {
        selfmotion_joint_trajectory_t o = m;
        if (k == 0)
            o.message = "x";
        int32_t *count[] = {NULL, &o.num_samples, &o.num_pre_samples, &o.num_post_samples, &o.num_intervals};
        if (k > 0)
            *count[k] = 1;
        o.samples = o.pre_samples = o.post_samples = &sample;
        o.feasible_intervals = &interval;
        encode_trajectory(&o, &one[k]);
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

/* A stretch: its head, then a count of elements that fit in what is left
 * (each takes at least s->element bytes), and with skip_elements their
 * bytes (an obstacle's own vary: the caller walks them). */
static int wire_stretch(wire *w, const stretch *s, int skip_elements, int32_t *n)
{
    return wire_skip(w, s->head) && wire_count(w, s->element, n) &&
           (!skip_elements || wire_skip(w, (int64_t)s->element * *n));
}

/* A string's stretch: its length counts the NUL, which must be there. */
static int wire_string(wire *w, const stretch *s)
{
    int32_t n;
    return wire_stretch(w, s, 1, &n) && n >= 1 && w->p[w->pos - 1] == 0;
}

/* A message laid out as a string, count - 1 arrays of fixed-size
 * elements, and a fixed tail: a request and a reply both. */
static int stretches_fit(const void *buf, int size, const stretch *s, int count, int tail)
{
    wire w = {buf, size, 0};
    int32_t n;
    if (!wire_string(&w, &s[0]))
        return 0;
    for (int k = 1; k < count; k++)
        if (!wire_stretch(&w, &s[k], 1, &n))
            return 0;
    return wire_skip(&w, tail);
}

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
static int reply_counts_fit(const void *buf, int size)
{
    measure_layout_once();
    return stretches_fit(buf, size, layout.reply, REPLY_STRETCHES, layout.reply_tail);
}

static int obstacle_counts_fit(const void *buf, int size)
{
    wire w = {buf, size, 0};
    int32_t n, v;
    measure_layout_once();
    if (!wire_stretch(&w, &layout.set, 0, &n))
        return 0;
    for (int32_t i = 0; i < n; i++)
        if (!wire_stretch(&w, &layout.obstacle, 1, &v) ||
            !wire_skip(&w, layout.obstacle_tail))
            return 0;
    return wire_skip(&w, layout.set_tail);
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

sm_lcm_obstacles *sm_lcm_obstacles_decode(const void *buf, int size)
{
    selfmotion_obstacle_set_t m;
    /* Once every count fits, only the fingerprint can fail the decode, and
     * that before it allocates: a cleanup after a failure here would free
     * the unset pointers of the obstacles it had not reached. */
    if (!obstacle_counts_fit(buf, size) || selfmotion_obstacle_set_t_decode(buf, 0, size, &m) < 0)
        return NULL;
    sm_lcm_obstacles *set = calloc(1, sizeof *set);
    int n = m.num_obstacles;
    if (set && n > 0 && n <= SM_MAX_OBSTACLES && !(set->items = calloc((size_t)n, sizeof *set->items))) {
        free(set);
        set = NULL;
    }
    if (set) {
        atomic_init(&set->refs, 1);
        set->utime = m.utime;
        if (n > SM_MAX_OBSTACLES)
            snprintf(set->error, sizeof set->error, "obstacles: at most %d, got %d", SM_MAX_OBSTACLES, n);
        for (int i = 0; i < n && !set->error[0]; i++)
            convert_obstacle(&m.obstacles[i], i, &set->items[i], set->error, sizeof set->error);
        if (!set->error[0]) {
            set->count = n;
            sm_obstacles_validate(set->items, n, set->error, sizeof set->error);
        }
    }
    selfmotion_obstacle_set_t_decode_cleanup(&m);
    return set;
}

const char *sm_lcm_obstacles_error(const sm_lcm_obstacles *set)
{
    return set->error[0] ? set->error : NULL;
}

int64_t sm_lcm_obstacles_utime(const sm_lcm_obstacles *set) { return set->utime; }
int sm_lcm_obstacles_count(const sm_lcm_obstacles *set) { return set->count; }

sm_lcm_obstacles *sm_lcm_obstacles_retain(sm_lcm_obstacles *set)
{
    if (set)
        atomic_fetch_add(&set->refs, 1);
    return set;
}

void sm_lcm_obstacles_release(sm_lcm_obstacles *set)
{
    if (set && atomic_fetch_sub(&set->refs, 1) == 1) {
        free(set->items);
        free(set);
    }
}

/* ---- path requests ---- */

/* FNV-1a over the message with its utime (bytes 8..15, after the
 * fingerprint) taken as zero: a retry carries a new utime. */
static uint64_t content_digest(const unsigned char *buf, int size)
{
    uint64_t h = 0xcbf29ce484222325ull;
    for (int i = 0; i < size; i++) {
        h ^= (i >= 8 && i < 16) ? 0u : buf[i];
        h *= 0x100000001b3ull;
    }
    return h;
}

/* Zero means the default wherever zero is not meaningful itself (see
 * path_request_t.lcm). */
static double or_default(double v, double dflt) { return v == 0.0 ? dflt : v; }

static void convert_ga(const selfmotion_path_request_t *m, sm_ga_params *ga, char *err, size_t len)
{
    ga->population = m->population ? m->population : ga->population;
    ga->generations = m->generations ? m->generations : ga->generations;
    ga->selection_rate = or_default(m->selection_rate, ga->selection_rate);
    ga->mutation_rate = or_default(m->mutation_rate, ga->mutation_rate);
    if (m->a6_min != 0.0 || m->a6_max != 0.0) {
        ga->a6_min = m->a6_min;
        ga->a6_max = m->a6_max;
    }
    if (m->seed < 0 || m->seed > (INT64_C(1) << 53))
        snprintf(err, len, "seed: must be 0 to 2^53, got %lld", (long long)m->seed);
    else
        ga->seed = (uint64_t)m->seed;
}

static void convert_solver(const selfmotion_path_request_t *m, sm_request *req, char *err, size_t len)
{
    if (m->solver != SELFMOTION_PATH_REQUEST_T_SOLVER_GA && m->solver != SELFMOTION_PATH_REQUEST_T_SOLVER_GA_NLOPT &&
        m->solver != SELFMOTION_PATH_REQUEST_T_SOLVER_EXACT && m->solver != SELFMOTION_PATH_REQUEST_T_SOLVER_FIXED)
        snprintf(err, len, "solver: unknown value %d", m->solver);
    else if (m->solver != SELFMOTION_PATH_REQUEST_T_SOLVER_FIXED && m->a6 != 0.0)
        snprintf(err, len, "a6: only with SOLVER_FIXED (the other solvers choose a6), got %g", m->a6);
    req->solver = (sm_solver)m->solver; /* the enum values are the message's */
    req->a6 = m->a6;
    req->repair = m->repair != 0;
    req->deadline_ms = m->deadline_ms;
}

static void convert_path(const selfmotion_path_request_t *m, sm_lcm_path *out)
{
    sm_request *req = &out->req;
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
    req->pose_tolerance = or_default(m->pose_tolerance, req->pose_tolerance);
    req->num_samples = m->num_samples ? m->num_samples : req->num_samples;
    req->duration = or_default(m->duration, req->duration);
    req->auto_duration = m->duration_auto || (m->duration < 0.0 && isfinite(m->duration));
    req->timing = (sm_timing)m->timing;
    req->scan_resolution = or_default(m->scan_resolution, req->scan_resolution);
    req->feasible_intervals = m->feasible_intervals;
    req->swept_checks = m->swept_checks != SELFMOTION_PATH_REQUEST_T_SWEPT_OFF;
    convert_solver(m, req, out->error, sizeof out->error);
    if (!out->error[0] && m->path_kind != SELFMOTION_PATH_REQUEST_T_PATH_BEZIER &&
        m->path_kind != SELFMOTION_PATH_REQUEST_T_PATH_SPLINE)
        snprintf(out->error, sizeof out->error, "path_kind: unknown value %d", m->path_kind);
    if (!out->error[0] && m->path_kind == SELFMOTION_PATH_REQUEST_T_PATH_SPLINE && m->num_control_points)
        snprintf(out->error, sizeof out->error, "control_points: must be empty with PATH_SPLINE (the path is the waypoints)");
    if (!out->error[0] && m->path_kind != SELFMOTION_PATH_REQUEST_T_PATH_SPLINE && m->num_waypoints)
        snprintf(out->error, sizeof out->error, "waypoints: only with PATH_SPLINE");
    if (!out->error[0] && m->timing != SELFMOTION_PATH_REQUEST_T_TIMING_REST_TO_REST &&
        m->timing != SELFMOTION_PATH_REQUEST_T_TIMING_LINEAR)
        snprintf(out->error, sizeof out->error, "timing: unknown value %d", m->timing);
    if (!out->error[0] && (m->swept_checks < SELFMOTION_PATH_REQUEST_T_SWEPT_DEFAULT ||
                           m->swept_checks > SELFMOTION_PATH_REQUEST_T_SWEPT_OFF))
        snprintf(out->error, sizeof out->error, "swept_checks: unknown value %d", m->swept_checks);
    if (!out->error[0])
        convert_ga(m, &req->ga, out->error, sizeof out->error);
}

int sm_lcm_path_other_version(const void *buf, int size, sm_lcm_path *out)
{
    wire w = {buf, size, 0};
    int64_t hash;
    memset(out, 0, sizeof *out);
    if (!wire_int64(&w, &hash) || !wire_int64(&w, &out->utime) || !wire_int64(&w, &out->request_id))
        return 0;
    /* One of this version's other types is a client on the wrong channel,
     * not an older client: garbage. */
    if (hash == __selfmotion_path_request_t_get_hash() || hash == __selfmotion_obstacle_set_t_get_hash() ||
        hash == __selfmotion_joint_trajectory_t_get_hash() || hash == __selfmotion_plan_progress_t_get_hash() ||
        hash == __selfmotion_daemon_status_t_get_hash()) {
        out->utime = out->request_id = 0;
        return 0;
    }
    snprintf(out->error, sizeof out->error,
             "path_request_t: fingerprint %016llx is another version of the type: this daemon reads "
             "selfmotion.path_request_t of selfmotion %s (fingerprint %016llx); regenerate the types "
             "from its .lcm files",
             (unsigned long long)hash, SM_VERSION,
             (unsigned long long)__selfmotion_path_request_t_get_hash());
    return 1;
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

static int lcm_status(sm_status st)
{
    switch (st) {
    case SM_OK: return SM_LCM_OK;
    case SM_INFEASIBLE: return SM_LCM_INFEASIBLE;
    case SM_TIMEOUT: return SM_LCM_TIMEOUT;
    case SM_INVALID: return SM_LCM_INVALID;
    default: return SM_LCM_INTERNAL;
    }
}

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
    return encode_reply(request_id, obstacles_utime, utime, lcm_status(res->status), res, 0.0, out);
}

int sm_lcm_encode_bare_reply(int64_t request_id, int64_t obstacles_utime, int64_t utime, int status,
                             const char *message, sm_lcm_bytes *out)
{
    sm_result res;
    memset(&res, 0, sizeof res);
    snprintf(res.message, sizeof res.message, "%s", message);
    return encode_reply(request_id, obstacles_utime, utime, status, &res, 0.0, out);
}

/* The core's messages name a field as JSON spells it; a client over LCM
 * reads the names of its own message.  Where they differ: */
static const struct {
    const char *json, *lcm;
} lcm_field_names[] = {
    {"links[", "link_length["},
    {"joint_limits.min", "joint_min"},
    {"joint_limits.max", "joint_max"},
    {"velocity_limits", "velocity_max"},
    {"acceleration_limits", "acceleration_max"},
    {"path.points", "waypoints"},
    {"path.kind", "path_kind"},
    {"ga.", ""}, /* the GA's fields are the request's own */
};

static int name_char(char c) { return c == '_' || c == '.' || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9'); }

/* The LCM name of the JSON name that starts at c (its length in *skip), or
 * NULL: none starts there, or c is inside a longer name. */
static const char *lcm_name_at(const char *msg, const char *c, size_t *skip)
{
    if (c > msg && name_char(c[-1]))
        return NULL;
    for (size_t k = 0; k < sizeof lcm_field_names / sizeof lcm_field_names[0]; k++) {
        const char *json = lcm_field_names[k].json;
        *skip = strlen(json);
        if (strncmp(c, json, *skip) != 0)
            continue;
        /* a name ending in '[' or '.' goes on; any other must end here */
        if (json[*skip - 1] == '[' || json[*skip - 1] == '.' || !name_char(c[*skip]))
            return lcm_field_names[k].lcm;
    }
    return NULL;
}

static void name_lcm_fields(char *msg, size_t len)
{
    char out[SM_MESSAGE_LEN];
    size_t o = 0, skip;
    for (const char *c = msg; *c && o + 1 < sizeof out;) {
        const char *lcm = lcm_name_at(msg, c, &skip);
        if (!lcm) {
            out[o++] = *c++;
            continue;
        }
        for (; *lcm && o + 1 < sizeof out; lcm++)
            out[o++] = *lcm;
        c += skip;
    }
    out[o] = '\0';
    snprintf(msg, len, "%s", out);
}

int sm_lcm_answer(sm_planner *planner, const sm_lcm_path *path, const sm_lcm_obstacles *obstacles,
                  int64_t utime, double queue_seconds, sm_lcm_bytes *out, sm_progress *final)
{
    int64_t obstacles_utime = obstacles ? obstacles->utime : 0;
    char msg[SM_MESSAGE_LEN];
    if (path->error[0])
        return sm_lcm_encode_bare_reply(path->request_id, obstacles_utime, utime, SM_LCM_INVALID,
                                        path->error, out);
    if (obstacles && obstacles->error[0]) {
        snprintf(msg, sizeof msg, "%.300s (obstacle set utime %lld)", obstacles->error,
                 (long long)obstacles->utime);
        return sm_lcm_encode_bare_reply(path->request_id, obstacles_utime, utime, SM_LCM_INVALID, msg,
                                        out);
    }
    sm_request req = path->req;
    req.obstacles = obstacles ? obstacles->items : NULL;
    req.num_obstacles = obstacles ? obstacles->count : 0;
    sm_result res;
    sm_status st = sm_planner_solve(planner, &req, &res);
    if (st == SM_INVALID)
        name_lcm_fields(res.message, sizeof res.message);
    if (final) {
        final->generation = final->generations = req.ga.generations;
        final->best_objective = res.objective;
        final->best_violations = res.violations;
        final->evaluations = res.evaluations;
    }
    int status = encode_reply(path->request_id, obstacles_utime, utime, lcm_status(res.status), &res,
                              queue_seconds, out);
    sm_result_free(&res);
    return status;
}

/* ---- progress and status ---- */

#define ENCODE_INTO(type, msg, out)                                                              \
    do {                                                                                          \
        int size_ = type##_encoded_size(msg);                                                     \
        (out)->data = malloc((size_t)size_);                                                      \
        (out)->size = 0;                                                                          \
        if ((out)->data && type##_encode((out)->data, 0, size_, msg) == size_)                    \
            (out)->size = size_;                                                                  \
        else                                                                                      \
            sm_lcm_bytes_free(out);                                                               \
    } while (0)

int sm_lcm_encode_progress(int64_t request_id, int64_t utime, const sm_progress *p, int done,
                           sm_lcm_bytes *out)
{
    selfmotion_plan_progress_t m = {
        .utime = utime,
        .request_id = request_id,
        .generation = p->generation,
        .generations = p->generations,
        .best_objective = p->best_objective,
        .best_feasible = p->best_violations == 0,
        .best_violations = p->best_violations,
        .evaluations = p->evaluations,
        .done = done != 0,
    };
    ENCODE_INTO(selfmotion_plan_progress_t, &m, out);
    return out->data != NULL;
}

int sm_lcm_encode_status(int64_t utime, const sm_lcm_counters *c, sm_lcm_bytes *out)
{
    selfmotion_daemon_status_t m = {
        .utime = utime,
        .version = (char *)(c->version ? c->version : ""),
        .instance = (char *)(c->instance ? c->instance : ""),
        .stopping = c->stopping != 0,
        .fleet_size = c->fleet_size,
        .other_version_requests = c->other_version_requests,
        .unavailable_replies = c->unavailable_replies,
        .timeouts = c->timeouts,
        .deadlines_reached = c->deadlines_reached,
        .requests_for_others = c->requests_for_others,
        .uptime_seconds = c->uptime_seconds,
        .requests_received = c->requests_received,
        .replies_sent = c->replies_sent,
        .decode_errors = c->decode_errors,
        .invalid_requests = c->invalid_requests,
        .busy_replies = c->busy_replies,
        .duplicate_requests = c->duplicate_requests,
        .joined_retries = c->joined_retries,
        .obstacle_sets = c->obstacle_sets,
        .invalid_obstacle_sets = c->invalid_obstacle_sets,
        .queue_depth = c->queue_depth,
        .queue_capacity = c->queue_capacity,
        .workers = c->workers,
        .in_flight = c->in_flight,
        .mean_plan_ms = c->mean_plan_ms,
        .max_plan_ms = c->max_plan_ms,
    };
    ENCODE_INTO(selfmotion_daemon_status_t, &m, out);
    return out->data != NULL;
}

int sm_lcm_status_sender(const void *buf, int size, sm_lcm_sender *out)
{
    selfmotion_daemon_status_t m;
    memset(out, 0, sizeof *out);
    memset(&m, 0, sizeof m); /* what a failed decode leaves is then safe to clean up */
    if (selfmotion_daemon_status_t_decode(buf, 0, size, &m) < 0) {
        selfmotion_daemon_status_t_decode_cleanup(&m);
        return 0;
    }
    snprintf(out->instance, sizeof out->instance, "%s", m.instance ? m.instance : "");
    out->workers = m.workers;
    out->fleet_size = m.fleet_size;
    out->stopping = m.stopping != 0;
    selfmotion_daemon_status_t_decode_cleanup(&m);
    return 1;
}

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

/* Through sm_lcm_reply_decode, so that bytes from the bus have their
 * counts checked before the generated decoder allocates for them. */
int sm_lcm_reply_peek(const void *buf, int size, sm_lcm_reply_info *info)
{
    sm_lcm_reply *reply = sm_lcm_reply_decode(buf, size, info);
    int decoded = reply != NULL;
    sm_lcm_reply_free(reply);
    return decoded;
}

/* ---- replies compared ---- */

struct sm_lcm_reply {
    selfmotion_joint_trajectory_t m;
};

sm_lcm_reply *sm_lcm_reply_decode(const void *buf, int size, sm_lcm_reply_info *info)
{
    if (!reply_counts_fit(buf, size))
        return NULL;
    sm_lcm_reply *r = calloc(1, sizeof *r); /* zeros: a failed decode is safe to clean up */
    if (r && selfmotion_joint_trajectory_t_decode(buf, 0, size, &r->m) < 0) {
        selfmotion_joint_trajectory_t_decode_cleanup(&r->m);
        free(r);
        r = NULL;
    }
    if (r && info)
        *info = (sm_lcm_reply_info){r->m.request_id, r->m.status, r->m.solve_seconds, r->m.obstacles_utime,
                                    r->m.deadline_reached != 0};
    return r;
}

void sm_lcm_reply_free(sm_lcm_reply *reply)
{
    if (reply) {
        selfmotion_joint_trajectory_t_decode_cleanup(&reply->m);
        free(reply);
    }
}

/* The fields compared, in the .lcm files' order, so that nothing is left
 * out unnoticed: a field added to a type belongs in its table (test_lcm_glue
 * flips every byte of a reply and expects each flip to show). */
typedef enum { F_INT64, F_INT32, F_INT8, F_DOUBLE, F_STRING, F_SAMPLES, F_INTERVALS } field_kind;

typedef struct {
    const char *name;
    size_t offset;
    field_kind kind;
    int n;        /* a fixed array's length, 1 for a scalar */
    size_t count; /* F_SAMPLES, F_INTERVALS: the offset of their count */
} field;

#define SAMPLE(f, kind, n) {#f, offsetof(selfmotion_trajectory_sample_t, f), kind, n, 0}
static const field sample_fields[] = {
    SAMPLE(t, F_DOUBLE, 1),        SAMPLE(r, F_DOUBLE, 1),  SAMPLE(position.x, F_DOUBLE, 1),
    SAMPLE(position.y, F_DOUBLE, 1), SAMPLE(theta_g, F_DOUBLE, 1), SAMPLE(q, F_DOUBLE, 3),
    SAMPLE(qd, F_DOUBLE, 3),       SAMPLE(qdd, F_DOUBLE, 3), SAMPLE(position_error, F_DOUBLE, 1),
    SAMPLE(flags, F_INT32, 1),
};

#define INTERVAL(f) {#f, offsetof(selfmotion_a6_interval_t, f), F_DOUBLE, 1, 0}
static const field interval_fields[] = {INTERVAL(lo), INTERVAL(hi)};

/* utime, solve_seconds and queue_seconds are left out: they differ from one
 * run to the next. */
#define REPLY(f, kind, n) {#f, offsetof(selfmotion_joint_trajectory_t, f), kind, n, 0}
#define REPLY_ARRAY(f, kind, count) \
    {#f, offsetof(selfmotion_joint_trajectory_t, f), kind, 1, offsetof(selfmotion_joint_trajectory_t, count)}
static const field reply_fields[] = {
    REPLY(request_id, F_INT64, 1),
    REPLY(obstacles_utime, F_INT64, 1),
    REPLY(status, F_INT32, 1),
    REPLY(message, F_STRING, 1),
    REPLY(flags, F_INT32, 1),
    REPLY(violations, F_INT32, 1),
    REPLY(checks, F_INT32, 1),
    REPLY(goal, F_INT8, 1),
    REPLY(a6, F_DOUBLE, 1),
    REPLY(objective, F_DOUBLE, 1),
    REPLY(theta_g_initial, F_DOUBLE, 1),
    REPLY(theta_g_final, F_DOUBLE, 1),
    REPLY(q_initial, F_DOUBLE, 3),
    REPLY(q_final, F_DOUBLE, 3),
    REPLY(evaluations, F_INT64, 1),
    REPLY(deadline_reached, F_INT8, 1),
    REPLY(solver, F_INT8, 1),
    REPLY(duration, F_DOUBLE, 1),
    REPLY(timing, F_INT8, 1),
    REPLY(duration_joint, F_INT8, 1),
    REPLY(duration_limit, F_INT32, 1),
    REPLY(num_samples, F_INT32, 1),
    REPLY_ARRAY(samples, F_SAMPLES, num_samples),
    REPLY(repaired, F_INT8, 1),
    REPLY(repair, F_INT8, 1),
    REPLY(num_pre_samples, F_INT32, 1),
    REPLY_ARRAY(pre_samples, F_SAMPLES, num_pre_samples),
    REPLY(num_post_samples, F_INT32, 1),
    REPLY_ARRAY(post_samples, F_SAMPLES, num_post_samples),
    REPLY(interval_resolution, F_DOUBLE, 1),
    REPLY(intervals_truncated, F_INT8, 1),
    REPLY(num_intervals, F_INT32, 1),
    REPLY_ARRAY(feasible_intervals, F_INTERVALS, num_intervals),
};

typedef struct {
    double tolerance;
    sm_lcm_difference *diffs;
    int max;
    long count;
} comparison;

static int same_double(double a, double b, double tolerance)
{
    if (isnan(a) || isnan(b))
        return isnan(a) && isnan(b); /* whatever their payloads */
    if (tolerance == 0.0) {
        uint64_t x, y;
        memcpy(&x, &a, sizeof x);
        memcpy(&y, &b, sizeof y);
        return x == y;
    }
    if (a == b) /* infinities, and -0 and 0 */
        return 1;
    return isfinite(a) && isfinite(b) && fabs(a - b) <= tolerance * fmax(fabs(a), fabs(b));
}

static int64_t read_int(const unsigned char *p, field_kind kind)
{
    int64_t v64;
    int32_t v32;
    int8_t v8;
    if (kind == F_INT64)
        return memcpy(&v64, p, sizeof v64), v64;
    if (kind == F_INT32)
        return memcpy(&v32, p, sizeof v32), v32;
    return memcpy(&v8, p, sizeof v8), v8;
}

/* A string as a value: quoted, cut at 100 characters. */
static void quote(char *out, size_t len, const char *s)
{
    snprintf(out, len, "\"%.100s\"%s", s, strlen(s) > 100 ? "..." : "");
}

static void note_difference(comparison *c, const char *prefix, const field *f, int k, const char *a,
                            const char *b)
{
    if (c->count < c->max) {
        sm_lcm_difference *d = &c->diffs[c->count];
        char index[16] = "";
        if (f->n > 1)
            snprintf(index, sizeof index, "[%d]", k);
        snprintf(d->field, sizeof d->field, "%s%s%s", prefix, f->name, index);
        snprintf(d->a, sizeof d->a, "%s", a);
        snprintf(d->b, sizeof d->b, "%s", b);
    }
    c->count++;
}

static void compare_fields(comparison *c, const char *prefix, const unsigned char *a, const unsigned char *b,
                           const field *fields, size_t n);

/* Elements as far as both have them: their counts were compared before. */
static void compare_elements(comparison *c, const field *f, const unsigned char *a, const unsigned char *b)
{
    int32_t na, nb;
    memcpy(&na, a + f->count, sizeof na);
    memcpy(&nb, b + f->count, sizeof nb);
    const unsigned char *ea, *eb;
    memcpy(&ea, a + f->offset, sizeof ea);
    memcpy(&eb, b + f->offset, sizeof eb);
    int samples = f->kind == F_SAMPLES;
    size_t size = samples ? sizeof(selfmotion_trajectory_sample_t) : sizeof(selfmotion_a6_interval_t);
    for (int32_t i = 0; i < na && i < nb; i++) {
        char prefix[48];
        snprintf(prefix, sizeof prefix, "%s[%d].", f->name, (int)i);
        compare_fields(c, prefix, ea + size * (size_t)i, eb + size * (size_t)i,
                       samples ? sample_fields : interval_fields,
                       samples ? sizeof sample_fields / sizeof *sample_fields
                               : sizeof interval_fields / sizeof *interval_fields);
    }
}

static void compare_value(comparison *c, const char *prefix, const field *f, int k, const unsigned char *a,
                          const unsigned char *b)
{
    char ta[128], tb[128];
    if (f->kind == F_DOUBLE) {
        double x, y;
        memcpy(&x, a, sizeof x);
        memcpy(&y, b, sizeof y);
        if (same_double(x, y, c->tolerance))
            return;
        snprintf(ta, sizeof ta, "%.17g", x);
        snprintf(tb, sizeof tb, "%.17g", y);
    } else if (f->kind == F_STRING) {
        const char *x, *y;
        memcpy(&x, a, sizeof x);
        memcpy(&y, b, sizeof y);
        if (strcmp(x, y) == 0)
            return;
        quote(ta, sizeof ta, x);
        quote(tb, sizeof tb, y);
    } else {
        int64_t x = read_int(a, f->kind), y = read_int(b, f->kind);
        if (x == y)
            return;
        snprintf(ta, sizeof ta, "%lld", (long long)x);
        snprintf(tb, sizeof tb, "%lld", (long long)y);
    }
    note_difference(c, prefix, f, k, ta, tb);
}

static size_t value_size(field_kind kind)
{
    switch (kind) {
    case F_INT64: return sizeof(int64_t);
    case F_INT32: return sizeof(int32_t);
    case F_INT8: return sizeof(int8_t);
    case F_DOUBLE: return sizeof(double);
    default: return sizeof(char *);
    }
}

static void compare_fields(comparison *c, const char *prefix, const unsigned char *a, const unsigned char *b,
                           const field *fields, size_t n)
{
    for (size_t i = 0; i < n; i++) {
        const field *f = &fields[i];
        if (f->kind == F_SAMPLES || f->kind == F_INTERVALS) {
            compare_elements(c, f, a, b);
            continue;
        }
        size_t size = value_size(f->kind);
        for (int k = 0; k < f->n; k++)
            compare_value(c, prefix, f, k, a + f->offset + size * (size_t)k, b + f->offset + size * (size_t)k);
    }
}

long sm_lcm_reply_compare(const sm_lcm_reply *a, const sm_lcm_reply *b, double tolerance,
                          sm_lcm_difference *diffs, int max)
{
    comparison c = {tolerance, diffs, max, 0};
    compare_fields(&c, "", (const unsigned char *)&a->m, (const unsigned char *)&b->m, reply_fields,
                   sizeof reply_fields / sizeof *reply_fields);
    return c.count;
}
