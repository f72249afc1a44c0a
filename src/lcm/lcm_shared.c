/* What the two families' glue (lcm_planar.c for the planar arm's types,
 * lcm_arm.c for the seven-joint arms') share and neither owns: the channel
 * names, the encoded bytes, the obstacle set's reference count, the request
 * fields both request types hold, replies' status and intervals, and the
 * renaming of the core's field names to a type's.  It names neither
 * family's types; the shared conversions read path_request_t's constants,
 * which lcm_arm.c asserts are arm_path_request_t's too. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "selfmotion_a6_interval_t.h"
#include "selfmotion_path_request_t.h"
#include <selfmotion/lcm.h>

#include "lcm_internal.h"
#include "reply_fields.h"
#include "wire.h"

void sm_lcm_channels_init(sm_lcm_channels *ch, const char *prefix)
{
    static const char *const names[2][4] = {
        {SM_LCM_CHANNEL_PATH, SM_LCM_CHANNEL_OBSTACLES, SM_LCM_CHANNEL_TRAJECTORY, SM_LCM_CHANNEL_PROGRESS},
        {SM_LCM_CHANNEL_ARM_PATH, SM_LCM_CHANNEL_ARM_OBSTACLES, SM_LCM_CHANNEL_ARM_TRAJECTORY,
         SM_LCM_CHANNEL_ARM_PROGRESS}};
    for (int f = SM_LCM_PLANAR; f <= SM_LCM_ARM; f++) {
        snprintf(ch->path[f], sizeof ch->path[f], "%s%s", prefix, names[f][0]);
        snprintf(ch->obstacles[f], sizeof ch->obstacles[f], "%s%s", prefix, names[f][1]);
        snprintf(ch->trajectory[f], sizeof ch->trajectory[f], "%s%s", prefix, names[f][2]);
        snprintf(ch->progress[f], sizeof ch->progress[f], "%s%s", prefix, names[f][3]);
    }
}

int sm_lcm_channel_family(const char (*names)[256], const char *channel)
{
    for (int f = SM_LCM_PLANAR; f <= SM_LCM_ARM; f++)
        if (strcmp(names[f], channel) == 0)
            return f;
    return -1;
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

/* ---- obstacle sets ---- */

/* A set with one reference and no items; NULL when out of memory. */
static sm_lcm_obstacles *obstacles_new(sm_lcm_family family, int64_t utime)
{
    sm_lcm_obstacles *set = calloc(1, sizeof *set);
    if (set) {
        atomic_init(&set->refs, 1);
        set->family = family;
        set->utime = utime;
    }
    return set;
}

/* An obstacle set as it arrived: at most SM_MAX_OBSTACLES, each converted,
 * then the whole set validated; the first error is kept as the set's. */
sm_lcm_obstacles *sm_lcm_obstacles_convert(const sm_lcm_obstacle_items *kind, int64_t utime, int n,
                                           const void *items)
{
    sm_lcm_obstacles *set = obstacles_new(kind->family, utime);
    if (!set)
        return NULL;
    if (n > SM_MAX_OBSTACLES) {
        snprintf(set->error, sizeof set->error, "obstacles: at most %d, got %d", SM_MAX_OBSTACLES, n);
        return set;
    }
    if (n > 0 && !(set->held = calloc((size_t)n, kind->item_size))) {
        free(set);
        return NULL;
    }
    for (int i = 0; i < n && !set->error[0]; i++)
        kind->convert(items, i, set);
    if (!set->error[0]) {
        set->count = n;
        kind->validate(set);
    }
    return set;
}

sm_lcm_family sm_lcm_obstacles_family(const sm_lcm_obstacles *set) { return set->family; }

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
        free(set->held);
        free(set);
    }
}

/* ---- the fields both request types hold ---- */

static void convert_ga(const sm_lcm_shared_fields *m, sm_ga_params *ga, char *err, size_t len)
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

void sm_lcm_convert_solver(const sm_lcm_shared_fields *m, sm_request *req, char *err, size_t len)
{
    if (err[0])
        ;
    else if (m->solver != SELFMOTION_PATH_REQUEST_T_SOLVER_GA && m->solver != SELFMOTION_PATH_REQUEST_T_SOLVER_GA_NLOPT &&
             m->solver != SELFMOTION_PATH_REQUEST_T_SOLVER_EXACT && m->solver != SELFMOTION_PATH_REQUEST_T_SOLVER_FIXED)
        snprintf(err, len, "solver: unknown value %d", m->solver);
    else if (m->solver != SELFMOTION_PATH_REQUEST_T_SOLVER_FIXED && m->a6 != 0.0)
        snprintf(err, len, "a6: only with SOLVER_FIXED (the other solvers choose a6), got %g", m->a6);
    req->solver = (sm_solver)m->solver; /* the enum values are the message's */
    req->a6 = m->a6;
    req->repair = m->repair != 0;
    req->deadline_ms = m->deadline_ms;
}

