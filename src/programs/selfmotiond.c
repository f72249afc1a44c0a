/* selfmotiond: plans path requests received over LCM and publishes joint
 * trajectories.
 *
 * One LCM thread runs lcm_get_fileno + poll with a timeout (so heartbeats
 * keep going); its handlers decode, leave to the fleet's other members the
 * requests they win, look the rest up in the reply cache and enqueue them.
 * Worker threads plan, each with its own sm_planner, and hand the encoded
 * replies back through an outbox and a wake-up pipe: every LCM call stays
 * on the LCM thread.
 *
 * A stop (SIGINT, SIGTERM) is bounded: the queue is answered
 * STATUS_UNAVAILABLE at once, the plans running get --drain-seconds to
 * finish, and those still running then are stopped and answered
 * STATUS_UNAVAILABLE too, so every request taken has its reply before the
 * supervisor's allowance runs out. */
#include <errno.h>
#include <fcntl.h>
#include <poll.h>
#include <pthread.h>
#include <signal.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include <lcm/lcm.h>

#include <selfmotion/lcm.h>
#include "cache.h"
#include "fleet.h"
#include "lcm_family.h"
#include "netcheck.h"
#include "outbox.h"
#include "queue.h"

#define DEFAULT_URL "udpm://239.255.76.67:7667?ttl=0"
#define PROGRESS_PERIOD 0.05
/* A retry sooner than this after its reply went out crossed the reply on the
 * bus: that reply answers it too.  So a reply goes out again at most twice a
 * second, however fast a client retries. */
#define REPLY_AGAIN_AFTER 0.5
#define LCM_QUEUE_MESSAGES 8192
#define MAX_WORKERS 64
/* the two families' requests and obstacle sets */
#define SUBSCRIPTIONS 4

static const char usage[] =
    "usage: selfmotiond [options]\n"
    "  --lcm-url URL         LCM provider (default: $LCM_DEFAULT_URL, else " DEFAULT_URL ")\n"
    "  --channel-prefix P    prefix for every channel name, of A-Z a-z 0-9 _ / - (default: none)\n"
    "  --workers N           planning threads, 1 to 64 (default 1)\n"
    "  --queue N             requests waiting to be planned, 1 to 100000 (default 64);\n"
    "                        beyond it a request is answered STATUS_BUSY at once\n"
    "  --cache N             replies kept for retried request_ids (default 256),\n"
    "  --cache-mb M          and at most M MB of them (default 64)\n"
    "  --max-plan-seconds S  cap on any one plan, from when it leaves the queue; a\n"
    "                        request's deadline_ms applies if sooner (default 10, 0: none)\n"
    "  --drain-seconds S     on a stop, how long running plans may finish (default 5)\n"
    "  --instance NAME       this daemon's name in the fleet, unique on the bus\n"
    "                        (default host:pid)\n"
    "  --log-level L         error, warn, info or debug (default info)\n"
    "  --version, --help\n"
    "Channels: SELFMOTION_PATH and SELFMOTION_OBSTACLES in, SELFMOTION_TRAJECTORY\n"
    "and SELFMOTION_PROGRESS out (the planar arm); SELFMOTION_ARM_PATH and\n"
    "SELFMOTION_ARM_OBSTACLES in, SELFMOTION_ARM_TRAJECTORY and\n"
    "SELFMOTION_ARM_PROGRESS out (the seven-joint arms); SELFMOTION_STATUS (once\n"
    "a second) out for both.  Daemons on one\n"
    "bus share the requests: each plans those its instance wins among the\n"
    "heartbeats heard on SELFMOTION_STATUS in the last 2.5 s.\n"
    "SIGINT or SIGTERM: stop taking requests, answer those queued\n"
    "STATUS_UNAVAILABLE, give running plans --drain-seconds, stop the rest (also\n"
    "STATUS_UNAVAILABLE), exit 0.  A second signal exits at once with code 1.\n"
    "Exit codes: 0 stopped by a signal, 1 second signal, 2 bad command line or\n"
    "LCM could not be opened (the log says why and the fix), 3 the system failed.\n";

/* ---- logging ---- */

enum { LOG_ERROR, LOG_WARN, LOG_INFO, LOG_DEBUG };
static int log_level = LOG_INFO;

static void logf_(int level, const char *fmt, ...)
{
    static const char *names[] = {"error", "warn", "info", "debug"};
    if (level > log_level)
        return;
    char text[2048];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(text, sizeof text, fmt, ap);
    va_end(ap);
    struct timespec ts;
    clock_gettime(CLOCK_REALTIME, &ts);
    struct tm tm;
    gmtime_r(&ts.tv_sec, &tm);
    fprintf(stderr, "%04d-%02d-%02dT%02d:%02d:%02d.%03ldZ selfmotiond %s: %s\n", tm.tm_year + 1900,
            tm.tm_mon + 1, tm.tm_mday, tm.tm_hour, tm.tm_min, tm.tm_sec, ts.tv_nsec / 1000000,
            names[level], text);
}

