/* selfmotion-bench: plans each case repeatedly in one process and prints the
 * median (and p90) time per plan and per evaluation; with --daemon, also the
 * request-to-reply latency through a selfmotiond it starts on a private LCM
 * URL.  A benchmark, not a test: the figures depend on the machine and its
 * load.
 *
 * usage: selfmotion-bench [--runs N] [--daemon SELFMOTIOND [--latency-case CASE.json]]
 *                         [CASE.json ...]   (default: the shared cases) */
#include <dirent.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <lcm/lcm.h>

#include "sm_json.h"
#include "sm_lcm.h"

#define MAX_CASES 64

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

static int by_value(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static double quantile(double *v, int n, double q)
{
    qsort(v, (size_t)n, sizeof *v, by_value);
    return v[(int)(q * (n - 1) + 0.5)];
}

static char *slurp(const char *path)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return NULL;
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    fseek(f, 0, SEEK_SET);
    char *buf = malloc((size_t)n + 1);
    if (buf && fread(buf, 1, (size_t)n, f) == (size_t)n)
        buf[n] = '\0';
    else {
        free(buf);
        buf = NULL;
    }
    fclose(f);
    return buf;
}

static int load(const char *path, sm_json_request *in)
{
    char msg[SM_MESSAGE_LEN];
    char *text = slurp(path);
    if (!text || sm_json_read_request(text, in, msg, sizeof msg) != SM_OK) {
        fprintf(stderr, "%s: %s\n", path, text ? msg : "cannot read");
        free(text);
        return 0;
    }
    free(text);
    return 1;
}

/* In-process plan times: fills q[0] with the median and q[1] with the p99. */
static void plan_quantiles(const sm_json_request *in, int runs, sm_planner *pl, double q[2])
{
    double *ms = malloc(sizeof *ms * (size_t)runs);
    sm_result res;
    for (int k = 0; k < runs; k++) {
        double t0 = now();
        sm_planner_solve(pl, &in->req, &res);
        ms[k] = 1e3 * (now() - t0);
        sm_result_free(&res);
    }
    q[0] = quantile(ms, runs, 0.5);
    q[1] = quantile(ms, runs, 0.99);
    free(ms);
}

/* Each solver on one case: a row of medians. */
typedef struct {
    double median, p90;
    long evals;
    sm_status status;
} plan_times;

/* Times runs plans of in after one untimed warm-up. */
static plan_times time_plans(sm_json_request *in, int runs, sm_planner *pl, double *ms)
{
    plan_times t = {0, 0, 0, SM_OK};
    sm_result res;
    sm_planner_solve(pl, &in->req, &res);
    sm_result_free(&res);
    for (int k = 0; k < runs; k++) {
        double t0 = now();
        t.status = sm_planner_solve(pl, &in->req, &res);
        ms[k] = 1e3 * (now() - t0);
        t.evals = res.evaluations;
        sm_result_free(&res);
    }
    t.median = quantile(ms, runs, 0.5);
    t.p90 = quantile(ms, runs, 0.9);
    return t;
}

/* Each solver with swept checks (the default) and with samples-only
 * checks, and the ratio of their medians. */
