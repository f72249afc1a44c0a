/* Request parsing and result writing over cJSON.  Strict: an unknown key or
 * a value of the wrong type is an error naming the key, so a typo is never
 * silently ignored. */
#include <errno.h>
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cjson/cJSON.h>

#include <selfmotion/json.h>

typedef struct {
    char *msg;
    size_t len;
} errbuf;

#define FAIL(e, ...) return snprintf((e)->msg, (e)->len, __VA_ARGS__), 0

static int read_number(const cJSON *item, const char *path, double *out, errbuf *e)
{
    if (!cJSON_IsNumber(item))
        FAIL(e, "%s: must be a number", path);
    *out = item->valuedouble;
    return 1;
}

static int read_int(const cJSON *item, const char *path, long long lo, long long hi,
                    long long *out, errbuf *e)
{
    double v;
    if (!read_number(item, path, &v, e))
        return 0;
    if (v != floor(v) || v < (double)lo || v > (double)hi)
        FAIL(e, "%s: must be a whole number from %lld to %lld, got %g", path, lo, hi, v);
    *out = (long long)v;
    return 1;
}

static int read_numbers(const cJSON *item, const char *path, double *out, int n, errbuf *e)
{
    if (!cJSON_IsArray(item) || cJSON_GetArraySize(item) != n)
        FAIL(e, "%s: must be an array of %d numbers", path, n);
    char sub[112]; /* the caller's path, up to 95 characters, and an index */
    for (int i = 0; i < n; i++) {
        snprintf(sub, sizeof sub, "%s[%d]", path, i);
        if (!read_number(cJSON_GetArrayItem(item, i), sub, &out[i], e))
            return 0;
    }
    return 1;
}

/* A point: [x, y] into *p2, or (p2 NULL) [x, y, z] into *p3. */
static int read_point(const cJSON *item, const char *path, sm_vec2 *p2, sm_vec3 *p3, errbuf *e)
{
    double v[3];
    if (!read_numbers(item, path, v, p2 ? 2 : 3, e))
        return 0;
    if (p2)
        *p2 = (sm_vec2){v[0], v[1]};
    else
        *p3 = (sm_vec3){v[0], v[1], v[2]};
    return 1;
}

/* At most max points: [x, y] ones into pts2, or (pts2 NULL) [x, y, z] ones
 * into pts3. */
static int read_points(const cJSON *item, const char *path, int max, sm_vec2 *pts2, sm_vec3 *pts3, int *count,
                       errbuf *e)
{
    int n = cJSON_GetArraySize(item);
    if (!cJSON_IsArray(item))
        FAIL(e, "%s: must be an array of %s points", path, pts2 ? "[x, y]" : "[x, y, z]");
    if (n > max)
        FAIL(e, "%s: at most %d points, got %d", path, max, n);
    char sub[96];
    for (int i = 0; i < n; i++) {
        snprintf(sub, sizeof sub, "%s[%d]", path, i);
        if (!read_point(cJSON_GetArrayItem(item, i), sub, pts2 ? &pts2[i] : NULL, pts2 ? NULL : &pts3[i], e))
            return 0;
    }
    *count = n;
    return 1;
}

/* Every key of obj must be one of keys[], once: cJSON would read the first
 * of two and ignore the other. */
static int check_keys(const cJSON *obj, const char *path, const char *const *keys, errbuf *e)
{
    for (const cJSON *it = obj->child; it; it = it->next) {
        int known = 0;
        for (int k = 0; keys[k] && !known; k++)
            known = strcmp(it->string, keys[k]) == 0;
        if (!known)
            FAIL(e, "%s%s%s: unknown key", path, *path ? "." : "", it->string);
        for (const cJSON *later = it->next; later; later = later->next)
            if (strcmp(it->string, later->string) == 0)
                FAIL(e, "%s%s%s: given twice", path, *path ? "." : "", it->string);
    }
    return 1;
}

static const cJSON *need(const cJSON *obj, const char *key, const char *path, errbuf *e)
{
    const cJSON *item = cJSON_GetObjectItemCaseSensitive(obj, key);
    if (!item)
        snprintf(e->msg, e->len, "%s%s%s: missing", path, *path ? "." : "", key);
    return item;
}