static int64_t utime_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_REALTIME, &ts);
    return (int64_t)ts.tv_sec * 1000000 + ts.tv_nsec / 1000;
}

/* ---- state ---- */

typedef struct {
    const char *url, *prefix;
    int workers, queue_capacity, cache_capacity, cache_mb;
    double max_plan_seconds, drain_seconds;
    char instance[SM_FLEET_NAME];
} options;

typedef struct {
    options opt;
    lcm_t *lcm;
    sm_lcm_channels ch; /* each family's */
    char ch_status[256];
    int wake[2]; /* workers and signals write a byte here */
    sm_planner *planners[MAX_WORKERS]; /* one per worker; sm_planner_stop from here */
    sm_fleet fleet;                    /* the LCM thread's alone */

    pthread_mutex_t lock; /* everything below */
    pthread_cond_t work;
    sm_job_queue queue;
    int in_flight, shutting_down, next_worker;
    int heartbeat_now; /* a newcomer to the fleet was heard (the LCM thread's) */
    double other_version_heard; /* a heartbeat of another version's daemon (the LCM thread's) */
    sm_reply_cache cache;
    sm_outbox outbox;
    sm_lcm_obstacles *obstacles[2];  /* each family's newest set; NULL before any */
    unsigned long obstacle_set[2];   /* how many sets of each have arrived */
    sm_lcm_counters counters;
    double plan_ms_total;
    int64_t plans;
} daemon_state;

static volatile sig_atomic_t stop_requested;
static int signal_wake_fd = -1;

static void on_signal(int sig)
{
    (void)sig;
    if (stop_requested)
        _exit(1);
    stop_requested = 1;
    if (signal_wake_fd >= 0 && write(signal_wake_fd, "s", 1) < 0) {
        /* Nothing to do: the poll timeout notices the flag. */
    }
}

static void wake_lcm_thread(daemon_state *d)
{
    if (write(d->wake[1], "w", 1) < 0 && errno != EAGAIN)
        logf_(LOG_WARN, "wake-up pipe: %s", strerror(errno));
}

static void log_lost(const char *channel)
{
    logf_(LOG_ERROR, "out of memory: a message on %s is lost", channel);
}

/* Both called with the lock held. */
static void queue_reply(daemon_state *d, const sm_lcm_path *path, sm_lcm_bytes bytes)
{
    const char *channel = d->ch.trajectory[path->family];
    if (!sm_outbox_push_reply(&d->outbox, channel, bytes, path->request_id))
        log_lost(channel);
}

static void queue_progress(daemon_state *d, const sm_lcm_path *path, sm_lcm_bytes bytes, int done)
{
    const char *channel = d->ch.progress[path->family];
    if (!sm_outbox_push_progress(&d->outbox, channel, bytes, path->request_id, done))
        log_lost(channel);
}

/* ---- workers ---- */

typedef struct {
    daemon_state *d;
    const sm_lcm_path *path; /* the job's: its request_id and family */
    double last_sent;
    sm_progress last;
    int reported;
} progress_ctx;

static void on_progress(void *ctx, const sm_progress *p)
{
    progress_ctx *pc = ctx;
    pc->last = *p;
    pc->reported = 1;
    double now = sm_seconds_now();
    if (now - pc->last_sent < PROGRESS_PERIOD)
        return;
    pc->last_sent = now;
    sm_lcm_bytes b;
    if (!sm_lcm_encode_progress(pc->path->request_id, utime_now(), p, 0, &b))
        return;
    pthread_mutex_lock(&pc->d->lock);
    queue_progress(pc->d, pc->path, b, 0);
    pthread_mutex_unlock(&pc->d->lock);
    wake_lcm_thread(pc->d);
}

/* How one plan ended, for the counters. */
typedef struct {
    int status, planned, deadline_reached;
    double ms;
} plan_end;

static int64_t job_obstacles_utime(const sm_job *jb)
{
    return jb->obstacles ? sm_lcm_obstacles_utime(jb->obstacles) : 0;
}

/* The reply to a request taken and not planned: the daemon is stopping. */
static int encode_unavailable(const sm_job *jb, const char *why, sm_lcm_bytes *out)
{
    char msg[256];
    snprintf(msg, sizeof msg, "unavailable: daemon stopping: %s; resend it to another daemon or after "
                              "the restart", why);
    return sm_lcm_encode_refusal(&jb->path, job_obstacles_utime(jb), utime_now(), SM_LCM_UNAVAILABLE, msg, out);
}

