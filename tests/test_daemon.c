/* selfmotiond over real LCM: each test starts the daemon on a private udpm
 * port (ttl=0) and talks to it as a C client would, with the generated
 * bindings. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <string.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <lcm/eventlog.h>
#include <lcm/lcm.h>

#include "selfmotion_daemon_status_t.h"
#include "selfmotion_joint_trajectory_t.h"
#include "selfmotion_obstacle_set_t.h"
#include "selfmotion_path_request_t.h"
#include "selfmotion_plan_progress_t.h"
#include "support.h"

#define MAX_REPLIES 4096
#define MAX_PROGRESS 4096

typedef struct {
    pid_t pid;
    char url[128];
    char prefix[32]; /* the daemon's --channel-prefix */
    lcm_t *lcm;
    selfmotion_joint_trajectory_t replies[MAX_REPLIES];
    int num_replies;
    selfmotion_daemon_status_t status;
    int status_count;
    int64_t progress_of; /* request_id of the newest plan_progress_t */
    selfmotion_plan_progress_t progress[MAX_PROGRESS]; /* every report, in order */
    int num_progress;
} session;

static int port_base;

static void sleep_ms(long ms)
{
    struct timespec ts = {ms / 1000, (ms % 1000) * 1000000L};
    nanosleep(&ts, NULL);
}

static void on_reply(const lcm_recv_buf_t *rb, const char *ch, void *user)
{
    (void)ch;
    session *s = user;
    if (s->num_replies < MAX_REPLIES &&
        selfmotion_joint_trajectory_t_decode(rb->data, 0, (int)rb->data_size, &s->replies[s->num_replies]) > 0)
        s->num_replies++;
}

static void on_status(const lcm_recv_buf_t *rb, const char *ch, void *user)
{
    (void)ch;
    session *s = user;
    if (s->status_count)
        selfmotion_daemon_status_t_decode_cleanup(&s->status);
    if (selfmotion_daemon_status_t_decode(rb->data, 0, (int)rb->data_size, &s->status) > 0)
        s->status_count++;
}

static void on_progress(const lcm_recv_buf_t *rb, const char *ch, void *user)
{
    (void)ch;
    session *s = user;
    selfmotion_plan_progress_t m;
    if (selfmotion_plan_progress_t_decode(rb->data, 0, (int)rb->data_size, &m) > 0) {
        if (!m.done) /* still planning */
            s->progress_of = m.request_id;
        if (s->num_progress < MAX_PROGRESS)
            s->progress[s->num_progress++] = m; /* no strings or arrays: nothing to clean up */
    }
}

/* Handles messages until cond(s) holds or timeout seconds pass. */
static int pump_until(session *s, int (*cond)(session *, const void *), const void *arg, double timeout)
{
    double end = sm_seconds_now() + timeout * (getenv("SM_MEMCHECK") ? 6.0 : 1.0); /* valgrind is slow */
    while (!cond(s, arg)) {
        if (sm_seconds_now() > end)
            return 0;
        lcm_handle_timeout(s->lcm, 20);
    }
    return 1;
}

static int have_status(session *s, const void *arg)
{
    return s->status_count >= *(const int *)arg;
}

/* The channel as the daemon of s names it. */
static const char *channel(const session *s, const char *name)
{
    static char names[4][96];
    static int next;
    char *out = names[next++ % 4];
    snprintf(out, sizeof names[0], "%s%s", s->prefix, name);
    return out;
}

static session *start_daemon_on(int port_offset, const char *prefix, const char *const *extra)
{
    session *s = calloc(1, sizeof *s);
    snprintf(s->prefix, sizeof s->prefix, "%s", prefix);
    /* Everyone on the group receives all its traffic, so both ends ask for a
     * receive buffer that holds a burst (the kernel caps it at rmem_max). */
    snprintf(s->url, sizeof s->url, "udpm://239.255.76.67:%d?ttl=0&recv_buf_size=4194304",
             port_base + port_offset);
    s->lcm = lcm_create(s->url);
    assert_non_null(s->lcm);
    lcm_subscription_set_queue_capacity(
        lcm_subscribe(s->lcm, channel(s, "SELFMOTION_TRAJECTORY"), on_reply, s), MAX_REPLIES);
    lcm_subscribe(s->lcm, channel(s, "SELFMOTION_STATUS"), on_status, s);
    lcm_subscription_set_queue_capacity(
        lcm_subscribe(s->lcm, channel(s, "SELFMOTION_PROGRESS"), on_progress, s), MAX_PROGRESS);
    /* SM_MEMCHECK=1 (the daemon_memcheck test): under valgrind, whose
     * errors and leaks become exit code 99, which every stop checks. */
    /* --fair-sched: valgrind runs one thread at a time, and without it the
     * LCM thread can wait seconds behind a planning worker. */
    static const char *const memcheck[] = {"valgrind", "-q", "--fair-sched=yes", "--error-exitcode=99",
                                           "--leak-check=full",
                                           "--errors-for-leak-kinds=definite,indirect",
                                           "--show-leak-kinds=definite,indirect", NULL};
    const char *argv[40];
    int argc = 0;
    if (getenv("SM_MEMCHECK"))
        for (int i = 0; memcheck[i]; i++)
            argv[argc++] = memcheck[i];
    const char *own[] = {SM_DAEMON, "--lcm-url", s->url, "--log-level", "warn", "--channel-prefix", s->prefix, NULL};
    for (int i = 0; own[i]; i++)
        argv[argc++] = own[i];
    for (int i = 0; extra && extra[i]; i++)
        argv[argc++] = extra[i];
    argv[argc] = NULL;
    s->pid = fork();
    assert_true(s->pid >= 0);
    if (s->pid == 0) {
        prctl(PR_SET_PDEATHSIG, SIGKILL); /* a failed test leaves no daemon behind */
        execvp(argv[0], (char *const *)argv);
        _exit(127);
    }
    int one = 1;
    assert_true(pump_until(s, have_status, &one, 10.0)); /* the daemon is up */
    return s;
}

static session *start_daemon(int port_offset, const char *const *extra)
{
    return start_daemon_on(port_offset, "", extra);
}

/* Waits for a daemon that stops by itself (after a signal): its exit code,
 * or -1 when it did not exit. */
