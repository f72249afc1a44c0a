/* selfmotion-bench through the daemon: plans per second with one or more
 * workers and with a fleet of daemons on one bus, and request-to-reply
 * latency over LCM loopback. */
#include <poll.h>
#include <pthread.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <lcm/lcm.h>

#include "bench.h"
#include <selfmotion/lcm.h>

#define WARMUP 5
#define MAX_DAEMONS 4

typedef struct {
    lcm_t *lcm;
    pid_t pids[MAX_DAEMONS];
    int daemons;
    char heard[MAX_DAEMONS][128]; /* the instances whose heartbeat came */
    int fleet[MAX_DAEMONS];       /* the fleet size each said last */
    int up;                       /* how many */
    int64_t first_id;
    int answered;      /* replies to ids first_id.. first_id + count - 1 */
    char *seen;        /* which of them */
    int count;
    double last_reply, solve_ms;
} session;

static void on_reply(const lcm_recv_buf_t *rb, const char *ch, void *user)
{
    (void)ch;
    session *s = user;
    sm_lcm_reply_info info;
    if (!sm_lcm_reply_peek(rb->data, (int)rb->data_size, &info))
        return;
    int64_t k = info.request_id - s->first_id;
    if (k < 0 || k >= s->count || s->seen[k])
        return;
    s->seen[k] = 1;
    s->answered++;
    s->last_reply = sm_seconds_now();
    s->solve_ms = 1e3 * info.solve_seconds;
}

static void on_status(const lcm_recv_buf_t *rb, const char *ch, void *user)
{
    (void)ch;
    session *s = user;
    sm_lcm_sender from;
    if (!sm_lcm_status_sender(rb->data, (int)rb->data_size, &from))
        return;
    int i = 0;
    while (i < s->up && strcmp(s->heard[i], from.instance) != 0)
        i++;
    if (i == MAX_DAEMONS)
        return;
    if (i == s->up)
        snprintf(s->heard[s->up++], sizeof s->heard[0], "%s", from.instance);
    s->fleet[i] = from.fleet_size;
}

/* Every daemon has said it shares the requests with all the others: none
 * plans another's share (a daemon started at the same moment as another
 * can miss its first heartbeat and hear the second a second later). */
static int fleet_formed(const session *s)
{
    if (s->up < s->daemons)
        return 0;
    for (int i = 0; i < s->up; i++)
        if (s->fleet[i] != s->daemons)
            return 0;
    return 1;
}

static pid_t start_daemon(const char *daemon, const char *url, int k, int workers, int queue)
{
    char w[16], q[16], name[32];
    snprintf(w, sizeof w, "%d", workers);
    snprintf(q, sizeof q, "%d", queue);
    snprintf(name, sizeof name, "bench-%d", k);
    pid_t pid = fork();
    if (pid == 0) {
        prctl(PR_SET_PDEATHSIG, SIGKILL);
        execl(daemon, daemon, "--lcm-url", url, "--log-level", "warn", "--workers", w, "--queue", q,
              "--instance", name, (char *)NULL);
        _exit(127);
    }
    return pid;
}

/* Daemons of its own on a private URL, and a client of them, once the
 * fleet has formed. */
static int session_start(session *s, const char *daemon, int daemons, int workers, int queue)
{
    static int started;
    char url[128];
    memset(s, 0, sizeof *s);
    snprintf(url, sizeof url, "udpm://239.255.76.67:%d?ttl=0&recv_buf_size=4194304",
             30000 + (int)(getpid() % 3000) * 3 + started++ % 3);
    if (!(s->lcm = lcm_create(url)))
        return 0;
    lcm_subscribe(s->lcm, SM_LCM_CHANNEL_TRAJECTORY, on_reply, s);
    lcm_subscribe(s->lcm, SM_LCM_CHANNEL_ARM_TRAJECTORY, on_reply, s);
    lcm_subscribe(s->lcm, SM_LCM_CHANNEL_STATUS, on_status, s);
    s->daemons = daemons < MAX_DAEMONS ? daemons : MAX_DAEMONS;
    for (int k = 0; k < s->daemons; k++)
        s->pids[k] = start_daemon(daemon, url, k, workers, queue);
    for (double end = sm_seconds_now() + 10; !fleet_formed(s) && sm_seconds_now() < end;)
        lcm_handle_timeout(s->lcm, 50);
    if (!fleet_formed(s))
        fprintf(stderr, "selfmotion-bench: %d of %d daemons %s started on %s\n", s->up, s->daemons, daemon, url);
    return fleet_formed(s);
}