static void finish_job(daemon_state *d, sm_job *jb, sm_lcm_bytes reply, plan_end end, progress_ctx *pc)
{
    sm_lcm_bytes done = {NULL, 0};
    if (end.planned) /* close its progress */
        sm_lcm_encode_progress(jb->path.request_id, utime_now(), &pc->last, 1, &done);
    pthread_mutex_lock(&d->lock);
    if (done.data)
        queue_progress(d, &jb->path, done, 1);
    sm_cache_done(&d->cache, jb->entry, reply, sm_seconds_now());
    queue_reply(d, &jb->path, sm_lcm_bytes_copy(&reply));
    d->in_flight--;
    d->plans++;
    d->plan_ms_total += end.ms;
    if (end.ms > d->counters.max_plan_ms)
        d->counters.max_plan_ms = end.ms;
    d->counters.invalid_requests += end.status == SM_LCM_INVALID;
    d->counters.timeouts += end.status == SM_LCM_TIMEOUT;
    d->counters.unavailable_replies += end.status == SM_LCM_UNAVAILABLE;
    d->counters.deadlines_reached += end.deadline_reached;
    pthread_mutex_unlock(&d->lock);
    wake_lcm_thread(d);
}

/* Plans one job; a plan the stop cut short is not given as a plan. */
static sm_lcm_bytes plan_job(sm_planner *planner, const sm_job *jb, progress_ctx *pc, plan_end *end)
{
    double t0 = sm_seconds_now();
    sm_lcm_bytes reply;
    end->status = sm_lcm_answer(planner, &jb->path, jb->obstacles, utime_now(), t0 - jb->queued_at, &reply,
                                &pc->last);
    end->ms = 1e3 * (sm_seconds_now() - t0);
    end->planned = end->status == SM_LCM_OK || end->status == SM_LCM_INFEASIBLE || end->status == SM_LCM_TIMEOUT;
    /* The planner's word on its last solve: an invalid request had none. */
    end->deadline_reached = end->planned && sm_planner_deadline_reached(planner);
    if (end->planned && sm_planner_was_stopped(planner)) {
        sm_lcm_bytes_free(&reply);
        end->status = encode_unavailable(jb, "its plan was stopped at --drain-seconds", &reply);
        end->deadline_reached = 0;
    }
    if (!reply.data)
        end->status = sm_lcm_encode_refusal(&jb->path, 0, utime_now(), SM_LCM_INTERNAL, "out of memory", &reply);
    return reply;
}

static void *worker_main(void *arg)
{
    daemon_state *d = arg;
    pthread_mutex_lock(&d->lock);
    sm_planner *planner = d->planners[d->next_worker++];
    pthread_mutex_unlock(&d->lock);
    for (;;) {
        pthread_mutex_lock(&d->lock);
        while (d->queue.len == 0 && !d->shutting_down)
            pthread_cond_wait(&d->work, &d->lock);
        sm_job jb;
        if (!sm_queue_pop(&d->queue, &jb)) {
            pthread_mutex_unlock(&d->lock);
            break;
        }
        d->in_flight++;
        pthread_mutex_unlock(&d->lock);

        progress_ctx pc = {d, &jb.path, sm_seconds_now(), {0}, 0};
        sm_planner_set_progress(planner, on_progress, &pc);
        plan_end end;
        sm_lcm_bytes reply = plan_job(planner, &jb, &pc, &end);
        logf_(LOG_DEBUG, "request %lld (%s): status %d in %.2f ms", (long long)jb.path.request_id,
              jb.path.name, end.status, end.ms);
        sm_lcm_obstacles_release(jb.obstacles);
        finish_job(d, &jb, reply, end, &pc);
    }
    return NULL;
}

/* ---- LCM handlers (LCM thread) ---- */

/* 1 if the message went out.  No bytes: a copy that ran out of memory. */
static int publish(daemon_state *d, const char *channel, const sm_lcm_bytes *b)
{
    if (!b->data) {
        log_lost(channel);
        return 0;
    }
    if (lcm_publish(d->lcm, channel, b->data, (unsigned)b->size) != 0) {
        logf_(LOG_WARN, "publish on %s failed", channel);
        return 0;
    }
    return 1;
}

/* Publishes a reply from the LCM thread, frees it and counts it. */
static void publish_reply(daemon_state *d, const sm_lcm_path *path, sm_lcm_bytes *b, int busy)
{
    int sent = publish(d, d->ch.trajectory[path->family], b);
    sm_lcm_bytes_free(b);
    pthread_mutex_lock(&d->lock);
    d->counters.replies_sent += sent;
    d->counters.busy_replies += busy && sent;
    pthread_mutex_unlock(&d->lock);
}

/* type: the type's name (and what more the log says of it), which the
 * log gives its article. */