static int read_obstacle(const cJSON *item, int i, sm_obstacle *o, errbuf *e)
{
    static const char *const circle_keys[] = {"kind", "center", "radius", NULL};
    static const char *const polygon_keys[] = {"kind", "vertices", NULL};
    char path[64], sub[96];
    snprintf(path, sizeof path, "obstacles[%d]", i);
    if (!cJSON_IsObject(item))
        FAIL(e, "%s: must be an object", path);
    const cJSON *kind = need(item, "kind", path, e);
    if (!kind)
        return 0;
    const char *k = cJSON_GetStringValue(kind);
    memset(o, 0, sizeof *o);
    if (k && strcmp(k, "circle") == 0) {
        o->kind = SM_OBSTACLE_CIRCLE;
        const cJSON *c = need(item, "center", path, e), *r = c ? need(item, "radius", path, e) : NULL;
        snprintf(sub, sizeof sub, "%s.center", path);
        if (!r || !check_keys(item, path, circle_keys, e) || !read_point(c, sub, &o->center, NULL, e))
            return 0;
        snprintf(sub, sizeof sub, "%s.radius", path);
        return read_number(r, sub, &o->radius, e);
    }
    if (k && strcmp(k, "polygon") == 0) {
        o->kind = SM_OBSTACLE_POLYGON;
        const cJSON *v = need(item, "vertices", path, e);
        snprintf(sub, sizeof sub, "%s.vertices", path);
        return v && check_keys(item, path, polygon_keys, e) &&
               read_points(v, sub, SM_MAX_VERTICES, o->vertices, NULL, &o->num_vertices, e);
    }
    FAIL(e, "%s.kind: must be \"circle\" or \"polygon\"", path);
}

/* A 3-D obstacle's key, when the object has it: read_point into *p. */
static int point3_key(const cJSON *obj, const char *key, const char *path, int required, sm_vec3 *p, errbuf *e)
{
    char sub[96];
    const cJSON *item = cJSON_GetObjectItemCaseSensitive(obj, key);
    snprintf(sub, sizeof sub, "%s.%s", path, key);
    if (!item && required)
        FAIL(e, "%s: missing", sub);
    return !item || read_point(item, sub, NULL, p, e);
}

static int read_obstacle3(const cJSON *item, int i, sm_obstacle3 *o, errbuf *e)
{
    static const char *const sphere_keys[] = {"kind", "center", "radius", NULL};
    static const char *const box_keys[] = {"kind", "center", "half_extents", "rpy", NULL};
    static const char *const hull_keys[] = {"kind", "vertices", NULL};
    char path[64], sub[96];
    snprintf(path, sizeof path, "obstacles[%d]", i);
    if (!cJSON_IsObject(item))
        FAIL(e, "%s: must be an object", path);
    const cJSON *kind = need(item, "kind", path, e), *it;
    if (!kind)
        return 0;
    const char *k = cJSON_GetStringValue(kind);
    memset(o, 0, sizeof *o);
    if (k && strcmp(k, "sphere") == 0) {
        o->kind = SM_OBSTACLE3_SPHERE;
        snprintf(sub, sizeof sub, "%s.radius", path);
        return check_keys(item, path, sphere_keys, e) && point3_key(item, "center", path, 1, &o->center, e) &&
               (it = need(item, "radius", path, e)) && read_number(it, sub, &o->radius, e);
    }
    if (k && strcmp(k, "box") == 0) {
        o->kind = SM_OBSTACLE3_BOX;
        return check_keys(item, path, box_keys, e) && point3_key(item, "center", path, 1, &o->center, e) &&
               point3_key(item, "half_extents", path, 1, &o->half_extents, e) &&
               point3_key(item, "rpy", path, 0, &o->rpy, e);
    }
    if (k && strcmp(k, "hull") == 0) {
        o->kind = SM_OBSTACLE3_HULL;
        snprintf(sub, sizeof sub, "%s.vertices", path);
        return check_keys(item, path, hull_keys, e) && (it = need(item, "vertices", path, e)) &&
               read_points(it, sub, SM_MAX_VERTICES, NULL, o->vertices, &o->num_vertices, e);
    }
    FAIL(e, "%s.kind: must be \"sphere\", \"box\" or \"hull\" (a seven-joint arm's obstacles)", path);
}