static void session_stop(session *s)
{
    for (int k = 0; k < s->daemons; k++)
        if (s->pids[k] > 0)
            kill(s->pids[k], SIGTERM);
    for (int k = 0; k < s->daemons; k++)
        if (s->pids[k] > 0)
            waitpid(s->pids[k], NULL, 0);
    if (s->lcm)
        lcm_destroy(s->lcm);
    free(s->seen);
}

/* Expects replies to count ids from first_id on. */
static void expect(session *s, int64_t first_id, int count)
{
    free(s->seen);
    s->seen = calloc((size_t)count, 1);
    s->first_id = first_id;
    s->count = count;
    s->answered = 0;
}

static void publish(session *s, const char *channel, sm_lcm_bytes *b)
{
    lcm_publish(s->lcm, channel, b->data, (unsigned)b->size);
    sm_lcm_bytes_free(b);
}

/* A seven-joint arm's request goes on the arm channels. */
static int is_arm(const sm_json_request *in) { return in->req.robot != SM_ROBOT_PLANAR3R; }

static void send_obstacles(session *s, const sm_json_request *in)
{
    sm_lcm_bytes b;
    if (is_arm(in)) {
        sm_lcm_encode_arm_obstacles(1, in->obstacles3, in->req.srs.num_obstacles, &b);
        publish(s, SM_LCM_CHANNEL_ARM_OBSTACLES, &b);
    } else {
        sm_lcm_encode_obstacles(1, in->obstacles, in->req.num_obstacles, &b);
        publish(s, SM_LCM_CHANNEL_OBSTACLES, &b);
    }
}

static void send_request(session *s, const sm_json_request *in, int64_t id)
{
    sm_lcm_bytes b;
    if (is_arm(in)) {
        sm_lcm_encode_arm_request(id, 0, in->name, &in->req, &b);
        publish(s, SM_LCM_CHANNEL_ARM_PATH, &b);
    } else {
        sm_lcm_encode_request(id, 0, in->name, &in->req, &b);
        publish(s, SM_LCM_CHANNEL_PATH, &b);
    }
}

static void wait_replies(session *s, double timeout)
{
    for (double end = sm_seconds_now() + timeout; s->answered < s->count && sm_seconds_now() < end;)
        lcm_handle_timeout(s->lcm, 50);
}

int bench_daemon_throughput(const char *daemon, const sm_json_request *in, int daemons, int workers,
                            int requests, bench_throughput *out)
{
    session s;
    int ok = session_start(&s, daemon, daemons, workers, requests + WARMUP * daemons);
    if (ok) {
        send_obstacles(&s, in);
        /* The workers' planners grow their buffers once: a few requests for
         * each daemon (the hash spreads them). */
        int warmup = WARMUP * daemons;
        expect(&s, 1, warmup);
        for (int k = 0; k < warmup; k++)
            send_request(&s, in, 1 + k);
        wait_replies(&s, 60);
        /* A window of requests in flight, topped up as replies come: the
         * queue never runs dry, and a burst of replies never overflows the
         * socket buffers (which would lose them). */
        expect(&s, 1000, requests);
        int sent = 0, window = 6 * workers * daemons + 1;
        double t0 = sm_seconds_now(), end = t0 + 120;
        while (s.answered < requests && sm_seconds_now() < end) {
            while (sent < requests && sent - s.answered < window)
                send_request(&s, in, 1000 + sent++);
            lcm_handle_timeout(s.lcm, 50);
        }
        ok = s.answered == requests;
        *out = (bench_throughput){daemons, workers, requests, s.last_reply - t0, requests / (s.last_reply - t0)};
    }
    session_stop(&s);
    return ok;
}