static void count_decode_error(daemon_state *d, const char *channel, unsigned size, const char *type)
{
    const char *article = strchr("aeiou", type[0]) ? "an" : "a";
    pthread_mutex_lock(&d->lock);
    d->counters.decode_errors++;
    pthread_mutex_unlock(&d->lock);
    logf_(LOG_WARN, "%s: %u bytes that are not %s %s", channel, size, article, type);
}

static void reply_busy(daemon_state *d, const sm_lcm_path *path, int64_t obstacles_utime)
{
    char msg[128];
    sm_lcm_bytes b;
    snprintf(msg, sizeof msg, "busy: %d requests already queued; retry later", d->opt.queue_capacity);
    sm_lcm_encode_refusal(path, obstacles_utime, utime_now(), SM_LCM_BUSY, msg, &b);
    publish_reply(d, path, &b, 1);
}

/* A client built from another version of the types: told so, by the
 * request's owner alone, as its request_id still reads; unless a daemon of
 * another version is on the bus (a rolling upgrade), which plans it. */
static void reply_other_version(daemon_state *d, const sm_lcm_path *path, const char *channel)
{
    double now = sm_seconds_now();
    if (!sm_fleet_owns(&d->fleet, path->request_id, now))
        return;
    pthread_mutex_lock(&d->lock);
    d->counters.other_version_requests++;
    pthread_mutex_unlock(&d->lock);
    if (d->other_version_heard > 0.0 && now - d->other_version_heard <= SM_FLEET_SILENCE) {
        logf_(LOG_DEBUG, "%s: request %lld of another version: left to the daemon of that version on the bus",
              channel, (long long)path->request_id);
        return;
    }
    logf_(LOG_WARN, "%s: request %lld: %s", channel, (long long)path->request_id, path->error);
    sm_lcm_bytes b;
    sm_lcm_encode_refusal(path, 0, utime_now(), SM_LCM_INVALID, path->error, &b);
    publish_reply(d, path, &b, 0);
}

/* 1 when another member of the fleet wins the request: it is theirs. */
static int for_another(daemon_state *d, const sm_lcm_path *path)
{
    if (sm_fleet_owns(&d->fleet, path->request_id, sm_seconds_now()))
        return 0;
    pthread_mutex_lock(&d->lock);
    d->counters.requests_received++;
    d->counters.requests_for_others++;
    pthread_mutex_unlock(&d->lock);
    return 1;
}

/* The family whose channel in names is channel.  There is one: LCM hands a
 * handler only the channels it was subscribed to, and those are the
 * families' (the prefix is literal). */
static const sm_lcm_family_ops *family_of(const char (*names)[256], const char *channel)
{
    return sm_lcm_family_of((sm_lcm_family)sm_lcm_channel_family(names, channel));
}

/* A request of either family, decoded; 0 when it is not one (handled). */
static int decode_request(daemon_state *d, const lcm_recv_buf_t *rbuf, const char *channel, sm_lcm_path *path)
{
    const sm_lcm_channels *ch = &d->ch;
    const sm_lcm_family_ops *f = family_of(ch->path, channel);
    int size = (int)rbuf->data_size;
    if (!f)
        return 0;
    if (f->decode_path(rbuf->data, size, path))
        return 1;
    if (sm_lcm_other_version(f, rbuf->data, size, path))
        reply_other_version(d, path, channel);
    else
        count_decode_error(d, channel, rbuf->data_size, f->request_type);
    return 0;
}

static void on_path(const lcm_recv_buf_t *rbuf, const char *channel, void *user)
{
    daemon_state *d = user;
    static sm_lcm_path path; /* large; the LCM thread is the only user */
    if (!decode_request(d, rbuf, channel, &path))
        return;
    sm_lcm_obstacles **newest = &d->obstacles[path.family];
    unsigned long set = d->obstacle_set[path.family];
    if (for_another(d, &path))
        return;
    sm_lcm_bytes cached = {NULL, 0};
    int busy = 0;
    int64_t obstacles_utime = 0;
    pthread_mutex_lock(&d->lock);
    d->counters.requests_received++;
    sm_cache_entry *e = sm_cache_find(&d->cache, path.request_id, path.digest, set);
    sm_job *jb = e ? NULL : sm_queue_push(&d->queue);
    if (e) {
        d->counters.duplicate_requests++;
        d->counters.joined_retries += sm_cache_retry(&d->cache, e, sm_seconds_now(), &cached) == SM_RETRY_JOINED;
    } else if (!jb) {
        busy = 1;
        obstacles_utime = *newest ? sm_lcm_obstacles_utime(*newest) : 0;
    } else {
        jb->path = path;
        jb->obstacles = sm_lcm_obstacles_retain(*newest);
        jb->entry = sm_cache_claim(&d->cache, path.request_id, path.digest, set);
        jb->queued_at = sm_seconds_now();
        pthread_cond_signal(&d->work);
    }
    pthread_mutex_unlock(&d->lock);
    if (e)
        logf_(LOG_DEBUG, "request %lld again: %s", (long long)path.request_id,
              cached.data ? "cached reply" : "joined to its reply");
    if (cached.data)
        publish_reply(d, &path, &cached, 0);
    if (busy)
        reply_busy(d, &path, obstacles_utime);
}

