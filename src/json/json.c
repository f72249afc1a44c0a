/* Request parsing and result writing over cJSON.  Strict: an unknown key or
 * a value of the wrong type is an error naming the key, so a typo is never
 * silently ignored. */
#include <errno.h>
#include <math.h>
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
    char sub[96];
    for (int i = 0; i < n; i++) {
        snprintf(sub, sizeof sub, "%s[%d]", path, i);
        if (!read_number(cJSON_GetArrayItem(item, i), sub, &out[i], e))
            return 0;
    }
    return 1;
}

static int read_point(const cJSON *item, const char *path, sm_vec2 *p, errbuf *e)
{
    double xy[2];
    if (!read_numbers(item, path, xy, 2, e))
        return 0;
    p->x = xy[0];
    p->y = xy[1];
    return 1;
}

static int read_points(const cJSON *item, const char *path, int max, sm_vec2 *pts, int *count,
                       errbuf *e)
{
    int n = cJSON_GetArraySize(item);
    if (!cJSON_IsArray(item))
        FAIL(e, "%s: must be an array of [x, y] points", path);
    if (n > max)
        FAIL(e, "%s: at most %d points, got %d", path, max, n);
    char sub[96];
    for (int i = 0; i < n; i++) {
        snprintf(sub, sizeof sub, "%s[%d]", path, i);
        if (!read_point(cJSON_GetArrayItem(item, i), sub, &pts[i], e))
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
        if (!r || !check_keys(item, path, circle_keys, e) || !read_point(c, sub, &o->center, e))
            return 0;
        snprintf(sub, sizeof sub, "%s.radius", path);
        return read_number(r, sub, &o->radius, e);
    }
    if (k && strcmp(k, "polygon") == 0) {
        o->kind = SM_OBSTACLE_POLYGON;
        const cJSON *v = need(item, "vertices", path, e);
        snprintf(sub, sizeof sub, "%s.vertices", path);
        return v && check_keys(item, path, polygon_keys, e) &&
               read_points(v, sub, SM_MAX_VERTICES, o->vertices, &o->num_vertices, e);
    }
    FAIL(e, "%s.kind: must be \"circle\" or \"polygon\"", path);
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

static int read_ga(const cJSON *obj, sm_ga_params *ga, errbuf *e)
{
    static const char *const keys[] = {"population", "generations", "selection_rate",
                                       "mutation_rate", "a6_min", "a6_max", "seed", NULL};
    const cJSON *it;
    long long v;
    if (!cJSON_IsObject(obj))
        FAIL(e, "ga: must be an object");
    if (!check_keys(obj, "ga", keys, e))
        return 0;
    if ((it = cJSON_GetObjectItemCaseSensitive(obj, "population"))) {
        if (!read_int(it, "ga.population", 0, 1 << 30, &v, e))
            return 0;
        ga->population = (int)v;
    }
    if ((it = cJSON_GetObjectItemCaseSensitive(obj, "generations"))) {
        if (!read_int(it, "ga.generations", 0, 1 << 30, &v, e))
            return 0;
        ga->generations = (int)v;
    }
    if ((it = cJSON_GetObjectItemCaseSensitive(obj, "seed"))) {
        /* Doubles hold integers exactly only up to 2^53. */
        if (!read_int(it, "ga.seed", 0, 9007199254740992LL, &v, e))
            return 0;
        ga->seed = (uint64_t)v;
    }
    struct {
        const char *key, *path;
        double *dst;
    } reals[] = {{"selection_rate", "ga.selection_rate", &ga->selection_rate},
                 {"mutation_rate", "ga.mutation_rate", &ga->mutation_rate},
                 {"a6_min", "ga.a6_min", &ga->a6_min},
                 {"a6_max", "ga.a6_max", &ga->a6_max}};
    for (size_t k = 0; k < sizeof reals / sizeof reals[0]; k++)
        if ((it = cJSON_GetObjectItemCaseSensitive(obj, reals[k].key)) &&
            !read_number(it, reals[k].path, reals[k].dst, e))
            return 0;
    return 1;
}

static int read_joint_limits(const cJSON *obj, sm_request *req, errbuf *e)
{
    static const char *const keys[] = {"min", "max", NULL};
    const cJSON *lo, *hi;
    if (!cJSON_IsObject(obj))
        FAIL(e, "joint_limits: must be an object {min, max}");
    if (!check_keys(obj, "joint_limits", keys, e) || !(lo = need(obj, "min", "joint_limits", e)) ||
        !(hi = need(obj, "max", "joint_limits", e)))
        return 0;
    req->has_joint_limits = 1;
    return read_numbers(lo, "joint_limits.min", req->joint_min, 3, e) &&
           read_numbers(hi, "joint_limits.max", req->joint_max, 3, e);
}

static int read_bool(const cJSON *item, const char *path, int *out, errbuf *e)
{
    if (!cJSON_IsBool(item))
        FAIL(e, "%s: must be true or false", path);
    *out = cJSON_IsTrue(item);
    return 1;
}

static int read_solver(const cJSON *item, sm_request *req, errbuf *e)
{
    if (sm_solver_from_name(cJSON_GetStringValue(item), &req->solver))
        return 1;
    FAIL(e, "solver: must be \"ga\", \"ga+nlopt\", \"exact\" or \"fixed\"");
}

/* "path": {"kind": "bezier", "control_points": [...]} or {"kind":
 * "spline", "points": [...]}; control_points alone is the Bézier's short
 * form. */
static int read_path(const cJSON *root, sm_request *req, errbuf *e)
{
    static const char *const bezier_keys[] = {"kind", "control_points", NULL};
    static const char *const spline_keys[] = {"kind", "points", NULL};
    const cJSON *path = cJSON_GetObjectItemCaseSensitive(root, "path"), *it;
    if (path && cJSON_GetObjectItemCaseSensitive(root, "control_points"))
        FAIL(e, "path: give path or control_points, not both");
    if (!path)
        return (it = need(root, "control_points", "", e)) &&
               read_points(it, "control_points", SM_MAX_CONTROL_POINTS, req->control_points,
                           &req->num_control_points, e);
    if (!cJSON_IsObject(path))
        FAIL(e, "path: must be an object with a kind, \"bezier\" or \"spline\"");
    const char *kind = cJSON_GetStringValue(need(path, "kind", "path", e));
    if (!kind)
        FAIL(e, "path.kind: must be \"bezier\" or \"spline\"");
    if (!strcmp(kind, "bezier")) {
        req->path_kind = SM_PATH_BEZIER;
        return check_keys(path, "path", bezier_keys, e) && (it = need(path, "control_points", "path", e)) &&
               read_points(it, "path.control_points", SM_MAX_CONTROL_POINTS, req->control_points,
                           &req->num_control_points, e);
    }
    if (!strcmp(kind, "spline")) {
        req->path_kind = SM_PATH_SPLINE;
        return check_keys(path, "path", spline_keys, e) && (it = need(path, "points", "path", e)) &&
               read_points(it, "path.points", SM_MAX_WAYPOINTS, req->waypoints, &req->num_waypoints, e);
    }
    FAIL(e, "path.kind: must be \"bezier\" or \"spline\"");
}

static int read_timing(const cJSON *item, sm_request *req, errbuf *e)
{
    if (sm_timing_from_name(cJSON_GetStringValue(item), &req->timing))
        return 1;
    FAIL(e, "timing: must be \"rest_to_rest\" or \"linear\"");
}

/* A duration in seconds, or "auto": the shortest the rate limits allow. */
static int read_duration(const cJSON *item, sm_request *req, errbuf *e)
{
    const char *text = cJSON_GetStringValue(item);
    if (text && !strcmp(text, "auto"))
        return req->auto_duration = 1;
    if (text)
        FAIL(e, "duration: must be a number of seconds or \"auto\"");
    return read_number(item, "duration", &req->duration, e);
}

/* a6 is what solver "fixed" evaluates: one without the other is a mistake. */
static int read_fixed_a6(const cJSON *root, sm_request *req, errbuf *e)
{
    const cJSON *it = cJSON_GetObjectItemCaseSensitive(root, "a6");
    if (it && req->solver != SM_SOLVER_FIXED)
        FAIL(e, "a6: only with solver \"fixed\" (the other solvers choose a6)");
    if (!it && req->solver == SM_SOLVER_FIXED)
        FAIL(e, "a6: required with solver \"fixed\"");
    return !it || read_number(it, "a6", &req->a6, e);
}

static int read_root(const cJSON *root, sm_json_request *out, errbuf *e)
{
    static const char *const keys[] = {"name", "links", "control_points", "path", "q_initial", "q_final",
                                       "num_samples", "duration", "link_radius", "clearance",
                                       "pose_tolerance", "obstacles", "joint_limits", "solver", "ga",
                                       "scan_resolution", "feasible_intervals", "swept_checks",
                                       "velocity_limits", "acceleration_limits", "repair", "a6", "timing",
                                       NULL};
    sm_request *req = &out->req;
    const cJSON *it;
    long long v;
    if (!cJSON_IsObject(root))
        FAIL(e, "request: must be a JSON object");
    if (!check_keys(root, "", keys, e))
        return 0;
    if ((it = cJSON_GetObjectItemCaseSensitive(root, "name"))) {
        if (!cJSON_IsString(it))
            FAIL(e, "name: must be a string");
        snprintf(out->name, sizeof out->name, "%s", it->valuestring);
    }
    if (!read_path(root, req, e))
        return 0;
    if (!(it = need(root, "q_initial", "", e)) || !read_numbers(it, "q_initial", req->q_initial, 3, e))
        return 0;
    if (!(it = need(root, "q_final", "", e)) || !read_numbers(it, "q_final", req->q_final, 3, e))
        return 0;
    if ((it = cJSON_GetObjectItemCaseSensitive(root, "links")) &&
        !read_numbers(it, "links", req->link_length, 3, e))
        return 0;
    if ((it = cJSON_GetObjectItemCaseSensitive(root, "num_samples"))) {
        if (!read_int(it, "num_samples", 0, 1 << 30, &v, e))
            return 0;
        req->num_samples = (int)v;
    }
    struct {
        const char *key;
        double *dst;
    } reals[] = {{"link_radius", &req->link_radius},
                 {"clearance", &req->clearance},
                 {"pose_tolerance", &req->pose_tolerance},
                 {"scan_resolution", &req->scan_resolution}};
    for (size_t k = 0; k < sizeof reals / sizeof reals[0]; k++)
        if ((it = cJSON_GetObjectItemCaseSensitive(root, reals[k].key)) &&
            !read_number(it, reals[k].key, reals[k].dst, e))
            return 0;
    if ((it = cJSON_GetObjectItemCaseSensitive(root, "duration")) && !read_duration(it, req, e))
        return 0;
    if ((it = cJSON_GetObjectItemCaseSensitive(root, "timing")) && !read_timing(it, req, e))
        return 0;
    if ((it = cJSON_GetObjectItemCaseSensitive(root, "obstacles")) && !read_obstacles(it, out, e))
        return 0;
    if ((it = cJSON_GetObjectItemCaseSensitive(root, "joint_limits")) &&
        !read_joint_limits(it, req, e))
        return 0;
    if ((it = cJSON_GetObjectItemCaseSensitive(root, "velocity_limits"))) {
        if (!read_numbers(it, "velocity_limits", req->velocity_max, 3, e))
            return 0;
        req->has_velocity_limits = 1;
    }
    if ((it = cJSON_GetObjectItemCaseSensitive(root, "acceleration_limits"))) {
        if (!read_numbers(it, "acceleration_limits", req->acceleration_max, 3, e))
            return 0;
        req->has_acceleration_limits = 1;
    }
    if ((it = cJSON_GetObjectItemCaseSensitive(root, "solver")) && !read_solver(it, req, e))
        return 0;
    if (!read_fixed_a6(root, req, e))
        return 0;
    if ((it = cJSON_GetObjectItemCaseSensitive(root, "feasible_intervals")) &&
        !read_bool(it, "feasible_intervals", &req->feasible_intervals, e))
        return 0;
    if ((it = cJSON_GetObjectItemCaseSensitive(root, "swept_checks")) &&
        !read_bool(it, "swept_checks", &req->swept_checks, e))
        return 0;
    if ((it = cJSON_GetObjectItemCaseSensitive(root, "repair")) &&
        !read_bool(it, "repair", &req->repair, e))
        return 0;
    if ((it = cJSON_GetObjectItemCaseSensitive(root, "ga")) && !read_ga(it, &req->ga, e))
        return 0;
    return 1;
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
    r->obstacles = NULL;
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

static cJSON *vector3(const double v[3])
{
    cJSON *a = cJSON_CreateArray();
    for (int j = 0; j < 3; j++)
        cJSON_AddItemToArray(a, number(v[j]));
    return a;
}

static cJSON *sample_json(const sm_sample *s)
{
    cJSON *o = cJSON_CreateObject();
    cJSON_AddItemToObject(o, "t", number(s->t));
    cJSON_AddItemToObject(o, "r", number(s->r));
    cJSON_AddItemToObject(o, "x", number(s->x));
    cJSON_AddItemToObject(o, "y", number(s->y));
    cJSON_AddItemToObject(o, "theta_g", number(s->theta_g));
    cJSON_AddItemToObject(o, "q", vector3(s->q));
    cJSON_AddItemToObject(o, "qd", vector3(s->qd));
    cJSON_AddItemToObject(o, "qdd", vector3(s->qdd));
    cJSON_AddItemToObject(o, "position_error", number(s->position_error));
    cJSON_AddItemToObject(o, "flags", number(s->flags));
    return o;
}

static void add_samples(cJSON *o, const char *key, const sm_sample *s, int n)
{
    cJSON *list = cJSON_AddArrayToObject(o, key);
    for (int i = 0; i < n; i++)
        cJSON_AddItemToArray(list, sample_json(&s[i]));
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
        cJSON_AddItemToObject(o, "theta_g_initial", number(res->theta_g_initial));
        cJSON_AddItemToObject(o, "theta_g_final", number(res->theta_g_final));
        cJSON_AddItemToObject(o, "q_initial", vector3(res->q_initial));
        cJSON_AddItemToObject(o, "q_final", vector3(res->q_final));
        cJSON_AddStringToObject(o, "goal", goal_name(res->goal));
        cJSON_AddStringToObject(o, "solver", sm_solver_name(res->solver));
        cJSON_AddItemToObject(o, "evaluations", number((double)res->evaluations));
        cJSON_AddItemToObject(o, "solve_seconds", number(res->solve_seconds));
        cJSON_AddItemToObject(o, "duration", number(res->duration));
        cJSON_AddStringToObject(o, "timing", sm_timing_name(res->timing));
        if (res->duration_joint >= 0)
            add_binding(o, res);
        if (res->interval_resolution > 0.0)
            add_intervals(o, res);
        cJSON_AddBoolToObject(o, "repaired", res->repaired);
        cJSON_AddStringToObject(o, "repair", sm_repair_name(res->repair));
        add_samples(o, "pre_samples", res->pre_samples, res->num_pre_samples);
        add_samples(o, "samples", res->samples, res->num_samples);
        add_samples(o, "post_samples", res->post_samples, res->num_post_samples);
    }
    char *text = compact ? cJSON_PrintUnformatted(o) : cJSON_Print(o);
    cJSON_Delete(o);
    return text;
}
