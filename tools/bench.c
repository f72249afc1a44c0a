/* selfmotion-bench: plans each case repeatedly in one process and prints the
 * median (and p90) time per plan and per evaluation.  A benchmark, not a
 * test: the figures depend on the machine and its load.
 *
 * usage: selfmotion-bench [--runs N] [CASE.json ...]   (default: the shared cases) */
#include <dirent.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "sm_json.h"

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

static int bench_case(const char *path, int runs, sm_planner *pl)
{
    char msg[SM_MESSAGE_LEN];
    char *text = slurp(path);
    sm_json_request in;
    if (!text || sm_json_read_request(text, &in, msg, sizeof msg) != SM_OK) {
        fprintf(stderr, "%s: %s\n", path, text ? msg : "cannot read");
        free(text);
        return 0;
    }
    free(text);
    double *ms = malloc(sizeof *ms * (size_t)runs);
    sm_result res;
    long evals = 0;
    sm_status st = SM_OK;
    for (int k = 0; k < runs; k++) {
        double t0 = now();
        st = sm_planner_solve(pl, &in.req, &res);
        ms[k] = 1e3 * (now() - t0);
        evals = res.evaluations;
        sm_result_free(&res);
    }
    double med = quantile(ms, runs, 0.5), p90 = quantile(ms, runs, 0.9);
    printf("%-20s %-10s %6d %6ld %9.3f %9.3f %9.2f %9.1f\n", in.name, sm_status_name(st),
           in.req.num_samples, evals, med, p90, 1e3 * med / (double)evals,
           1e6 * med / ((double)evals * in.req.num_samples));
    free(ms);
    sm_json_request_free(&in);
    return 1;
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
    for (int i = 1; i < argc; i++) {
        if (strcmp(argv[i], "--runs") == 0 && i + 1 < argc)
            runs = atoi(argv[++i]);
        else if (n < MAX_CASES)
            snprintf(paths[n++], 512, "%s", argv[i]);
    }
    if (n == 0)
        n = list_cases(SM_CASES_DIR, paths);
    if (runs < 1 || n == 0) {
        fprintf(stderr, "usage: selfmotion-bench [--runs N] [CASE.json ...]\n");
        return 2;
    }
    sm_planner *pl = sm_planner_create();
    printf("solver ga, %d runs per case, medians\n", runs);
    printf("%-20s %-10s %6s %6s %9s %9s %9s %9s\n", "case", "status", "samp", "evals", "ms/plan",
           "p90 ms", "us/eval", "ns/samp");
    int ok = 1;
    for (int i = 0; i < n; i++)
        ok &= bench_case(paths[i], runs, pl);
    sm_planner_destroy(pl);
    return ok ? 0 : 1;
}