static int read_obstacles3(const cJSON *arr, int n, sm_json_request *out, errbuf *e)
{
    out->obstacles3 = calloc((size_t)n, sizeof *out->obstacles3);
    if (!out->obstacles3)
        FAIL(e, "obstacles: out of memory");
    for (int i = 0; i < n; i++)
        if (!read_obstacle3(cJSON_GetArrayItem(arr, i), i, &out->obstacles3[i], e))
            return 0;
    out->req.srs.obstacles = out->obstacles3;
    out->req.srs.num_obstacles = n;
    return 1;
}

static int read_obstacles(const cJSON *arr, sm_json_request *out, errbuf *e)
{
    int n = cJSON_GetArraySize(arr);
    if (!cJSON_IsArray(arr))
        FAIL(e, "obstacles: must be an array");
    if (n > SM_MAX_OBSTACLES)
        FAIL(e, "obstacles: at most %d, got %d", SM_MAX_OBSTACLES, n);
    if (n == 0)
        return 1;
    if (out->req.robot != SM_ROBOT_PLANAR3R)
        return read_obstacles3(arr, n, out, e);
    out->obstacles = calloc((size_t)n, sizeof *out->obstacles);
    if (!out->obstacles)
        FAIL(e, "obstacles: out of memory");
    for (int i = 0; i < n; i++)
        if (!read_obstacle(cJSON_GetArrayItem(arr, i), i, &out->obstacles[i], e))
            return 0;
    out->req.obstacles = out->obstacles;
    out->req.num_obstacles = n;
    return 1;
}

/* A member of sm_request, for the readers of plain numbers and flags. */
#define AT(member) offsetof(sm_json_request, req.member)

/* What a key's reader is given besides its item (NULL when absent). */
typedef struct {
    const cJSON *obj; /* the object the key is read from */
    const char *path; /* the key as messages name it: "num_samples", "ga.seed" */
    sm_json_request *out;
    errbuf *e;
} reading;

/* One key of an object: its reader, and where its value goes.  A table of
 * these is the only list of an object's keys: check_keys takes the names
 * from it, and the reading walks it in order (so a key may rely on those
 * before it, as a6 on solver). */
typedef struct field {
    const char *key;
    int (*read)(const struct field *f, const cJSON *item, const reading *r);
    size_t at;     /* offset in sm_json_request, for the plain readers */
    long long max; /* whole numbers: the largest allowed */
} field;

static void *member(const reading *r, const field *f) { return (char *)r->out + f->at; }

static int plain_number(const field *f, const cJSON *item, const reading *r)
{
    return !item || read_number(item, r->path, member(r, f), r->e);
}

static int plain_int(const field *f, const cJSON *item, const reading *r)
{
    long long v;
    if (!item)
        return 1;
    if (!read_int(item, r->path, 0, f->max, &v, r->e))
        return 0;
    *(int *)member(r, f) = (int)v;
    return 1;
}

static int read_bool(const cJSON *item, const char *path, int *out, errbuf *e)
{
    if (!cJSON_IsBool(item))
        FAIL(e, "%s: must be true or false", path);
    *out = cJSON_IsTrue(item);
    return 1;
}

static int plain_bool(const field *f, const cJSON *item, const reading *r)
{
    return !item || read_bool(item, r->path, member(r, f), r->e);
}

/* Doubles hold integers exactly only up to 2^53. */
static int ga_seed(const field *f, const cJSON *item, const reading *r)
{
    long long v;
    (void)f;
    if (item && !read_int(item, r->path, 0, 9007199254740992LL, &v, r->e))
        return 0;
    if (item)
        r->out->req.ga.seed = (uint64_t)v;
    return 1;
}

/* Checks obj's keys against the table (NULL-key ended), then reads them;
 * path is obj's own ("" for the request). */
static int read_fields(const cJSON *obj, const char *path, const field *fields, sm_json_request *out, errbuf *e)
{
    const char *keys[64];
    int n = 0;
    for (const field *f = fields; f->key && n < 63; f++)
        keys[n++] = f->key;
    keys[n] = NULL;
    if (!check_keys(obj, path, keys, e))
        return 0;
    char sub[96];
    reading r = {obj, sub, out, e};
    for (const field *f = fields; f->key; f++) {
        snprintf(sub, sizeof sub, "%s%s%s", path, *path ? "." : "", f->key);
        if (f->read && !f->read(f, cJSON_GetObjectItemCaseSensitive(obj, f->key), &r))
            return 0;
    }
    return 1;
}

