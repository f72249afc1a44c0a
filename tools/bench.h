/* selfmotion-bench: what its two files share. */
#ifndef SM_BENCH_H
#define SM_BENCH_H

#include <selfmotion/json.h>

/* The q-quantile of v[0..n) (sorts v). */
double bench_quantile(double *v, int n, double q);

/* Through daemons selfmotiond started on one private URL (a fleet sharing
 * the requests when more than one), each with the given workers. */
typedef struct {
    int daemons, workers, requests;
    double seconds, plans_per_second;
} bench_throughput;

typedef struct {
    int requests;
    double median_ms, p99_ms;                   /* request to reply */
    double plan_median_ms, plan_p99_ms;         /* the replies' own solve_seconds */
    double overhead_median_ms, overhead_p99_ms; /* each reply's latency minus its plan time */
} bench_latency;

/* requests plans of in, a few more than the workers in flight at a time:
 * plans per second from the first send to the last reply. */
int bench_daemon_throughput(const char *daemon, const sm_json_request *in, int daemons, int workers,
                            int requests, bench_throughput *out);
/* runs requests one at a time, after a few untimed ones. */
int bench_daemon_latency(const char *daemon, const sm_json_request *in, int runs, bench_latency *out);

/* The floor under a reply's latency: a hand-over from one thread to
 * another as the daemon's worker and LCM thread do it (a mutex, a byte
 * down a pipe, poll), wakes times, in microseconds. */
typedef struct {
    int wakes;
    double median_us, p99_us;
} bench_wake;

int bench_wake_floor(int wakes, bench_wake *out);

#endif