static void on_obstacles(const lcm_recv_buf_t *rbuf, const char *channel, void *user)
{
    daemon_state *d = user;
    const sm_lcm_channels *ch = &d->ch;
    const sm_lcm_family_ops *f = family_of(ch->obstacles, channel);
    if (!f)
        return;
    sm_lcm_obstacles *set = f->decode_obstacles(rbuf->data, (int)rbuf->data_size);
    if (!set) {
        count_decode_error(d, channel, rbuf->data_size, f->obstacles_type);
        return;
    }
    const char *err = sm_lcm_obstacles_error(set);
    if (err)
        logf_(LOG_WARN, "obstacle set utime %lld is not valid (requests against it will be "
                        "answered STATUS_INVALID): %s",
              (long long)sm_lcm_obstacles_utime(set), err);
    else
        logf_(LOG_DEBUG, "obstacle set utime %lld: %d obstacles", (long long)sm_lcm_obstacles_utime(set),
              sm_lcm_obstacles_count(set));
    pthread_mutex_lock(&d->lock);
    sm_lcm_obstacles *old = d->obstacles[f->family];
    d->obstacles[f->family] = set;
    d->obstacle_set[f->family]++;
    d->counters.obstacle_sets++;
    d->counters.invalid_obstacle_sets += err != NULL;
    pthread_mutex_unlock(&d->lock);
    sm_lcm_obstacles_release(old);
}

static void on_status(const lcm_recv_buf_t *rbuf, const char *channel, void *user)
{
    daemon_state *d = user;
    sm_lcm_sender from;
    char version[64];
    if (sm_lcm_status_other_version(rbuf->data, (int)rbuf->data_size, version, sizeof version)) {
        if (d->other_version_heard == 0.0 || sm_seconds_now() - d->other_version_heard > SM_FLEET_SILENCE)
            logf_(LOG_INFO, "%s: a daemon of selfmotion %s is on the bus: its version's requests are left to it",
                  channel, version);
        d->other_version_heard = sm_seconds_now();
        return;
    }
    if (!sm_lcm_status_sender(rbuf->data, (int)rbuf->data_size, &from)) {
        count_decode_error(d, channel, rbuf->data_size, "daemon_status_t of any version");
        return;
    }
    int heard = sm_fleet_heard(&d->fleet, from.instance, from.workers, from.stopping, sm_seconds_now());
    if (!heard)
        logf_(LOG_WARN, "fleet: more than %d daemons on the bus; %s is left out of this one's share",
              SM_FLEET_MAX, from.instance);
    if (heard == 2) {
        logf_(LOG_DEBUG, "fleet: %s joined", from.instance);
        d->heartbeat_now = 1;
    }
}

/* ---- the LCM thread's loop ---- */

/* Publishes what the workers handed over; called with the lock held, it
 * returns with it held, having let it go while publishing. */
static void publish_items_locked(daemon_state *d, sm_out_item *it)
{
    pthread_mutex_unlock(&d->lock);
    int replies = 0;
    while (it) {
        sm_out_item *next = it->next;
        int sent = publish(d, it->channel, &it->bytes);
        replies += sent && it->kind == SM_OUT_REPLY;
        sm_out_item_free(it);
        it = next;
    }
    pthread_mutex_lock(&d->lock);
    d->counters.replies_sent += replies;
}

static void publish_outbox(daemon_state *d)
{
    pthread_mutex_lock(&d->lock);
    publish_items_locked(d, sm_outbox_take(&d->outbox));
    pthread_mutex_unlock(&d->lock);
}

/* The counters are read with the outbox empty: a worker hands over its
 * reply and leaves in_flight in one step, so every reply of a request the
 * heartbeat no longer counts as queued or planning went out before it.  A
 * client that sees the daemon idle has seen every reply.  One round is the
 * rule, as workers add at most a progress report per 50 ms each; after
 * eight the heartbeat goes out anyway rather than wait. */