static const field ga_fields[] = {
    {"population", plain_int, AT(ga.population), 1 << 30},
    {"generations", plain_int, AT(ga.generations), 1 << 30},
    {"seed", ga_seed, 0, 0},
    {"selection_rate", plain_number, AT(ga.selection_rate), 0},
    {"mutation_rate", plain_number, AT(ga.mutation_rate), 0},
    {"a6_min", plain_number, AT(ga.a6_min), 0},
    {"a6_max", plain_number, AT(ga.a6_max), 0},
    {NULL, NULL, 0, 0}};

static int read_ga(const field *f, const cJSON *item, const reading *r)
{
    (void)f;
    if (!item)
        return 1;
    if (!cJSON_IsObject(item))
        FAIL(r->e, "ga: must be an object");
    return read_fields(item, "ga", ga_fields, r->out, r->e);
}

static int read_name(const field *f, const cJSON *item, const reading *r)
{
    (void)f;
    if (item && !cJSON_IsString(item))
        FAIL(r->e, "name: must be a string");
    if (item)
        snprintf(r->out->name, sizeof r->out->name, "%s", item->valuestring);
    return 1;
}

/* "path": {"kind": "bezier", "control_points": [...]} or {"kind":
 * "spline", "points": [...]}; control_points alone is the Bézier's short
 * form. */
static int read_path(const field *f, const cJSON *path, const reading *r)
{
    static const char *const bezier_keys[] = {"kind", "control_points", NULL};
    static const char *const spline_keys[] = {"kind", "points", NULL};
    sm_request *req = &r->out->req;
    errbuf *e = r->e;
    const cJSON *it;
    (void)f;
    if (path && cJSON_GetObjectItemCaseSensitive(r->obj, "control_points"))
        FAIL(e, "path: give path or control_points, not both");
    int seven = req->robot != SM_ROBOT_PLANAR3R;
    if (!path && seven)
        return (it = need(r->obj, "control_points", "", e)) &&
               read_points(it, "control_points", SM_MAX_CONTROL_POINTS, NULL, req->srs.points, &req->srs.num_points,
                           e);
    if (!path)
        return (it = need(r->obj, "control_points", "", e)) &&
               read_points(it, "control_points", SM_MAX_CONTROL_POINTS, req->control_points, NULL,
                           &req->num_control_points, e);
    if (!cJSON_IsObject(path))
        FAIL(e, "path: must be an object with a kind, \"bezier\" or \"spline\"");
    const char *kind = cJSON_GetStringValue(need(path, "kind", "path", e));
    if (!kind)
        FAIL(e, "path.kind: must be \"bezier\" or \"spline\"");
    if (!strcmp(kind, "bezier") && seven) {
        req->path_kind = SM_PATH_BEZIER;
        return check_keys(path, "path", bezier_keys, e) && (it = need(path, "control_points", "path", e)) &&
               read_points(it, "path.control_points", SM_MAX_CONTROL_POINTS, NULL, req->srs.points,
                           &req->srs.num_points, e);
    }
    if (!strcmp(kind, "spline") && seven) {
        req->path_kind = SM_PATH_SPLINE;
        return check_keys(path, "path", spline_keys, e) && (it = need(path, "points", "path", e)) &&
               read_points(it, "path.points", SM_MAX_WAYPOINTS, NULL, req->srs.points, &req->srs.num_points, e);
    }
    if (!strcmp(kind, "bezier")) {
        req->path_kind = SM_PATH_BEZIER;
        return check_keys(path, "path", bezier_keys, e) && (it = need(path, "control_points", "path", e)) &&
               read_points(it, "path.control_points", SM_MAX_CONTROL_POINTS, req->control_points, NULL,
                           &req->num_control_points, e);
    }
    if (!strcmp(kind, "spline")) {
        req->path_kind = SM_PATH_SPLINE;
        return check_keys(path, "path", spline_keys, e) && (it = need(path, "points", "path", e)) &&
               read_points(it, "path.points", SM_MAX_WAYPOINTS, req->waypoints, NULL, &req->num_waypoints, e);
    }
    FAIL(e, "path.kind: must be \"bezier\" or \"spline\"");
}

/* Where a per-joint key's values go: the planar member, or for a
 * seven-joint arm the same one of srs. */