static int bench_case(const char *path, int runs, sm_planner *pl)
{
    static const sm_solver solvers[] = {SM_SOLVER_GA, SM_SOLVER_GA_NLOPT, SM_SOLVER_EXACT};
    sm_json_request in;
    if (!load(path, &in))
        return 0;
    double *ms = malloc(sizeof *ms * (size_t)runs);
    for (size_t s = 0; s < sizeof solvers / sizeof solvers[0]; s++) {
        plan_times t[2];
        in.req.solver = solvers[s];
        for (int swept = 1; swept >= 0; swept--) {
            in.req.swept_checks = swept;
            t[swept] = time_plans(&in, runs, pl, ms);
            printf("%-20s %-9s %-8s %-10s %6d %6ld %9.3f %9.3f %9.2f %9.1f\n", in.name,
                   sm_solver_name(solvers[s]), swept ? "swept" : "samples", sm_status_name(t[swept].status),
                   in.req.num_samples, t[swept].evals, t[swept].median, t[swept].p90,
                   1e3 * t[swept].median / (double)t[swept].evals,
                   1e6 * t[swept].median / ((double)t[swept].evals * in.req.num_samples));
        }
        printf("%-20s %-9s swept/samples: %.2fx per plan, %.2fx per evaluation\n", in.name,
               sm_solver_name(solvers[s]), t[1].median / t[0].median,
               (t[1].median / (double)t[1].evals) / (t[0].median / (double)t[0].evals));
    }
    free(ms);
    sm_json_request_free(&in);
    return 1;
}

/* ---- latency through the daemon ---- */

typedef struct {
    int64_t waiting_for;
    int answered, up;
    double solve_ms;
} latency_client;

static void on_reply(const lcm_recv_buf_t *rb, const char *ch, void *user)
{
    (void)ch;
    latency_client *c = user;
    sm_lcm_reply_info info;
    if (sm_lcm_reply_peek(rb->data, (int)rb->data_size, &info) && info.request_id == c->waiting_for) {
        c->answered = 1;
        c->solve_ms = 1e3 * info.solve_seconds;
    }
}

static void on_status(const lcm_recv_buf_t *rb, const char *ch, void *user)
{
    (void)rb;
    (void)ch;
    ((latency_client *)user)->up = 1;
}

static pid_t spawn_daemon(const char *daemon, const char *url)
{
    pid_t pid = fork();
    if (pid == 0) {
        prctl(PR_SET_PDEATHSIG, SIGKILL);
        execl(daemon, daemon, "--lcm-url", url, "--log-level", "warn", (char *)NULL);
        _exit(127);
    }
    return pid;
}

static int bench_latency(const char *daemon, const char *path, int runs, sm_planner *pl)
{
    sm_json_request in;
    if (!load(path, &in))
        return 0;
    char url[128];
    snprintf(url, sizeof url, "udpm://239.255.76.67:%d?ttl=0&recv_buf_size=4194304",
             30000 + (int)(getpid() % 5000));
    latency_client c = {-1, 0, 0, 0.0};
    lcm_t *lcm = lcm_create(url);
    pid_t pid = lcm ? spawn_daemon(daemon, url) : -1;
    if (pid < 0) {
        fprintf(stderr, "cannot start %s on %s\n", daemon, url);
        return 0;
    }
    lcm_subscribe(lcm, SM_LCM_CHANNEL_TRAJECTORY, on_reply, &c);
    lcm_subscribe(lcm, SM_LCM_CHANNEL_STATUS, on_status, &c);
    for (double end = now() + 10; !c.up && now() < end;)
        lcm_handle_timeout(lcm, 50);
    sm_lcm_bytes obs, req;
    sm_lcm_encode_obstacles(1, in.obstacles, in.req.num_obstacles, &obs);
    lcm_publish(lcm, SM_LCM_CHANNEL_OBSTACLES, obs.data, (unsigned)obs.size);
    sm_lcm_bytes_free(&obs);
    int warmup = 5, total = runs + warmup, got = 0;
    double *latency = malloc(sizeof(double) * (size_t)total), *solve = malloc(sizeof(double) * (size_t)total),
           *overhead = malloc(sizeof(double) * (size_t)total);
    for (int k = 0; k < total; k++) {
        sm_lcm_encode_request(k + 1, 0, in.name, &in.req, &req);
        c.waiting_for = k + 1;
        c.answered = 0;
        double t0 = now();
        lcm_publish(lcm, SM_LCM_CHANNEL_PATH, req.data, (unsigned)req.size);
        sm_lcm_bytes_free(&req);
        while (!c.answered && now() - t0 < 10)
            lcm_handle_timeout(lcm, 100);
        if (c.answered && k >= warmup) {
            latency[got] = 1e3 * (now() - t0);
            solve[got] = c.solve_ms;
            overhead[got] = latency[got] - solve[got];
            got++;
        }
    }
    double plan[2];
    plan_quantiles(&in, runs, pl, plan);
    if (got > 0) {
        printf("\nrequest-to-reply over LCM loopback (%s, %d requests, one at a time)\n", in.name, got);
        printf("  latency                   median %8.3f ms   p99 %8.3f ms\n", quantile(latency, got, 0.5),
               quantile(latency, got, 0.99));
        printf("  plan, in this process     median %8.3f ms   p99 %8.3f ms\n", plan[0], plan[1]);
        printf("  plan, in the daemon       median %8.3f ms   p99 %8.3f ms\n", quantile(solve, got, 0.5),
               quantile(solve, got, 0.99));
        printf("  latency - its plan time   median %8.3f ms   p99 %8.3f ms\n", quantile(overhead, got, 0.5),
               quantile(overhead, got, 0.99));
    }
    free(latency);
    free(solve);
    free(overhead);
    kill(pid, SIGTERM);
    waitpid(pid, NULL, 0);
    lcm_destroy(lcm);
    sm_json_request_free(&in);
    return got == runs;
}