static void publish_status(daemon_state *d, double started)
{
    sm_lcm_counters c;
    pthread_mutex_lock(&d->lock);
    for (int round = 0; round < 8 && !sm_outbox_empty(&d->outbox); round++)
        publish_items_locked(d, sm_outbox_take(&d->outbox));
    c = d->counters;
    c.instance = d->opt.instance;
    c.fleet_size = sm_fleet_size(&d->fleet, sm_seconds_now());
    c.queue_depth = d->queue.len;
    c.in_flight = d->in_flight;
    c.mean_plan_ms = d->plans ? d->plan_ms_total / (double)d->plans : 0.0;
    pthread_mutex_unlock(&d->lock);
    c.uptime_seconds = sm_seconds_now() - started;
    sm_lcm_bytes b;
    if (sm_lcm_encode_status(utime_now(), &c, &b)) {
        publish(d, d->ch_status, &b);
        sm_lcm_bytes_free(&b);
    }
}

static int drained(daemon_state *d)
{
    pthread_mutex_lock(&d->lock);
    int done = d->queue.len == 0 && d->in_flight == 0 && sm_outbox_empty(&d->outbox);
    pthread_mutex_unlock(&d->lock);
    return done;
}

static void drain_pipe(int fd)
{
    char buf[256];
    while (read(fd, buf, sizeof buf) > 0) {
    }
}

/* Stopping: every request still queued is answered now, unplanned. */
static void answer_queued_unavailable(daemon_state *d)
{
    sm_job jb;
    pthread_mutex_lock(&d->lock);
    d->counters.stopping = 1;
    while (sm_queue_pop(&d->queue, &jb)) {
        sm_lcm_bytes b;
        encode_unavailable(&jb, "not planned", &b);
        sm_cache_done(&d->cache, jb.entry, b, sm_seconds_now());
        queue_reply(d, &jb.path, sm_lcm_bytes_copy(&b));
        d->counters.unavailable_replies++;
        sm_lcm_obstacles_release(jb.obstacles);
    }
    pthread_mutex_unlock(&d->lock);
}

/* Ends every running plan at its next check (and every later one). */
static void stop_plans(daemon_state *d)
{
    for (int i = 0; i < d->opt.workers; i++)
        sm_planner_stop(d->planners[i]);
}

typedef struct {
    int stopping, plans_stopped;
    double stop_at; /* when the running plans are stopped */
} drain;

/* The stop's steps, as their times come; the heartbeat goes out at once so
 * that the fleet takes over this daemon's share now. */
static void drain_step(daemon_state *d, lcm_subscription_t *subs[SUBSCRIPTIONS], drain *dr, double now, double *next_status)
{
    if (stop_requested && !dr->stopping) {
        dr->stopping = 1;
        for (int k = 0; k < SUBSCRIPTIONS; k++)
            lcm_unsubscribe(d->lcm, subs[k]);
        answer_queued_unavailable(d);
        dr->stop_at = now + d->opt.drain_seconds;
        *next_status = now;
        logf_(LOG_INFO, "stopping: no new requests; those queued answered STATUS_UNAVAILABLE; running "
                        "plans have %g s", d->opt.drain_seconds);
    }
    if (dr->stopping && !dr->plans_stopped && now >= dr->stop_at) {
        dr->plans_stopped = 1;
        stop_plans(d);
        logf_(LOG_INFO, "drain time up: the plans still running are stopped");
    }
}

static int run_loop(daemon_state *d, lcm_subscription_t *subs[SUBSCRIPTIONS])
{
    double started = sm_seconds_now(), next_status = started;
    int lcm_fd = lcm_get_fileno(d->lcm);
    drain dr = {0, 0, 0.0};
    for (;;) {
        double now = sm_seconds_now();
        drain_step(d, subs, &dr, now, &next_status);
        if (dr.stopping && drained(d))
            break;
        if (now >= next_status || d->heartbeat_now) {
            d->heartbeat_now = 0;
            publish_status(d, started);
            next_status = now + 1.0;
        }
        double wake_at = dr.stopping && !dr.plans_stopped && dr.stop_at < next_status ? dr.stop_at : next_status;
        struct pollfd fds[2] = {{lcm_fd, POLLIN, 0}, {d->wake[0], POLLIN, 0}};
        int n = poll(fds, 2, (int)(1e3 * (wake_at - now)) + 1);
        if (n < 0 && errno != EINTR) {
            logf_(LOG_ERROR, "poll: %s", strerror(errno));
            return 3;
        }
        if (n > 0 && (fds[0].revents & POLLIN) && lcm_handle_timeout(d->lcm, 0) < 0) {
            logf_(LOG_ERROR, "lcm_handle failed");
            return 3;
        }
        if (n > 0 && (fds[1].revents & POLLIN))
            drain_pipe(d->wake[0]);
        publish_outbox(d);
    }
    publish_status(d, started);
    return 0;
}

/* ---- set-up ---- */

static int parse_int(const char *s, int lo, int hi, int *out)
{
    char *end;
    errno = 0;
    long v = strtol(s, &end, 10);
    if (errno || *end || end == s || v < lo || v > hi)
        return 0;
    *out = (int)v;
    return 1;
}