static double *joint_values(const field *f, const reading *r)
{
    sm_request *req = &r->out->req;
    if (req->robot == SM_ROBOT_PLANAR3R)
        return member(r, f);
    sm_srs_request *s = &req->srs;
    return f->at == AT(q_initial)          ? s->q_initial
           : f->at == AT(q_final)          ? s->q_final
           : f->at == AT(velocity_max)     ? s->velocity_max
           : f->at == AT(acceleration_max) ? s->acceleration_max
           : f->at == AT(joint_min)        ? s->joint_min
                                           : s->joint_max;
}

/* One number per joint, when given. */
static int three_numbers(const field *f, const cJSON *item, const reading *r)
{
    return !item || read_numbers(item, r->path, joint_values(f, r), sm_robot_joints(r->out->req.robot), r->e);
}

/* Keys of one arm only. */
static int planar_only(const field *f, const cJSON *item, const reading *r)
{
    if (item && r->out->req.robot != SM_ROBOT_PLANAR3R)
        FAIL(r->e, "%s: only for robot \"planar3r\"; robot %s has its own (robot, link_radii)", r->path,
             sm_robot_name(r->out->req.robot));
    return f->max ? three_numbers(f, item, r) : plain_number(f, item, r);
}

static int read_link_radii(const field *f, const cJSON *item, const reading *r)
{
    (void)f;
    if (item && r->out->req.robot == SM_ROBOT_PLANAR3R)
        FAIL(r->e, "link_radii: only for a seven-joint robot; the planar arm has link_radius");
    return !item || read_numbers(item, "link_radii", r->out->req.srs.link_radius, 4, r->e);
}

static const field robot_fields[] = {
    {"d_bs", plain_number, AT(srs.d_bs), 0},
    {"d_se", plain_number, AT(srs.d_se), 0},
    {"d_ew", plain_number, AT(srs.d_ew), 0},
    {"d_wf", plain_number, AT(srs.d_wf), 0},
    {NULL, NULL, 0, 0}};

/* "robot": "planar3r", "iiwa14", "iiwa7", or an SRS arm's own lengths
 * {d_bs, d_se, d_ew, d_wf}; read first, since it decides the other keys. */
static int read_robot(const field *f, const cJSON *item, const reading *r)
{
    (void)f;
    const char *name = cJSON_GetStringValue(item);
    static const sm_robot named[] = {SM_ROBOT_PLANAR3R, SM_ROBOT_IIWA14, SM_ROBOT_IIWA7};
    if (!item)
        return 1;
    for (size_t k = 0; name && k < sizeof named / sizeof named[0]; k++)
        if (!strcmp(name, sm_robot_name(named[k]))) {
            sm_request_set_robot(&r->out->req, named[k]);
            return 1;
        }
    if (!cJSON_IsObject(item))
        FAIL(r->e, "robot: must be \"planar3r\", \"iiwa14\", \"iiwa7\" or an SRS arm's lengths {d_bs, d_se, d_ew, d_wf}");
    sm_request_set_robot(&r->out->req, SM_ROBOT_SRS);
    for (const field *k = robot_fields; k->key; k++)
        if (!need(item, k->key, "robot", r->e))
            return 0;
    return read_fields(item, "robot", robot_fields, r->out, r->e);
}

static int required_three(const field *f, const cJSON *item, const reading *r)
{
    if (!item)
        FAIL(r->e, "%s: missing", r->path);
    return three_numbers(f, item, r);
}

static int rate_limits(const field *f, const cJSON *item, const reading *r)
{
    if (!item)
        return 1;
    sm_request *req = &r->out->req;
    int *has = f->at == AT(velocity_max) ? &req->has_velocity_limits : &req->has_acceleration_limits;
    return (*has = three_numbers(f, item, r));
}

/* A duration in seconds, or "auto": the shortest the rate limits allow. */
static int read_duration(const field *f, const cJSON *item, const reading *r)
{
    const char *text = cJSON_GetStringValue(item);
    if (text && !strcmp(text, "auto"))
        return r->out->req.auto_duration = 1;
    if (text)
        FAIL(r->e, "duration: must be a number of seconds or \"auto\"");
    return plain_number(f, item, r);
}

static int read_timing(const field *f, const cJSON *item, const reading *r)
{
    (void)f;
    if (!item || sm_timing_from_name(cJSON_GetStringValue(item), &r->out->req.timing))
        return 1;
    FAIL(r->e, "timing: must be \"rest_to_rest\" or \"linear\"");
}