/* The error goes to err only if it holds none yet. */
void sm_lcm_convert_run(const sm_lcm_shared_fields *m, sm_request *req, char *err, size_t len)
{
    req->pose_tolerance = or_default(m->pose_tolerance, req->pose_tolerance);
    req->num_samples = m->num_samples ? m->num_samples : req->num_samples;
    req->duration = or_default(m->duration, req->duration);
    req->auto_duration = m->duration_auto || (m->duration < 0.0 && isfinite(m->duration));
    req->timing = (sm_timing)m->timing;
    req->scan_resolution = or_default(m->scan_resolution, req->scan_resolution);
    req->feasible_intervals = m->feasible_intervals;
    req->swept_checks = m->swept_checks != SELFMOTION_PATH_REQUEST_T_SWEPT_OFF;
    if (!err[0] && m->timing != SELFMOTION_PATH_REQUEST_T_TIMING_REST_TO_REST &&
        m->timing != SELFMOTION_PATH_REQUEST_T_TIMING_LINEAR)
        snprintf(err, len, "timing: unknown value %d", m->timing);
    if (!err[0] && (m->swept_checks < SELFMOTION_PATH_REQUEST_T_SWEPT_DEFAULT ||
                    m->swept_checks > SELFMOTION_PATH_REQUEST_T_SWEPT_OFF))
        snprintf(err, len, "swept_checks: unknown value %d", m->swept_checks);
    if (!err[0])
        convert_ga(m, &req->ga, err, len);
}

/* ---- replies ---- */

int sm_lcm_status_of(sm_status st)
{
    switch (st) {
    case SM_OK: return SM_LCM_OK;
    case SM_INFEASIBLE: return SM_LCM_INFEASIBLE;
    case SM_TIMEOUT: return SM_LCM_TIMEOUT;
    case SM_INVALID: return SM_LCM_INVALID;
    default: return SM_LCM_INTERNAL;
    }
}

int sm_lcm_encode_bare(sm_lcm_encode_reply_fn encode, int64_t request_id, int64_t obstacles_utime, int64_t utime,
                       int status, const char *message, sm_lcm_bytes *out)
{
    sm_result res;
    memset(&res, 0, sizeof res);
    snprintf(res.message, sizeof res.message, "%s", message);
    return encode(request_id, obstacles_utime, utime, status, &res, 0.0, out);
}

/* Both reply types' feasible_intervals. */
static const sm_lcm_field interval_fields[] = {
    SM_LCM_FIELD(selfmotion_a6_interval_t, lo, DOUBLE, 1),
    SM_LCM_FIELD(selfmotion_a6_interval_t, hi, DOUBLE, 1),
};
const sm_lcm_fields sm_lcm_interval_fields = SM_LCM_FIELDS(selfmotion_a6_interval_t, interval_fields);

/* ---- field names ---- */

static int name_char(char c) { return c == '_' || c == '.' || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9'); }

/* The LCM name of the JSON name that starts at c (its length in *skip), or
 * NULL: none starts there, or c is inside a longer name. */
static const char *lcm_name_at(const char *msg, const char *c, const sm_lcm_field_name *names, size_t n,
                               size_t *skip)
{
    if (c > msg && name_char(c[-1]))
        return NULL;
    for (size_t k = 0; k < n; k++) {
        const char *json = names[k].json;
        *skip = strlen(json);
        if (strncmp(c, json, *skip) != 0)
            continue;
        /* a name ending in '[' or '.' goes on; any other must end here */
        if (json[*skip - 1] == '[' || json[*skip - 1] == '.' || !name_char(c[*skip]))
            return names[k].lcm;
    }
    return NULL;
}

void sm_lcm_name_fields(char *msg, size_t len, const sm_lcm_field_name *names, size_t n)
{
    char out[SM_MESSAGE_LEN];
    size_t o = 0, skip;
    for (const char *c = msg; *c && o + 1 < sizeof out;) {
        const char *lcm = lcm_name_at(msg, c, names, n, &skip);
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