static int parse_seconds(const char *s, double *out)
{
    char *end;
    errno = 0;
    double v = strtod(s, &end);
    if (errno || *end || end == s || !(v >= 0.0 && v <= 86400.0))
        return 0;
    *out = v;
    return 1;
}

static void default_instance(char *out, size_t len)
{
    char host[64] = "localhost";
    gethostname(host, sizeof host - 1);
    snprintf(out, len, "%s:%ld", host, (long)getpid());
}

static int parse_args(int argc, char **argv, options *o)
{
    const char *env = getenv("LCM_DEFAULT_URL");
    *o = (options){env && *env ? env : DEFAULT_URL, "", 1, 64, 256, 64, 10.0, 5.0, ""};
    default_instance(o->instance, sizeof o->instance);
    for (int i = 1; i < argc; i += 2) { /* every flag but --help and --version takes a value */
        const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
        int ok = v != NULL;
        if (strcmp(a, "--help") == 0) {
            fputs(usage, stdout);
            exit(0);
        } else if (strcmp(a, "--version") == 0) {
            printf("selfmotiond %s\n", SM_VERSION);
            exit(0);
        } else if (strcmp(a, "--lcm-url") == 0 && ok)
            o->url = v;
        else if (strcmp(a, "--channel-prefix") == 0 && ok) {
            /* LCM subscribes by regular expression: keep the prefix literal. */
            o->prefix = v;
            ok = strspn(v, "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789_/-") == strlen(v);
        }
        else if (strcmp(a, "--workers") == 0 && ok)
            ok = parse_int(v, 1, MAX_WORKERS, &o->workers);
        else if (strcmp(a, "--max-plan-seconds") == 0 && ok)
            ok = parse_seconds(v, &o->max_plan_seconds);
        else if (strcmp(a, "--drain-seconds") == 0 && ok)
            ok = parse_seconds(v, &o->drain_seconds);
        else if (strcmp(a, "--instance") == 0 && ok) {
            ok = *v && strlen(v) < sizeof o->instance;
            snprintf(o->instance, sizeof o->instance, "%s", v);
        }
        else if (strcmp(a, "--queue") == 0 && ok)
            ok = parse_int(v, 1, 100000, &o->queue_capacity);
        else if (strcmp(a, "--cache") == 0 && ok)
            ok = parse_int(v, 1, 100000, &o->cache_capacity);
        else if (strcmp(a, "--cache-mb") == 0 && ok)
            ok = parse_int(v, 0, 65536, &o->cache_mb);
        else if (strcmp(a, "--log-level") == 0 && ok) {
            static const char *levels[] = {"error", "warn", "info", "debug"};
            ok = 0;
            for (int k = 0; k < 4; k++)
                if (strcmp(v, levels[k]) == 0) {
                    log_level = k;
                    ok = 1;
                }
        } else
            ok = 0;
        if (!ok) {
            fprintf(stderr, "selfmotiond: bad argument '%s'%s%s\n%s", a, v ? " " : "", v ? v : "", usage);
            return 0;
        }
    }
    return 1;
}

static int init_state(daemon_state *d)
{
    const char *p = d->opt.prefix;
    sm_lcm_channels_init(&d->ch, p);
    snprintf(d->ch_status, sizeof d->ch_status, "%s%s", p, SM_LCM_CHANNEL_STATUS);
    pthread_mutex_init(&d->lock, NULL);
    pthread_cond_init(&d->work, NULL);
    int queued = sm_queue_init(&d->queue, d->opt.queue_capacity);
    int cached = sm_cache_init(&d->cache, d->opt.cache_capacity, d->opt.queue_capacity + d->opt.workers,
                               (size_t)d->opt.cache_mb << 20, REPLY_AGAIN_AFTER);
    d->counters.version = SM_VERSION;
    d->counters.queue_capacity = d->opt.queue_capacity;
    d->counters.workers = d->opt.workers;
    sm_fleet_init(&d->fleet, d->opt.instance, d->opt.workers);
    for (int i = 0; i < d->opt.workers; i++) {
        if (!(d->planners[i] = sm_planner_create()))
            return 0;
        sm_planner_set_time_limit(d->planners[i], d->opt.max_plan_seconds);
    }
    if (!queued || !cached || pipe(d->wake) != 0)
        return 0;
    fcntl(d->wake[0], F_SETFL, O_NONBLOCK);
    fcntl(d->wake[1], F_SETFL, O_NONBLOCK);
    return 1;
}