static int obstacles(const field *f, const cJSON *item, const reading *r)
{
    (void)f;
    return !item || read_obstacles(item, r->out, r->e);
}

static int read_joint_limits(const field *f, const cJSON *obj, const reading *r)
{
    static const char *const keys[] = {"min", "max", NULL};
    const cJSON *lo, *hi;
    sm_request *req = &r->out->req;
    errbuf *e = r->e;
    (void)f;
    if (!obj)
        return 1;
    if (!cJSON_IsObject(obj))
        FAIL(e, "joint_limits: must be an object {min, max}");
    if (!check_keys(obj, "joint_limits", keys, e) || !(lo = need(obj, "min", "joint_limits", e)) ||
        !(hi = need(obj, "max", "joint_limits", e)))
        return 0;
    req->has_joint_limits = 1;
    int n = sm_robot_joints(req->robot), seven = req->robot != SM_ROBOT_PLANAR3R;
    return read_numbers(lo, "joint_limits.min", seven ? req->srs.joint_min : req->joint_min, n, e) &&
           read_numbers(hi, "joint_limits.max", seven ? req->srs.joint_max : req->joint_max, n, e);
}

static int read_solver(const field *f, const cJSON *item, const reading *r)
{
    (void)f;
    if (!item || sm_solver_from_name(cJSON_GetStringValue(item), &r->out->req.solver))
        return 1;
    FAIL(r->e, "solver: must be \"ga\", \"ga+nlopt\", \"exact\" or \"fixed\"");
}

/* a6 is what solver "fixed" evaluates: one without the other is a mistake. */
static int read_fixed_a6(const field *f, const cJSON *item, const reading *r)
{
    if (item && r->out->req.solver != SM_SOLVER_FIXED)
        FAIL(r->e, "a6: only with solver \"fixed\" (the other solvers choose a6)");
    if (!item && r->out->req.solver == SM_SOLVER_FIXED)
        FAIL(r->e, "a6: required with solver \"fixed\"");
    return plain_number(f, item, r);
}

/* The request's keys, in the order they are read. */
static const field root_fields[] = {
    {"name", read_name, 0, 0},
    {"robot", read_robot, 0, 0},
    {"path", read_path, 0, 0},
    {"control_points", NULL, 0, 0}, /* read with path */
    {"q_initial", required_three, AT(q_initial), 0},
    {"q_final", required_three, AT(q_final), 0},
    {"links", planar_only, AT(link_length), 3},
    {"num_samples", plain_int, AT(num_samples), 1 << 30},
    {"link_radius", planar_only, AT(link_radius), 0},
    {"link_radii", read_link_radii, 0, 0},
    {"clearance", plain_number, AT(clearance), 0},
    {"pose_tolerance", plain_number, AT(pose_tolerance), 0},
    {"scan_resolution", plain_number, AT(scan_resolution), 0},
    {"duration", read_duration, AT(duration), 0},
    {"timing", read_timing, 0, 0},
    {"obstacles", obstacles, 0, 0},
    {"joint_limits", read_joint_limits, 0, 0},
    {"velocity_limits", rate_limits, AT(velocity_max), 0},
    {"acceleration_limits", rate_limits, AT(acceleration_max), 0},
    {"solver", read_solver, 0, 0},
    {"a6", read_fixed_a6, AT(a6), 0},
    {"feasible_intervals", plain_bool, AT(feasible_intervals), 0},
    {"swept_checks", plain_bool, AT(swept_checks), 0},
    {"repair", plain_bool, AT(repair), 0},
    {"deadline_ms", plain_int, AT(deadline_ms), SM_MAX_DEADLINE_MS},
    {"ga", read_ga, 0, 0},
    {NULL, NULL, 0, 0}};

static int read_root(const cJSON *root, sm_json_request *out, errbuf *e)
{
    if (!cJSON_IsObject(root))
        FAIL(e, "request: must be a JSON object");
    return read_fields(root, "", root_fields, out, e);
}

static void syntax_error(const char *text, errbuf *e)
{
    const char *at = cJSON_GetErrorPtr();
    int line = 1, col = 1;
    for (const char *c = text; at && c < at && *c; c++, col++)
        if (*c == '\n') {
            line++;
            col = 0;
        }
    snprintf(e->msg, e->len, "request: not valid JSON near line %d, column %d", line, col);
}