int bench_daemon_latency(const char *daemon, const sm_json_request *in, int runs, bench_latency *out)
{
    session s;
    int ok = session_start(&s, daemon, 1, 1, 4), got = 0;
    double *lat = malloc(sizeof *lat * (size_t)runs), *plan = malloc(sizeof *plan * (size_t)runs),
           *over = malloc(sizeof *over * (size_t)runs);
    if (ok && lat && plan && over) {
        send_obstacles(&s, in);
        for (int k = 0; k < runs + WARMUP; k++) {
            expect(&s, 1 + k, 1);
            double t0 = sm_seconds_now();
            send_request(&s, in, 1 + k);
            wait_replies(&s, 30);
            if (s.answered && k >= WARMUP) {
                lat[got] = 1e3 * (s.last_reply - t0);
                plan[got] = s.solve_ms;
                over[got] = lat[got] - plan[got];
                got++;
            }
        }
        out->requests = got;
        if (got) {
            out->median_ms = bench_quantile(lat, got, 0.5);
            out->p99_ms = bench_quantile(lat, got, 0.99);
            out->plan_median_ms = bench_quantile(plan, got, 0.5);
            out->plan_p99_ms = bench_quantile(plan, got, 0.99);
            out->overhead_median_ms = bench_quantile(over, got, 0.5);
            out->overhead_p99_ms = bench_quantile(over, got, 0.99);
        }
    }
    free(lat);
    free(plan);
    free(over);
    session_stop(&s);
    return ok && got == runs;
}

/* ---- the floor: one thread waking another as selfmotiond's do ---- */

typedef struct {
    int pipe[2];
    pthread_mutex_t lock;
    double sent;
    double *us;
    int count;
    lcm_t *lcm;
} waker;

/* As the daemon's LCM thread: poll on its LCM socket and the wake-up pipe,
 * drain the pipe, take what was handed over under the lock. */
static void *wake_listener(void *arg)
{
    waker *w = arg;
    int lcm_fd = lcm_get_fileno(w->lcm);
    char drain[64];
    for (int i = 0; i < w->count; i++) {
        struct pollfd fds[2] = {{lcm_fd, POLLIN, 0}, {w->pipe[0], POLLIN, 0}};
        if (poll(fds, 2, 1000) <= 0 || !(fds[1].revents & POLLIN) || read(w->pipe[0], drain, sizeof drain) <= 0)
            continue;
        double now = sm_seconds_now();
        pthread_mutex_lock(&w->lock);
        w->us[i] = 1e6 * (now - w->sent);
        pthread_mutex_unlock(&w->lock);
    }
    return NULL;
}

int bench_wake_floor(int wakes, bench_wake *out)
{
    waker w = {.count = wakes};
    w.us = calloc((size_t)wakes, sizeof *w.us);
    w.lcm = lcm_create("udpm://239.255.76.67:39999?ttl=0");
    pthread_t listener;
    int ok = w.us && w.lcm && pipe(w.pipe) == 0 && pthread_mutex_init(&w.lock, NULL) == 0 &&
             pthread_create(&listener, NULL, wake_listener, &w) == 0;
    if (ok) {
        struct timespec pause = {0, 200000}; /* the listener is asleep in poll by then */
        for (int i = 0; i < wakes; i++) {
            nanosleep(&pause, NULL);
            pthread_mutex_lock(&w.lock);
            w.sent = sm_seconds_now();
            pthread_mutex_unlock(&w.lock);
            ok &= write(w.pipe[1], "w", 1) == 1;
        }
        pthread_join(listener, NULL);
        out->wakes = wakes;
        out->median_us = bench_quantile(w.us, wakes, 0.5);
        out->p99_us = bench_quantile(w.us, wakes, 0.99);
        close(w.pipe[0]);
        close(w.pipe[1]);
    }
    if (w.lcm)
        lcm_destroy(w.lcm);
    free(w.us);
    return ok;
}