/* Both families' requests and obstacle sets, each with room for a burst. */
static int subscribe_requests(daemon_state *d, lcm_subscription_t *subs[SUBSCRIPTIONS])
{
    for (int f = 0; f < 2; f++) {
        subs[2 * f] = lcm_subscribe(d->lcm, d->ch.path[f], on_path, d);
        subs[2 * f + 1] = lcm_subscribe(d->lcm, d->ch.obstacles[f], on_obstacles, d);
        if (!subs[2 * f] || !subs[2 * f + 1])
            return 0;
        lcm_subscription_set_queue_capacity(subs[2 * f], LCM_QUEUE_MESSAGES);
        lcm_subscription_set_queue_capacity(subs[2 * f + 1], LCM_QUEUE_MESSAGES);
    }
    return 1;
}

static void install_signals(int wake_fd)
{
    signal_wake_fd = wake_fd;
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
    signal(SIGPIPE, SIG_IGN);
}

/* LCM has no authentication: whoever can reach the group can send requests
 * and read every reply.  udpm with ttl=0 (LCM's default, and ours) keeps the
 * packets on this host; a ttl above 0 lets routers carry them further. */
static void warn_if_exposed(const char *url)
{
    const char *q = strchr(url, '?');
    if (strncmp(url, "udpm://", 7) != 0 || !q)
        return;
    for (const char *p = q + 1; p && *p; p = strchr(p, '&') ? strchr(p, '&') + 1 : NULL)
        if (strncmp(p, "ttl=", 4) == 0 && strtol(p + 4, NULL, 10) > 0)
            logf_(LOG_WARN, "%s: ttl=%ld sends requests and replies beyond this host, to anyone on the "
                            "network, and LCM authenticates no one; ttl=0 keeps them here",
                  url, strtol(p + 4, NULL, 10));
}

/* Before LCM opens: a receive buffer the kernel will not give. */
static void warn_if_buffer_capped(const char *url)
{
    char text[64], msg[1024];
    if (sm_net_read_text("/proc/sys/net/core/rmem_max", text, sizeof text) &&
        sm_net_recv_buf_warning(url, strtol(text, NULL, 10), msg, sizeof msg))
        logf_(LOG_WARN, "%s", msg);
}

static void explain_open_failure(const char *url)
{
    static char routes[1 << 16];
    char why[1024];
    int have = sm_net_read_text("/proc/net/route", routes, sizeof routes);
    sm_net_explain_open_failure(url, have ? routes : NULL, why, sizeof why);
    logf_(LOG_ERROR, "cannot open LCM at %s: %s", url, why);
}

int main(int argc, char **argv)
{
    static daemon_state d;
    if (!parse_args(argc, argv, &d.opt))
        return 2;
    if (!init_state(&d)) {
        logf_(LOG_ERROR, "out of memory");
        return 3;
    }
    install_signals(d.wake[1]);
    warn_if_exposed(d.opt.url);
    warn_if_buffer_capped(d.opt.url);
    d.lcm = lcm_create(d.opt.url);
    if (!d.lcm) {
        explain_open_failure(d.opt.url);
        return 2;
    }
    lcm_subscription_t *subs[SUBSCRIPTIONS];
    if (!subscribe_requests(&d, subs) || !lcm_subscribe(d.lcm, d.ch_status, on_status, &d)) {
        logf_(LOG_ERROR, "cannot subscribe to the request, obstacle and status channels (%s, ...)",
              d.ch.path[SM_LCM_PLANAR]);
        return 3;
    }
    sm_lcm_prepare(); /* before any thread encodes */

    pthread_t threads[MAX_WORKERS];
    int started = 0;
    while (started < d.opt.workers && pthread_create(&threads[started], NULL, worker_main, &d) == 0)
        started++;
    int rc = started == d.opt.workers ? 0 : 3;
    if (rc == 0) {
        logf_(LOG_INFO, "version %s on %s as %s, channel prefix '%s', %d worker(s), queue %d",
              SM_VERSION, d.opt.url, d.opt.instance, d.opt.prefix, d.opt.workers, d.opt.queue_capacity);
        rc = run_loop(&d, subs);
    } else {
        logf_(LOG_ERROR, "could not start %d workers", d.opt.workers);
    }
    if (rc != 0) { /* no drain: what is queued or running is answered unplanned at once */
        answer_queued_unavailable(&d);
        stop_plans(&d);
    }
    pthread_mutex_lock(&d.lock);
    d.shutting_down = 1;
    pthread_cond_broadcast(&d.work);
    pthread_mutex_unlock(&d.lock);
    for (int i = 0; i < started; i++)
        pthread_join(threads[i], NULL);
    publish_outbox(&d);
    for (int i = 0; i < d.opt.workers; i++)
        sm_planner_destroy(d.planners[i]);
    logf_(LOG_INFO, "stopped: %lld requests, %lld replies", (long long)d.counters.requests_received,
          (long long)d.counters.replies_sent);
    lcm_destroy(d.lcm);
    return rc;
}