sm_status sm_json_read_request(const char *text, sm_json_request *out, char *msg, size_t len)
{
    errbuf e = {msg, len};
    memset(out, 0, sizeof *out);
    sm_request_init(&out->req);
    cJSON *root = cJSON_Parse(text);
    if (!root) {
        syntax_error(text, &e);
        return SM_INVALID;
    }
    int ok = read_root(root, out, &e);
    cJSON_Delete(root);
    if (!ok) {
        sm_json_request_free(out);
        return SM_INVALID;
    }
    return SM_OK;
}

void sm_json_request_free(sm_json_request *r)
{
    free(r->obstacles);
    free(r->obstacles3);
    r->obstacles = NULL;
    r->obstacles3 = NULL;
    r->req.srs.obstacles = NULL;
    r->req.srs.num_obstacles = 0;
    r->req.obstacles = NULL;
    r->req.num_obstacles = 0;
}

/* ---- reading a file ---- */

static char *read_stream(FILE *f, size_t *size)
{
    size_t cap = 1 << 16, used = 0;
    char *buf = malloc(cap);
    while (buf) {
        used += fread(buf + used, 1, cap - used - 1, f);
        if (used < cap - 1)
            break;
        char *bigger = realloc(buf, cap *= 2);
        if (!bigger)
            free(buf);
        buf = bigger;
    }
    if (buf && ferror(f)) {
        free(buf);
        return NULL;
    }
    if (buf) {
        buf[used] = '\0';
        *size = used;
    }
    return buf;
}

char *sm_json_read_file(const char *path, size_t *size, char *msg, size_t len)
{
    size_t n = 0;
    FILE *f = strcmp(path, "-") == 0 ? stdin : fopen(path, "rb");
    if (!f) {
        snprintf(msg, len, "%s: %s", path, strerror(errno));
        return NULL;
    }
    errno = 0;
    char *text = read_stream(f, &n);
    if (!text)
        snprintf(msg, len, "%s: %s", path, errno ? strerror(errno) : "cannot be read");
    if (f != stdin)
        fclose(f);
    if (size)
        *size = n;
    return text;
}

/* ---- writing ---- */

/* cJSON prints 15 digits whenever they come within an epsilon of the value,
 * which can lose the last bit; a result must round-trip exactly (the same
 * bits as over LCM), so numbers are printed here with the fewest digits
 * that read back to the same double. */
static cJSON *number(double v)
{
    char text[32];
    if (!isfinite(v))
        return cJSON_CreateNull();
    for (int digits = 15; digits <= 17; digits++) {
        snprintf(text, sizeof text, "%.*g", digits, v);
        if (strtod(text, NULL) == v)
            break;
    }
    return cJSON_CreateRaw(text);
}

static cJSON *vector(const double *v, int n)
{
    cJSON *a = cJSON_CreateArray();
    for (int j = 0; j < n; j++)
        cJSON_AddItemToArray(a, number(v[j]));
    return a;
}

/* A seven-joint arm's samples add z and the flange's orientation, and
 * name the redundancy psi; the planar arm's are as they always were. */
static cJSON *sample_json(const sm_sample *s, int joints)
{
    cJSON *o = cJSON_CreateObject();
    int seven = joints == 7;
    cJSON_AddItemToObject(o, "t", number(s->t));
    cJSON_AddItemToObject(o, "r", number(s->r));
    cJSON_AddItemToObject(o, "x", number(s->x));
    cJSON_AddItemToObject(o, "y", number(s->y));
    if (seven) {
        cJSON_AddItemToObject(o, "z", number(s->z));
        cJSON_AddItemToObject(o, "orientation", vector(s->orientation, 4));
    }
    cJSON_AddItemToObject(o, seven ? "psi" : "theta_g", number(s->theta_g));
    cJSON_AddItemToObject(o, "q", vector(s->q, joints));
    cJSON_AddItemToObject(o, "qd", vector(s->qd, joints));
    cJSON_AddItemToObject(o, "qdd", vector(s->qdd, joints));
    cJSON_AddItemToObject(o, "position_error", number(s->position_error));
    cJSON_AddItemToObject(o, "flags", number(s->flags));
    return o;
}

static void add_samples(cJSON *o, const char *key, const sm_sample *s, int n, int joints)
{
    cJSON *list = cJSON_AddArrayToObject(o, key);
    for (int i = 0; i < n; i++)
        cJSON_AddItemToArray(list, sample_json(&s[i], joints));
}