static int list_cases(const char *dir, char paths[][512])
{
    DIR *d = opendir(dir);
    int n = 0;
    if (!d)
        return 0;
    for (struct dirent *e; (e = readdir(d)) && n < MAX_CASES;) {
        size_t len = strlen(e->d_name);
        if (len > 5 && strcmp(e->d_name + len - 5, ".json") == 0)
            snprintf(paths[n++], 512, "%s/%s", dir, e->d_name);
    }
    closedir(d);
    for (int i = 1; i < n; i++) /* sorted, so the table's order is stable */
        for (int j = i; j > 0 && strcmp(paths[j - 1], paths[j]) > 0; j--) {
            char tmp[512];
            memcpy(tmp, paths[j], 512);
            memcpy(paths[j], paths[j - 1], 512);
            memcpy(paths[j - 1], tmp, 512);
        }
    return n;
}

int main(int argc, char **argv)
{
    static char paths[MAX_CASES][512];
    int runs = 51, n = 0;
    const char *daemon = NULL, *latency_case = SM_CASES_DIR "/paper-I-obstacles.json";
    for (int i = 1; i < argc; i++) {
        if (strcmp(argv[i], "--runs") == 0 && i + 1 < argc)
            runs = atoi(argv[++i]);
        else if (strcmp(argv[i], "--daemon") == 0 && i + 1 < argc)
            daemon = argv[++i];
        else if (strcmp(argv[i], "--latency-case") == 0 && i + 1 < argc)
            latency_case = argv[++i];
        else if (n < MAX_CASES)
            snprintf(paths[n++], 512, "%s", argv[i]);
    }
    if (n == 0)
        n = list_cases(SM_CASES_DIR, paths);
    if (runs < 1 || n == 0) {
        fprintf(stderr, "usage: selfmotion-bench [--runs N] [--daemon SELFMOTIOND "
                        "[--latency-case CASE.json]] [CASE.json ...]\n");
        return 2;
    }
    sm_planner *pl = sm_planner_create();
    printf("%d runs per case and solver, medians (evals: trajectory evaluations per plan)\n", runs);
    printf("%-20s %-9s %-8s %-10s %6s %6s %9s %9s %9s %9s\n", "case", "solver", "checks", "status", "samp", "evals",
           "ms/plan", "p90 ms", "us/eval", "ns/samp");
    int ok = 1;
    for (int i = 0; i < n; i++)
        ok &= bench_case(paths[i], runs, pl);
    if (daemon)
        ok &= bench_latency(daemon, latency_case, 4 * runs, pl);
    sm_planner_destroy(pl);
    return ok ? 0 : 1;
}
