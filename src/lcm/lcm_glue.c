/* LCM glue: the front end's calls that hold for either family of types
 * (lcm_family.h), through the family's table: the answer to a request, a
 * refusal, another version's request; and the types both families share,
 * plan_progress_t and daemon_status_t.  Nothing else encodes or decodes
 * selfmotion's types but the families' files (lcm_planar.c, lcm_arm.c). */
#include <stdio.h>
#include <string.h>

#include "selfmotion_daemon_status_t.h"
#include "selfmotion_plan_progress_t.h"
#include <selfmotion/lcm.h>

#include "lcm_internal.h"
#include "wire.h"

/* The one place that names the families' tables. */
static const sm_lcm_family_ops *const families[] = {
    [SM_LCM_PLANAR] = &sm_lcm_planar_family,
    [SM_LCM_ARM] = &sm_lcm_arm_family,
};
enum { FAMILIES = sizeof families / sizeof *families };

const sm_lcm_family_ops *sm_lcm_family_of(sm_lcm_family family)
{
    return (int)family >= 0 && (int)family < FAMILIES ? families[family] : NULL;
}

const sm_lcm_family_ops *sm_lcm_reply_family(const void *buf, int size)
{
    wire w = {buf, size, 0};
    int64_t hash;
    if (!wire_int64(&w, &hash))
        return NULL;
    for (int f = 0; f < FAMILIES; f++)
        if (hash == families[f]->reply_fingerprint())
            return families[f];
    return NULL;
}

void sm_lcm_prepare(void)
{
    for (int f = 0; f < FAMILIES; f++)
        families[f]->prepare();
    (void)__selfmotion_plan_progress_t_get_hash();
    (void)__selfmotion_daemon_status_t_get_hash();
}

/* One of this version's types, of any family. */
static int own_fingerprint(int64_t hash)
{
    for (int f = 0; f < FAMILIES; f++)
        if (families[f]->own_fingerprint(hash))
            return 1;
    return hash == __selfmotion_plan_progress_t_get_hash() || hash == __selfmotion_daemon_status_t_get_hash();
}

/* ---- requests of another version ----
 * Here rather than behind each table: whether a fingerprint is one of this
 * version's is a question about every family's types, and a family's file
 * knows only its own (the files depend one way, the families on nothing of
 * each other's). */

int sm_lcm_other_version(const sm_lcm_family_ops *f, const void *buf, int size, sm_lcm_path *out)
{
    wire w = {buf, size, 0};
    int64_t hash;
    memset(out, 0, sizeof *out);
    out->family = f->family;
    if (!wire_int64(&w, &hash) || !wire_int64(&w, &out->utime) || !wire_int64(&w, &out->request_id))
        return 0;
    /* One of this version's other types is a client on the wrong channel,
     * not an older client: garbage. */
    if (own_fingerprint(hash)) {
        out->utime = out->request_id = 0;
        return 0;
    }
    const char *type = f->request_type;
    snprintf(out->error, sizeof out->error,
             "%s: fingerprint %016llx is another version of the type: this daemon reads "
             "selfmotion.%s of selfmotion %s (fingerprint %016llx); regenerate the types "
             "from its .lcm files",
             type, (unsigned long long)hash, type, SM_VERSION, (unsigned long long)f->request_fingerprint());
    return 1;
}

/* The public API's names for the two (tools and tests call them). */
int sm_lcm_path_other_version(const void *buf, int size, sm_lcm_path *out)
{
    return sm_lcm_other_version(families[SM_LCM_PLANAR], buf, size, out);
}

int sm_lcm_arm_path_other_version(const void *buf, int size, sm_lcm_path *out)
{
    return sm_lcm_other_version(families[SM_LCM_ARM], buf, size, out);
}

/* ---- answers ---- */

int sm_lcm_encode_refusal(const sm_lcm_path *path, int64_t obstacles_utime, int64_t utime, int status,
                          const char *message, sm_lcm_bytes *out)
{
    return sm_lcm_encode_bare(families[path->family]->encode_reply, path->request_id, obstacles_utime, utime,
                              status, message, out);
}

/* The request with its obstacles attached; 0 when the set is of the other
 * family (a caller's mistake). */
static int attach_obstacles(const sm_lcm_path *path, const sm_lcm_obstacles *obstacles, sm_request *req)
{
    *req = path->req;
    if (obstacles && obstacles->family != path->family)
        return 0;
    families[path->family]->attach_obstacles(obstacles, req);
    return 1;
}

int sm_lcm_answer(sm_planner *planner, const sm_lcm_path *path, const sm_lcm_obstacles *obstacles,
                  int64_t utime, double queue_seconds, sm_lcm_bytes *out, sm_progress *final)
{
    int64_t obstacles_utime = obstacles ? obstacles->utime : 0;
    char msg[SM_MESSAGE_LEN];
    sm_request req;
    if (path->error[0])
        return sm_lcm_encode_refusal(path, obstacles_utime, utime, SM_LCM_INVALID, path->error, out);
    if (obstacles && obstacles->error[0]) {
        snprintf(msg, sizeof msg, "%.300s (obstacle set utime %lld)", obstacles->error,
                 (long long)obstacles->utime);
        return sm_lcm_encode_refusal(path, obstacles_utime, utime, SM_LCM_INVALID, msg, out);
    }
    if (!attach_obstacles(path, obstacles, &req))
        return sm_lcm_encode_refusal(path, obstacles_utime, utime, SM_LCM_INTERNAL,
                                     "internal: an obstacle set of the other arm's types was attached", out);
    const sm_lcm_family_ops *f = families[path->family];
    sm_result res;
    sm_status st = sm_planner_solve(planner, &req, &res);
    if (st == SM_INVALID)
        sm_lcm_name_fields(res.message, sizeof res.message, f->field_names, f->num_field_names);
    if (final) {
        final->generation = final->generations = req.ga.generations;
        final->best_objective = res.objective;
        final->best_violations = res.violations;
        final->evaluations = res.evaluations;
    }
    int status = f->encode_reply(path->request_id, obstacles_utime, utime, sm_lcm_status_of(res.status), &res,
                                 queue_seconds, out);
    sm_result_free(&res);
    return status;
}

/* ---- progress and status ---- */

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

/* Read as every version of daemon_status_t begins (docs/daemon.md,
 * Versions): a routing decision, so only a well-formed start counts, and a
 * stray byte on the channel is no daemon. */
int sm_lcm_status_other_version(const void *buf, int size, char *version, size_t cap)
{
    wire w = {buf, size, 0};
    int64_t hash, utime;
    int32_t n;
    if (!wire_int64(&w, &hash) || own_fingerprint(hash) || !wire_int64(&w, &utime) || !wire_int32(&w, &n))
        return 0;
    if (n < 1 || n > 64 || size - w.pos < n || w.p[w.pos + n - 1] != '\0')
        return 0;
    for (int k = 0; k < n - 1; k++)
        if (w.p[w.pos + k] < 0x20 || w.p[w.pos + k] > 0x7e)
            return 0;
    if (cap)
        snprintf(version, cap, "%s", (const char *)w.p + w.pos);
    return 1;
}