static void add_intervals(cJSON *o, const sm_result *res)
{
    cJSON *list = cJSON_AddArrayToObject(o, "feasible_intervals");
    for (int i = 0; i < res->num_intervals; i++) {
        cJSON *pair = cJSON_CreateArray();
        cJSON_AddItemToArray(pair, number(res->intervals[i].lo));
        cJSON_AddItemToArray(pair, number(res->intervals[i].hi));
        cJSON_AddItemToArray(list, pair);
    }
    cJSON_AddItemToObject(o, "interval_resolution", number(res->interval_resolution));
    cJSON_AddBoolToObject(o, "intervals_truncated", res->intervals_truncated);
}

/* Which limit sets the shortest duration. */
static void add_binding(cJSON *o, const sm_result *res)
{
    cJSON *b = cJSON_AddObjectToObject(o, "duration_binding");
    cJSON_AddItemToObject(b, "joint", number(res->duration_joint));
    cJSON_AddStringToObject(b, "limit", res->duration_limit == SM_FLAG_ACCEL_LIMIT ? "acceleration" : "velocity");
}

static const char *goal_name(sm_goal_match g)
{
    return g == SM_GOAL_REACHED ? "reached" : g == SM_GOAL_WRAPPED ? "wrapped" : "other_branch";
}

char *sm_json_write_result(const sm_result *res, const char *name, int compact)
{
    cJSON *o = cJSON_CreateObject();
    char names[128];
    /* results not from the core's planner (a reply decoded) may leave it 0 */
    int joints = res->num_joints == 7 ? 7 : 3, seven = joints == 7;
    if (!o)
        return NULL;
    if (name && *name)
        cJSON_AddStringToObject(o, "name", name);
    cJSON_AddStringToObject(o, "status", sm_status_name(res->status));
    cJSON_AddStringToObject(o, "message", res->message);
    if (res->num_samples > 0) {
        sm_flag_names(res->flags, names, sizeof names);
        cJSON_AddItemToObject(o, "flags", number(res->flags));
        cJSON_AddStringToObject(o, "flag_names", names);
        sm_check_names(res->checks, names, sizeof names);
        cJSON_AddItemToObject(o, "checks", number(res->checks));
        cJSON_AddStringToObject(o, "check_names", names);
        cJSON_AddItemToObject(o, "violations", number(res->violations));
        cJSON_AddItemToObject(o, "a6", number(res->a6));
        cJSON_AddItemToObject(o, "objective", number(res->objective));
        if (seven)
            cJSON_AddStringToObject(o, "robot", sm_robot_name(res->robot));
        cJSON_AddItemToObject(o, seven ? "psi_initial" : "theta_g_initial", number(res->theta_g_initial));
        cJSON_AddItemToObject(o, seven ? "psi_final" : "theta_g_final", number(res->theta_g_final));
        cJSON_AddItemToObject(o, "q_initial", vector(res->q_initial, joints));
        cJSON_AddItemToObject(o, "q_final", vector(res->q_final, joints));
        cJSON_AddStringToObject(o, "goal", goal_name(res->goal));
        cJSON_AddStringToObject(o, "solver", sm_solver_name(res->solver));
        cJSON_AddItemToObject(o, "evaluations", number((double)res->evaluations));
        cJSON_AddBoolToObject(o, "deadline_reached", res->deadline_reached);
        cJSON_AddItemToObject(o, "solve_seconds", number(res->solve_seconds));
        cJSON_AddItemToObject(o, "duration", number(res->duration));
        cJSON_AddStringToObject(o, "timing", sm_timing_name(res->timing));
        if (res->duration_joint >= 0)
            add_binding(o, res);
        if (res->interval_resolution > 0.0)
            add_intervals(o, res);
        cJSON_AddBoolToObject(o, "repaired", res->repaired);
        cJSON_AddStringToObject(o, "repair", sm_repair_name(res->repair));
        add_samples(o, "pre_samples", res->pre_samples, res->num_pre_samples, joints);
        add_samples(o, "samples", res->samples, res->num_samples, joints);
        add_samples(o, "post_samples", res->post_samples, res->num_post_samples, joints);
    }
    char *text = compact ? cJSON_PrintUnformatted(o) : cJSON_Print(o);
    cJSON_Delete(o);
    return text;
}