static int wait_exit(session *s)
{
    int status;
    assert_int_equal(waitpid(s->pid, &status, 0), s->pid);
    s->pid = -1; /* reaped: stop_daemon's kill and wait do nothing */
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

static int stop_daemon(session *s)
{
    int status = 0;
    if (s->pid > 0) {
        kill(s->pid, SIGTERM);
        waitpid(s->pid, &status, 0);
    }
    for (int i = 0; i < s->num_replies; i++)
        selfmotion_joint_trajectory_t_decode_cleanup(&s->replies[i]);
    if (s->status_count)
        selfmotion_daemon_status_t_decode_cleanup(&s->status);
    lcm_destroy(s->lcm);
    free(s);
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

/* The test's own encoding of a request (independent of the daemon's glue).
 * A new utime each time, as a client's retry would carry. */
static void publish_request(session *s, const sm_request *req, int64_t id)
{
    static int64_t utime;
    selfmotion_point2_t pts[SM_MAX_CONTROL_POINTS];
    for (int k = 0; k < req->num_control_points; k++)
        pts[k] = (selfmotion_point2_t){req->control_points[k].x, req->control_points[k].y};
    selfmotion_path_request_t m = {
        .utime = ++utime, .request_id = id, .name = "test",
        .link_radius = req->link_radius, .clearance = req->clearance,
        .num_control_points = req->num_control_points, .control_points = pts,
        .num_samples = req->num_samples, .duration = req->duration,
        .population = req->ga.population, .generations = req->ga.generations,
        .seed = (int64_t)req->ga.seed, .solver = (int8_t)req->solver,
        .scan_resolution = req->scan_resolution, .feasible_intervals = req->feasible_intervals != 0,
    };
    memcpy(m.link_length, req->link_length, sizeof m.link_length);
    memcpy(m.q_initial, req->q_initial, sizeof m.q_initial);
    memcpy(m.q_final, req->q_final, sizeof m.q_final);
    m.has_joint_limits = req->has_joint_limits != 0;
    memcpy(m.joint_min, req->joint_min, sizeof m.joint_min);
    memcpy(m.joint_max, req->joint_max, sizeof m.joint_max);
    assert_int_equal(selfmotion_path_request_t_publish(s->lcm, channel(s, "SELFMOTION_PATH"), &m), 0);
}

static void publish_obstacles(session *s, const sm_obstacle *obs, int n, int64_t utime)
{
    selfmotion_obstacle_t items[8];
    selfmotion_point2_t verts[8][SM_MAX_VERTICES];
    for (int i = 0; i < n; i++) {
        const sm_obstacle *o = &obs[i];
        items[i] = (selfmotion_obstacle_t){
            .kind = o->kind == SM_OBSTACLE_CIRCLE ? SELFMOTION_OBSTACLE_T_CIRCLE : SELFMOTION_OBSTACLE_T_CONVEX_POLYGON,
            .center = {o->center.x, o->center.y}, .radius = o->radius,
            .num_vertices = o->num_vertices, .vertices = verts[i]};
        for (int k = 0; k < o->num_vertices; k++)
            verts[i][k] = (selfmotion_point2_t){o->vertices[k].x, o->vertices[k].y};
    }
    selfmotion_obstacle_set_t m = {.utime = utime, .num_obstacles = n, .obstacles = items};
    assert_int_equal(selfmotion_obstacle_set_t_publish(s->lcm, channel(s, "SELFMOTION_OBSTACLES"), &m), 0);
}

static int is_in_flight(session *s, const void *arg)
{
    return s->progress_of == *(const int64_t *)arg;
}

static int has_reply(session *s, const void *arg)
{
    for (int i = 0; i < s->num_replies; i++)
        if (s->replies[i].request_id == *(const int64_t *)arg)
            return 1;
    return 0;
}

static const selfmotion_joint_trajectory_t *wait_reply(session *s, int64_t id, double timeout)
{
    if (!pump_until(s, has_reply, &id, timeout))
        return NULL;
    for (int i = s->num_replies - 1; i >= 0; i--)
        if (s->replies[i].request_id == id)
            return &s->replies[i];
    return NULL;
}

/* The reply carries the very numbers the core computes in process. */
static void assert_same_plan(const selfmotion_joint_trajectory_t *m, const sm_result *res)
{
    assert_int_equal(m->status, res->status < 0 ? -res->status : res->status);
    assert_memory_equal(&m->a6, &res->a6, sizeof m->a6);
    assert_memory_equal(&m->objective, &res->objective, sizeof m->objective);
    assert_int_equal(m->flags, (int)res->flags);
    assert_int_equal(m->evaluations, (int)res->evaluations);
    assert_int_equal(m->num_samples, res->num_samples);
    for (int i = 0; i < m->num_samples; i++) {
        assert_memory_equal(m->samples[i].q, res->samples[i].q, sizeof m->samples[i].q);
        assert_memory_equal(&m->samples[i].position_error, &res->samples[i].position_error, sizeof(double));
        assert_int_equal(m->samples[i].flags, (int)res->samples[i].flags);
    }
    assert_string_equal(m->message, res->message);
}

static void test_shared_cases(void **state)
{
    (void)state;
    static const char *names[] = {"paper-I", "paper-II", "paper-II-bad1", "paper-II-bad2"};
    session *s = start_daemon(0, NULL);
    sm_planner *pl = sm_planner_create();
    publish_obstacles(s, NULL, 0, 5);
    for (int c = 0; c < 4; c++) {
        sm_json_request in;
        sm_result res;
        assert_true(load_case(names[c], &in));
        publish_request(s, &in.req, 100 + c);
        const selfmotion_joint_trajectory_t *m = wait_reply(s, 100 + c, 10.0);
        assert_non_null(m);
        sm_planner_solve(pl, &in.req, &res);
        assert_same_plan(m, &res);
        assert_true(m->obstacles_utime == 5);
        sm_result_free(&res);
        sm_json_request_free(&in);
    }
    sm_json_request in;
    sm_result res;
    assert_true(load_case("paper-I-obstacles", &in));
    publish_obstacles(s, in.obstacles, in.req.num_obstacles, 77);
    publish_request(s, &in.req, 200);
    const selfmotion_joint_trajectory_t *m = wait_reply(s, 200, 10.0);
    assert_non_null(m);
    assert_true(m->obstacles_utime == 77);
    sm_planner_solve(pl, &in.req, &res);
    assert_same_plan(m, &res);
    assert_true(fabs(m->a6 - (-97.88)) < 0.05);
    sm_result_free(&res);
    sm_json_request_free(&in);
    sm_planner_destroy(pl);
    assert_int_equal(stop_daemon(s), 0);
}

/* Well-formed messages whose array counts lie: 2^31 - 1 control points, a
 * negative count, 2^31 - 1 obstacles, 2^31 - 1 vertices (the generated
 * decoders would allocate first and crash); a name without its NUL (read
 * past its end); a request cut short after its points (the decoder leaks).
 * All must count as undecodable. */
#define CRAFTED_PACKETS 6

static void put_int32(unsigned char *p, int32_t v)
{
    uint32_t u = (uint32_t)v;
    p[0] = (unsigned char)(u >> 24);
    p[1] = (unsigned char)(u >> 16);
    p[2] = (unsigned char)(u >> 8);
    p[3] = (unsigned char)u;
}

static void publish_crafted_counts(session *s)
{
    sm_json_request in;
    assert_true(load_case("paper-I-obstacles", &in));
    selfmotion_point2_t pts[6];
    for (int k = 0; k < 6; k++)
        pts[k] = (selfmotion_point2_t){in.req.control_points[k].x, in.req.control_points[k].y};
    selfmotion_path_request_t m = {.name = "test", .num_control_points = 6, .control_points = pts};
    unsigned char buf[4096];
    int n = selfmotion_path_request_t_encode(buf, 0, sizeof buf, &m);
    /* fingerprint, utime, request_id, name (4 + 5 bytes), 163 bytes of fixed fields */
    const int count_at = 8 + 8 + 8 + 4 + 5 + 24 + 8 + 8 + 1 + 24 + 24 + 1 + 24 + 1 + 24;
    put_int32(buf + count_at, INT32_MAX);
    lcm_publish(s->lcm, "SELFMOTION_PATH", buf, (unsigned)n);
    put_int32(buf + count_at, -3);
    lcm_publish(s->lcm, "SELFMOTION_PATH", buf, (unsigned)n);
    put_int32(buf + count_at, 6);
    lcm_publish(s->lcm, "SELFMOTION_PATH", buf, (unsigned)n - 10);
    buf[8 + 8 + 8 + 4 + 4] = 'A'; /* "test\0" becomes "testA" */
    lcm_publish(s->lcm, "SELFMOTION_PATH", buf, (unsigned)n);

    selfmotion_point2_t verts[4] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
    selfmotion_obstacle_t o = {.kind = 2, .num_vertices = 4, .vertices = verts};
    selfmotion_obstacle_set_t set = {.utime = 1, .num_obstacles = 1, .obstacles = &o};
    n = selfmotion_obstacle_set_t_encode(buf, 0, sizeof buf, &set);
    unsigned char copy[4096];
    memcpy(copy, buf, (size_t)n);
    put_int32(copy + 16, INT32_MAX); /* num_obstacles */
    lcm_publish(s->lcm, "SELFMOTION_OBSTACLES", copy, (unsigned)n);
    put_int32(buf + 16 + 4 + 25, INT32_MAX); /* the first obstacle's num_vertices */
    lcm_publish(s->lcm, "SELFMOTION_OBSTACLES", buf, (unsigned)n);
    sm_json_request_free(&in);
}

static int decode_errors_seen(session *s, const void *arg)
{
    (void)arg;
    return s->status_count && s->status.decode_errors >= 1;
}

/* A request of another version of path_request_t: its own fingerprint,
 * then utime and request_id as every version has them, then whatever that
 * version carries. */
static void publish_other_version(session *s, int64_t request_id)
{
    unsigned char buf[64];
    memset(buf, 0x5a, sizeof buf);
    uint64_t fields[3] = {0x0123456789abcdefull, 1234567, (uint64_t)request_id};
    for (int f = 0; f < 3; f++)
        for (int b = 0; b < 8; b++)
            buf[8 * f + b] = (unsigned char)(fields[f] >> (56 - 8 * b));
    lcm_publish(s->lcm, "SELFMOTION_PATH", buf, sizeof buf);
}

/* Garbage is counted, never fatal; another version's request is answered
 * STATUS_INVALID with this one named, and counted apart; invalid content
 * is answered with the field's name; a retry gets the cached reply
 * without a second plan. */
static void test_bad_input_and_retries(void **state)
{
    (void)state;
    session *s = start_daemon(1, NULL);
    static const char garbage[] = "not a request"; /* too short for utime and request_id */
    lcm_publish(s->lcm, "SELFMOTION_PATH", garbage, sizeof garbage);
    lcm_publish(s->lcm, "SELFMOTION_OBSTACLES", garbage, 5);
    assert_true(pump_until(s, decode_errors_seen, NULL, 5.0));
    publish_crafted_counts(s);

    publish_other_version(s, 31);
    const selfmotion_joint_trajectory_t *old = wait_reply(s, 31, 5.0);
    assert_non_null(old);
    assert_int_equal(old->status, SELFMOTION_JOINT_TRAJECTORY_T_STATUS_INVALID);
    assert_non_null(strstr(old->message, "fingerprint 0123456789abcdef is another version"));
    assert_non_null(strstr(old->message, "selfmotion.path_request_t of selfmotion " SM_VERSION));
    assert_int_equal(old->num_samples, 0);

    sm_json_request in;
    assert_true(load_case("paper-I", &in));
    in.req.q_initial[0] = NAN;
    publish_request(s, &in.req, 1);
    const selfmotion_joint_trajectory_t *m = wait_reply(s, 1, 5.0);
    assert_non_null(m);
    assert_int_equal(m->status, SELFMOTION_JOINT_TRAJECTORY_T_STATUS_INVALID);
    assert_non_null(strstr(m->message, "q_initial"));

    in.req.q_initial[0] = -1.6551;
    in.req.num_samples = 20001;
    publish_request(s, &in.req, 2);
    assert_non_null(m = wait_reply(s, 2, 5.0));
    assert_int_equal(m->status, SELFMOTION_JOINT_TRAJECTORY_T_STATUS_INVALID);
    assert_non_null(strstr(m->message, "num_samples"));

    sm_obstacle arrow = {.kind = SM_OBSTACLE_POLYGON, .num_vertices = 4,
                         .vertices = {{0, 0}, {4, 2}, {0, 4}, {2, 2}}};
    publish_obstacles(s, &arrow, 1, 9);
    in.req.num_samples = 201;
    publish_request(s, &in.req, 3);
    assert_non_null(m = wait_reply(s, 3, 5.0));
    assert_int_equal(m->status, SELFMOTION_JOINT_TRAJECTORY_T_STATUS_INVALID);
    assert_non_null(strstr(m->message, "obstacles[0].vertices"));

    publish_obstacles(s, NULL, 0, 10);
    publish_request(s, &in.req, 4);
    assert_non_null(m = wait_reply(s, 4, 5.0));
    assert_int_equal(m->status, SELFMOTION_JOINT_TRAJECTORY_T_STATUS_OK);
    int before = s->num_replies;
    sleep_ms(600); /* past REPLY_AGAIN_AFTER: a sooner retry crossed the reply and is joined to it */
    publish_request(s, &in.req, 4); /* a client's retry */
    int64_t id = 4;
    double end = sm_seconds_now() + 5.0;
    while (s->num_replies == before && sm_seconds_now() < end)
        lcm_handle_timeout(s->lcm, 20);
    assert_int_equal(s->num_replies, before + 1);
    const selfmotion_joint_trajectory_t *again = &s->replies[before];
    assert_true(again->request_id == id);
    assert_true(again->utime == m->utime); /* the cached reply itself */
    assert_memory_equal(&again->a6, &m->a6, sizeof m->a6);

    int want = s->status_count + 2;
    assert_true(pump_until(s, have_status, &want, 5.0));
    assert_true(s->status.decode_errors == 2 + CRAFTED_PACKETS);
    assert_true(s->status.other_version_requests == 1);
    assert_true(s->status.duplicate_requests == 1);
    assert_true(s->status.invalid_requests == 3);
    assert_true(s->status.invalid_obstacle_sets == 1);
    assert_true(s->status.requests_received == 5);
    assert_true(s->status.replies_sent == 6);
    sm_json_request_free(&in);
    assert_int_equal(stop_daemon(s), 0);
}

/* A request that keeps a worker busy: wide joint limits bind nowhere but
 * keep the plan off the planner's map, on the per-candidate route, where
 * every generation costs an evaluation of each new candidate. */
static void make_long(sm_request *req, int generations)
{
    req->ga.generations = generations;
    req->has_joint_limits = 1;
    for (int j = 0; j < 3; j++) {
        req->joint_min[j] = -100.0;
        req->joint_max[j] = 100.0;
    }
}

/* SIGTERM while a plan runs: its reply still comes, then exit 0.
 * With a drain long enough for it (a cut one is test_supervised.py's, and
 * under valgrind this plan takes longer than the default 5 s) and no cap.
 * The plan takes 1.3 s natively and a few minutes under valgrind on a busy
 * machine, so the wait for its reply is generous: only a failure waits it
 * out. */
static void test_sigterm_finishes_in_flight(void **state)
{
    (void)state;
    static const char *const long_drain[] = {"--drain-seconds", "600", "--max-plan-seconds", "0", NULL};
    session *s = start_daemon(2, long_drain);
    sm_json_request in;
    assert_true(load_case("paper-I-obstacles", &in));
    publish_obstacles(s, in.obstacles, in.req.num_obstacles, 1);
    make_long(&in.req, 3000); /* in flight for a while */
    publish_request(s, &in.req, 42);
    int64_t id = 42;
    assert_true(pump_until(s, is_in_flight, &id, 10.0)); /* its progress shows it planning */
    kill(s->pid, SIGTERM);
    const selfmotion_joint_trajectory_t *m = wait_reply(s, 42, 120.0);
    assert_non_null(m);
    assert_int_equal(m->status, SELFMOTION_JOINT_TRAJECTORY_T_STATUS_OK);
    assert_int_equal(m->evaluations > 20000, 1);
    assert_int_equal(wait_exit(s), 0);
    sm_json_request_free(&in);
    stop_daemon(s);
}

static int count_replies(const session *s, int64_t id)
{
    int n = 0;
    for (int i = 0; i < s->num_replies; i++)
        n += s->replies[i].request_id == id;
    return n;
}

static int replies_for(session *s, const void *arg)
{
    const int64_t *want = arg; /* {id, count} */
    return count_replies(s, want[0]) >= want[1];
}

static int is_idle_after(session *s, const void *arg)
{
    return s->status_count && s->status.requests_received >= *(const int *)arg && s->status.in_flight == 0 &&
           s->status.queue_depth == 0;
}

/* Handles messages until a heartbeat says the daemon has received `requests`
 * and has nothing queued or planning.  It publishes in order, so every reply
 * it sent for them has arrived by then. */
static void wait_idle(session *s, int requests)
{
    int next = s->status_count + 1; /* a heartbeat sent from now on */
    assert_true(pump_until(s, have_status, &next, 5.0));
    assert_true(pump_until(s, is_idle_after, &requests, 30.0));
}

/* Retries while the original is queued or planning are all answered by its
 * one reply, without a second plan; a retry after that reply gets it again
 * from the cache; a retry after a new obstacle set is planned again, against
 * the new set.  Request 9 waits behind a long one on the only worker, so its
 * retries come while it is queued, however late the daemon reads them. */
static void test_retries(void **state)
{
    (void)state;
    static const char *const one_worker[] = {"--workers", "1", NULL};
    session *s = start_daemon(5, one_worker);
    sm_json_request in;
    assert_true(load_case("paper-I-obstacles", &in));
    publish_obstacles(s, NULL, 0, 1);
    make_long(&in.req, 1500);
    publish_request(s, &in.req, 8);
    int64_t id = 8;
    assert_true(pump_until(s, is_in_flight, &id, 10.0));
    in.req.ga.generations = 0; /* the default */
    in.req.has_joint_limits = 0;
    for (int k = 0; k < 3; k++)
        publish_request(s, &in.req, 9);
    wait_idle(s, 4);
    assert_int_equal(count_replies(s, 8), 1);
    assert_int_equal(count_replies(s, 9), 1);
    assert_true(s->status.joined_retries == 2);
    const selfmotion_joint_trajectory_t *first = wait_reply(s, 9, 0.0);
    assert_true(first->obstacles_utime == 1 && first->status == SELFMOTION_JOINT_TRAJECTORY_T_STATUS_OK);
    int64_t first_utime = first->utime;
    double first_a6 = first->a6;

    sleep_ms(600); /* past REPLY_AGAIN_AFTER */
    publish_request(s, &in.req, 9);
    int64_t want[2] = {9, 2};
    assert_true(pump_until(s, replies_for, want, 10.0));
    const selfmotion_joint_trajectory_t *again = &s->replies[s->num_replies - 1];
    assert_true(again->request_id == 9 && again->utime == first_utime); /* the cached reply itself */
    assert_memory_equal(&again->a6, &first_a6, sizeof first_a6);

    publish_obstacles(s, in.obstacles, in.req.num_obstacles, 2);
    publish_request(s, &in.req, 9);
    want[1] = 3;
    assert_true(pump_until(s, replies_for, want, 30.0));
    const selfmotion_joint_trajectory_t *last = &s->replies[s->num_replies - 1];
    assert_true(last->request_id == 9 && last->obstacles_utime == 2 && last->utime != first_utime);

    wait_idle(s, 6);
    assert_true(s->status.duplicate_requests == 3);
    assert_true(s->status.joined_retries == 2);
    assert_true(s->status.replies_sent == 4);
    assert_int_equal(count_replies(s, 9), 3);
    sm_json_request_free(&in);
    assert_int_equal(stop_daemon(s), 0);
}

/* A client retrying every 20 ms for 2 s after its reply: the daemon sends the
 * reply again at most once per REPLY_AGAIN_AFTER (0.5 s) of the time it took
 * to read them, not once per copy. */
static void test_retry_flood(void **state)
{
    (void)state;
    session *s = start_daemon(7, NULL);
    sm_json_request in;
    assert_true(load_case("paper-I", &in));
    publish_obstacles(s, NULL, 0, 1);
    publish_request(s, &in.req, 5);
    assert_non_null(wait_reply(s, 5, 10.0));
    double start = sm_seconds_now();
    const int copies = 100;
    for (int k = 0; k < copies; k++) {
        publish_request(s, &in.req, 5);
        double until = sm_seconds_now() + 0.02;
        while (sm_seconds_now() < until)
            lcm_handle_timeout(s->lcm, 5);
    }
    wait_idle(s, 1 + copies);
    double seconds = sm_seconds_now() - start;
    int again = count_replies(s, 5) - 1;
    assert_true(again >= 1); /* copies came past REPLY_AGAIN_AFTER */
    if (again > (int)(seconds / 0.5) + 1)
        fail_msg("%d replies again to %d copies in %.2f s", again, copies, seconds);
    assert_true(s->status.joined_retries == copies - again);
    assert_true(s->status.replies_sent == 1 + again);
    sm_json_request_free(&in);
    assert_int_equal(stop_daemon(s), 0);
}

/* A second signal ends the daemon at once, with exit code 1. */
static void test_second_signal(void **state)
{
    (void)state;
    session *s = start_daemon(6, NULL);
    sm_json_request in;
    assert_true(load_case("paper-I-obstacles", &in));
    make_long(&in.req, 20000);
    publish_request(s, &in.req, 5);
    int64_t id = 5;
    assert_true(pump_until(s, is_in_flight, &id, 10.0));
    kill(s->pid, SIGTERM);
    sleep_ms(50);
    kill(s->pid, SIGTERM);
    assert_int_equal(wait_exit(s), 1);
    sm_json_request_free(&in);
    stop_daemon(s);
}

/* 1000 requests at once, with a queue of 4: every request_id is answered,
 * some of them STATUS_BUSY, and one sent once is answered once.  They come
 * while the only worker plans a long request (some half a second here,
 * tens of times what reading the burst takes, and as many times under
 * valgrind), so the queue fills whatever the daemon's pace.  UDP may drop
 * a packet of such a burst (a full socket buffer, on a loaded machine), so
 * the test does what a client does: after a quiet second, it sends the
 * unanswered again, and only those may be answered more than once. */
static void test_burst(void **state)
{
    (void)state;
    static const char *const args[] = {"--queue", "4", "--workers", "1", NULL};
    session *s = start_daemon(3, args);
    sm_json_request in;
    assert_true(load_case("paper-I", &in));
    make_long(&in.req, 3000);
    int64_t long_one = 9999;
    publish_request(s, &in.req, long_one);
    assert_true(pump_until(s, is_in_flight, &long_one, 30.0));
    in.req.num_samples = 21;
    in.req.ga.generations = 10;
    in.req.has_joint_limits = 0;
    enum { N = 1000 };
    static int sent[N + 1], answered[N + 1];
    for (int i = 0; i < N; i++) {
        publish_request(s, &in.req, 10000 + i);
        sent[i] = 1;
        while (lcm_handle_timeout(s->lcm, 0) > 0) { /* keep our socket drained */
        }
    }
    sent[N] = 1;
    int busy = 0, ok = 0, missing = N + 1, seen = 0;
    for (int round = 0; round < 5 && missing; round++) {
        /* until a second passes without a reply (in the first round, once
         * the long plan is answered: the burst waits behind it) */
        double slow = getenv("SM_MEMCHECK") ? 6.0 : 1.0; /* valgrind */
        double deadline = sm_seconds_now() + 60.0 * slow, last = sm_seconds_now();
        while (missing && sm_seconds_now() < deadline && (!answered[N] || sm_seconds_now() - last < slow)) {
            if (lcm_handle_timeout(s->lcm, 50) > 0)
                last = sm_seconds_now();
            for (; seen < s->num_replies; seen++) {
                const selfmotion_joint_trajectory_t *r = &s->replies[seen];
                int64_t k = r->request_id == long_one ? N : r->request_id - 10000;
                assert_true(k >= 0 && k <= N);
                if (answered[k]++ > 0 && sent[k] == 1)
                    fail_msg("request %lld, sent once, answered twice", (long long)r->request_id);
                missing -= answered[k] == 1;
                busy += r->status == SELFMOTION_JOINT_TRAJECTORY_T_STATUS_BUSY;
                ok += r->status == SELFMOTION_JOINT_TRAJECTORY_T_STATUS_OK;
                if (r->status != SELFMOTION_JOINT_TRAJECTORY_T_STATUS_BUSY &&
                    r->status != SELFMOTION_JOINT_TRAJECTORY_T_STATUS_OK)
                    fail_msg("request %lld: status %d, %s", (long long)r->request_id, r->status, r->message);
            }
        }
        for (int i = 0; i < N && missing; i++)
            if (!answered[i]) {
                publish_request(s, &in.req, 10000 + i);
                sent[i]++;
            }
    }
    if (missing)
        fail_msg("%d requests unanswered after four resends", missing);
    if (!(busy > 0 && ok > 4))
        fail_msg("%d busy and %d ok", busy, ok);
    sm_json_request_free(&in);
    assert_int_equal(stop_daemon(s), 0);
}

/* Whether lcm-logger's log at path holds the sync message `nonce`. */
static int log_has_sync(const char *path, const char *nonce)
{
    lcm_eventlog_t *log = lcm_eventlog_create(path, "r");
    int found = 0;
    for (lcm_eventlog_event_t *ev; log && !found && (ev = lcm_eventlog_read_next_event(log));
         lcm_eventlog_free_event(ev))
        found = strcmp(ev->channel, "TEST_SYNC") == 0 && ev->datalen == (int32_t)strlen(nonce) &&
                memcmp(ev->data, nonce, strlen(nonce)) == 0;
    if (log)
        lcm_eventlog_destroy(log);
    return found;
}

/* Publishes a message of its own until lcm-logger has written it: the
 * logger is then listening, and has everything published before it. */
static void logger_sync(session *s, const char *path, const char *nonce)
{
    double end = sm_seconds_now() + (getenv("SM_MEMCHECK") ? 60.0 : 10.0);
    while (!log_has_sync(path, nonce)) {
        assert_true(sm_seconds_now() < end);
        lcm_publish(s->lcm, "TEST_SYNC", nonce, (unsigned)strlen(nonce));
        lcm_handle_timeout(s->lcm, 30);
    }
}

/* What the test itself published, as lcm-logger recorded it: "O3 P1" is
 * obstacle set utime 3, then request 1. */
static void logged_inputs(const char *path, char *out, size_t len)
{
    lcm_eventlog_t *log = lcm_eventlog_create(path, "r");
    assert_non_null(log);
    size_t n = 0;
    out[0] = '\0';
    for (lcm_eventlog_event_t *ev; (ev = lcm_eventlog_read_next_event(log)); lcm_eventlog_free_event(ev)) {
        int64_t id = -1;
        char kind = 0;
        if (strcmp(ev->channel, "SELFMOTION_OBSTACLES") == 0) {
            selfmotion_obstacle_set_t m;
            if (selfmotion_obstacle_set_t_decode(ev->data, 0, ev->datalen, &m) > 0) {
                kind = 'O', id = m.utime;
                selfmotion_obstacle_set_t_decode_cleanup(&m);
            }
        } else if (strcmp(ev->channel, "SELFMOTION_PATH") == 0) {
            selfmotion_path_request_t m;
            if (selfmotion_path_request_t_decode(ev->data, 0, ev->datalen, &m) > 0) {
                kind = 'P', id = m.request_id;
                selfmotion_path_request_t_decode_cleanup(&m);
            }
        }
        if (kind && n + 24 < len)
            n += (size_t)snprintf(out + n, len - n, "%s%c%lld", n ? " " : "", kind, (long long)id);
    }
    lcm_eventlog_destroy(log);
}

/* Traffic recorded with lcm-logger, replayed by selfmotion-plan, gives the
 * live daemon's replies (all but utime and solve_seconds).  The log is first
 * checked to hold what the test published: lcm-logger keeps LCM's default
 * queue of 30 messages and silently drops what comes while it is full, which
 * once (on CI, under valgrind, before the outbox coalesced progress) cost
 * the obstacle set published right after a burst of progress reports.
 * test_outbox_keeps_the_newest_progress guards the coalescing itself. */
static void test_log_replay(void **state)
{
    (void)state;
    session *s = start_daemon(4, NULL);
    char log_in[256], log_out[256];
    snprintf(log_in, sizeof log_in, "%s/replay-%d.lcmlog", SM_TEST_TMP, (int)getpid());
    snprintf(log_out, sizeof log_out, "%s/replay-%d.out.lcmlog", SM_TEST_TMP, (int)getpid());
    pid_t logger = fork();
    if (logger == 0) {
        prctl(PR_SET_PDEATHSIG, SIGKILL);
        execl(SM_LCM_LOGGER, SM_LCM_LOGGER, "-f", "--flush-interval=10", "-l", s->url, log_in, (char *)NULL);
        _exit(127);
    }
    logger_sync(s, log_in, "up");
    sm_json_request in;
    assert_true(load_case("paper-I-obstacles", &in));
    publish_obstacles(s, in.obstacles, in.req.num_obstacles, 3);
    publish_request(s, &in.req, 1);
    assert_non_null(wait_reply(s, 1, 10.0));
    publish_obstacles(s, NULL, 0, 4);
    publish_request(s, &in.req, 2);
    in.req.q_initial[1] = 99;
    publish_request(s, &in.req, 3);
    assert_non_null(wait_reply(s, 2, 10.0));
    assert_non_null(wait_reply(s, 3, 10.0));
    logger_sync(s, log_in, "done");
    kill(logger, SIGINT);
    waitpid(logger, NULL, 0);
    char inputs[256];
    logged_inputs(log_in, inputs, sizeof inputs);
    assert_string_equal(inputs, "O3 P1 O4 P2 P3");

    char cmd[1024];
    snprintf(cmd, sizeof cmd, "%s --lcm-log-in %s --lcm-log-out %s", SM_PLAN, log_in, log_out);
    assert_int_equal(system(cmd), 0);
    lcm_eventlog_t *log = lcm_eventlog_create(log_out, "r");
    assert_non_null(log);
    int matched = 0;
    for (lcm_eventlog_event_t *ev; (ev = lcm_eventlog_read_next_event(log)); lcm_eventlog_free_event(ev)) {
        selfmotion_joint_trajectory_t r;
        assert_true(selfmotion_joint_trajectory_t_decode(ev->data, 0, ev->datalen, &r) > 0);
        const selfmotion_joint_trajectory_t *live = wait_reply(s, r.request_id, 0.0);
        assert_non_null(live);
        selfmotion_joint_trajectory_t a = *live;
        a.utime = r.utime;
        a.solve_seconds = r.solve_seconds;
        assert_true(r.queue_seconds == 0.0 && a.queue_seconds >= 0.0); /* a log has no queue */
        a.queue_seconds = r.queue_seconds;
        int size = selfmotion_joint_trajectory_t_encoded_size(&a);
        assert_int_equal(size, selfmotion_joint_trajectory_t_encoded_size(&r));
        void *x = malloc((size_t)size), *y = malloc((size_t)size);
        selfmotion_joint_trajectory_t_encode(x, 0, size, &a);
        selfmotion_joint_trajectory_t_encode(y, 0, size, &r);
        assert_memory_equal(x, y, (size_t)size);
        free(x);
        free(y);
        selfmotion_joint_trajectory_t_decode_cleanup(&r);
        matched++;
    }
    lcm_eventlog_destroy(log);
    assert_int_equal(matched, 3);
    unlink(log_in);
    unlink(log_out);
    sm_json_request_free(&in);
    assert_int_equal(stop_daemon(s), 0);
}

/* ---- promises of docs/daemon.md, one test each ---- */

static int status_received(session *s, const void *arg)
{
    return s->status_count && s->status.requests_received >= *(const int *)arg;
}

/* Progress comes at most every 50 ms while a plan runs (by the daemon's
 * own utime), and its closing report, done, agrees with the reply: the
 * GA's last generation, its best objective to the bit (solver ga, no
 * refinement), its evaluations and violations. */
static void test_progress_spacing(void **state)
{
    (void)state;
    session *s = start_daemon(8, NULL);
    sm_json_request in;
    assert_true(load_case("paper-I-obstacles", &in));
    publish_obstacles(s, in.obstacles, in.req.num_obstacles, 1);
    make_long(&in.req, 400);
    in.req.solver = SM_SOLVER_GA;
    publish_request(s, &in.req, 31);
    const selfmotion_joint_trajectory_t *m = wait_reply(s, 31, 60.0);
    assert_non_null(m);
    assert_int_equal(m->status, SELFMOTION_JOINT_TRAJECTORY_T_STATUS_OK);
    const selfmotion_plan_progress_t *last = NULL, *prev = NULL;
    int reports = 0;
    /* the closing report went out before the reply: nothing to wait for */
    for (int i = 0; i < s->num_progress; i++) {
        const selfmotion_plan_progress_t *p = &s->progress[i];
        if (p->request_id != 31)
            continue;
        assert_null(last); /* nothing after the closing report */
        if (p->done) {
            last = p;
            continue;
        }
        if (prev && p->utime - prev->utime < 49000) /* 1 ms for the clocks' rounding */
            fail_msg("reports %lld us apart", (long long)(p->utime - prev->utime));
        prev = p;
        reports++;
    }
    assert_true(reports >= 2);
    assert_non_null(last);
    assert_int_equal(last->generation, last->generations);
    assert_int_equal(last->generations, 400);
    assert_memory_equal(&last->best_objective, &m->objective, sizeof m->objective);
    assert_int_equal(last->evaluations, m->evaluations);
    assert_int_equal(last->best_violations, m->violations);
    assert_true(last->best_feasible);
    sm_json_request_free(&in);
    assert_int_equal(stop_daemon(s), 0);
}

/* SIGTERM with two plans queued behind the one in flight: all three are
 * answered, a request sent after the signal gets nothing, and the daemon
 * exits 0. */
static void test_sigterm_answers_what_it_took(void **state)
{
    (void)state;
    static const char *const one_worker[] = {"--workers", "1", NULL};
    session *s = start_daemon(9, one_worker);
    sm_json_request in;
    assert_true(load_case("paper-I-obstacles", &in));
    publish_obstacles(s, in.obstacles, in.req.num_obstacles, 1);
    make_long(&in.req, 3000); /* some seconds: past the heartbeat below */
    publish_request(s, &in.req, 1);
    int64_t id = 1;
    assert_true(pump_until(s, is_in_flight, &id, 10.0));
    in.req.has_joint_limits = 0;
    in.req.ga.generations = 0;
    publish_request(s, &in.req, 2);
    publish_request(s, &in.req, 3);
    int three = 3;
    assert_true(pump_until(s, status_received, &three, 10.0));
    assert_int_equal(s->status.in_flight + s->status.queue_depth, 3); /* none answered yet */
    kill(s->pid, SIGTERM);
    assert_non_null(wait_reply(s, 1, 60.0)); /* long after the signal was taken */
    publish_request(s, &in.req, 4);
    assert_non_null(wait_reply(s, 2, 30.0));
    assert_non_null(wait_reply(s, 3, 30.0));
    assert_int_equal(wait_exit(s), 0);
    lcm_handle_timeout(s->lcm, 100);
    assert_int_equal(count_replies(s, 4), 0);
    assert_int_equal(count_replies(s, 1) + count_replies(s, 2) + count_replies(s, 3), 3);
    assert_true(s->status.requests_received == 3); /* its last heartbeat, as it stopped */
    sm_json_request_free(&in);
    stop_daemon(s);
}

/* With --channel-prefix the daemon hears and speaks only the prefixed
 * channels; feasible_intervals comes back over LCM as the core computes it. */
static void test_channel_prefix_and_intervals(void **state)
{
    (void)state;
    session *s = start_daemon_on(10, "ROBOT1_", NULL);
    sm_json_request in;
    sm_result res;
    assert_true(load_case("two-intervals", &in));
    in.req.feasible_intervals = 1;
    in.req.solver = SM_SOLVER_EXACT;
    publish_obstacles(s, in.obstacles, in.req.num_obstacles, 6);
    snprintf(s->prefix, sizeof s->prefix, "%s", ""); /* the unprefixed channel: nobody listens */
    publish_request(s, &in.req, 1);
    snprintf(s->prefix, sizeof s->prefix, "%s", "ROBOT1_");
    publish_request(s, &in.req, 2);
    const selfmotion_joint_trajectory_t *m = wait_reply(s, 2, 30.0);
    assert_non_null(m);
    sm_planner *pl = sm_planner_create();
    assert_int_equal(sm_planner_solve(pl, &in.req, &res), SM_OK);
    assert_same_plan(m, &res);
    assert_true(res.num_intervals >= 2); /* the case's point */
    assert_int_equal(m->num_intervals, res.num_intervals);
    assert_int_equal(m->intervals_truncated, res.intervals_truncated);
    assert_memory_equal(&m->interval_resolution, &res.interval_resolution, sizeof(double));
    for (int i = 0; i < res.num_intervals; i++) {
        assert_memory_equal(&m->feasible_intervals[i].lo, &res.intervals[i].lo, sizeof(double));
        assert_memory_equal(&m->feasible_intervals[i].hi, &res.intervals[i].hi, sizeof(double));
    }
    wait_idle(s, 1);
    assert_int_equal(count_replies(s, 1), 0);
    assert_true(s->status.requests_received == 1);
    sm_result_free(&res);
    sm_planner_destroy(pl);
    sm_json_request_free(&in);
    assert_int_equal(stop_daemon(s), 0);
}

/* The reply cache's promises, through the daemon: the same request_id
 * with other content, and a request after its obstacle set is published
 * again with the same bytes, are planned anew; under --cache 1
 * --cache-mb 0, A, then B, then A again 0.6 s later is planned anew while
 * B's retry, right behind it, comes from the cache; then A, the newest
 * reply, stays over the budget and B is gone. */
static int64_t reply_utime(session *s, int64_t id, int nth)
{
    int64_t want[2] = {id, nth};
    assert_true(pump_until(s, replies_for, want, 30.0));
    for (int i = 0, k = 0; i < s->num_replies; i++)
        if (s->replies[i].request_id == id && ++k == nth)
            return s->replies[i].utime;
    return 0;
}

static void test_cache_promises(void **state)
{
    (void)state;
    static const char *const tiny_cache[] = {"--cache", "1", "--cache-mb", "0", "--workers", "1", NULL};
    session *s = start_daemon(11, tiny_cache);
    sm_json_request in;
    assert_true(load_case("paper-I", &in));
    publish_obstacles(s, NULL, 0, 1);
    publish_request(s, &in.req, 1);
    reply_utime(s, 1, 1);
    in.req.num_samples = 51; /* the same request_id, other content */
    publish_request(s, &in.req, 1);
    reply_utime(s, 1, 2);
    assert_int_equal(s->replies[s->num_replies - 1].num_samples, 51);

    publish_obstacles(s, NULL, 0, 1); /* the same bytes again */
    publish_request(s, &in.req, 1);
    reply_utime(s, 1, 3);
    wait_idle(s, 3);
    assert_true(s->status.duplicate_requests == 0);

    in.req.num_samples = 201;
    make_long(&in.req, 300); /* A plans long enough for B's retry to come first */
    publish_request(s, &in.req, 10);
    int64_t a_first = reply_utime(s, 10, 1);
    in.req.has_joint_limits = 0;
    in.req.ga.generations = 0;
    publish_request(s, &in.req, 11);
    int64_t b_first = reply_utime(s, 11, 1);
    sleep_ms(600); /* past REPLY_AGAIN_AFTER: a retry now gets a reply */
    make_long(&in.req, 300);
    publish_request(s, &in.req, 10);
    in.req.has_joint_limits = 0;
    in.req.ga.generations = 0;
    publish_request(s, &in.req, 11);
    assert_true(reply_utime(s, 11, 2) == b_first); /* from the cache */
    assert_true(reply_utime(s, 10, 2) != a_first); /* planned anew: evicted by B */
    wait_idle(s, 7);
    assert_true(s->status.duplicate_requests == 1);
    sleep_ms(600);
    publish_request(s, &in.req, 11); /* B went when A's new reply came */
    reply_utime(s, 11, 3);
    wait_idle(s, 8);
    assert_true(s->status.duplicate_requests == 1);
    sm_json_request_free(&in);
    assert_int_equal(stop_daemon(s), 0);
}

/* A bad command line: exit code 2 and the usage, before any LCM. */
static void test_bad_flags(void **state)
{
    (void)state;
    static const char *const bad[][3] = {{"--workers", "0", NULL},   {"--queue", "x", NULL},
                                         {"--frobnicate", "1", NULL}, {"--channel-prefix", "a b", NULL},
                                         {"--cache-mb", "-1", NULL},  {"--log-level", "loud", NULL},
                                         {"--workers", NULL, NULL}};
    for (size_t k = 0; k < sizeof bad / sizeof bad[0]; k++) {
        pid_t pid = fork();
        if (pid == 0) {
            int null = open("/dev/null", O_WRONLY);
            dup2(null, 2);
            execl(SM_DAEMON, SM_DAEMON, "--lcm-url", "udpm://239.255.76.67:1?ttl=0", bad[k][0], bad[k][1],
                  (char *)NULL);
            _exit(127);
        }
        int status;
        assert_int_equal(waitpid(pid, &status, 0), pid);
        if (!WIFEXITED(status) || WEXITSTATUS(status) != 2)
            fail_msg("%s %s: exit status %d", bad[k][0], bad[k][1] ? bad[k][1] : "", status);
    }
}

int main(void)
{
    /* Its own range, below Linux's ephemeral ports (32768-60999), and
     * another under valgrind, so that daemon and daemon_memcheck never
     * share a port under ctest -j (CONTRIBUTING.md lists every range). */
    port_base = (getenv("SM_MEMCHECK") ? 20000 : 15000) + (int)(getpid() % 250) * 20;
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_shared_cases),
        cmocka_unit_test(test_bad_input_and_retries),
        cmocka_unit_test(test_sigterm_finishes_in_flight),
        cmocka_unit_test(test_retries),
        cmocka_unit_test(test_retry_flood),
        cmocka_unit_test(test_second_signal),
        cmocka_unit_test(test_burst),
        cmocka_unit_test(test_log_replay),
        cmocka_unit_test(test_progress_spacing),
        cmocka_unit_test(test_sigterm_answers_what_it_took),
        cmocka_unit_test(test_channel_prefix_and_intervals),
        cmocka_unit_test(test_cache_promises),
        cmocka_unit_test(test_bad_flags),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
