/* selfmotion-plan: plan one JSON request and print the result as JSON.
 * Exit code: 0 ok, 1 infeasible, 2 invalid input, 3 internal error. */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <selfmotion/json.h>
#include <selfmotion/lcm.h>

static const char usage[] =
    "usage: selfmotion-plan [--solver ga|ga+nlopt|exact|fixed] [--a6 V] [--seed N] [--samples N]\n"
    "                       [--compact] [--check] CASE.json\n"
    "       selfmotion-plan --lcm-log-in IN --lcm-log-out OUT [--channel-prefix P]\n"
    "CASE.json may be - for standard input; --a6 V evaluates that a6 without a\n"
    "search (solver fixed); --check validates the request and plans nothing.  The second form answers the path requests of an LCM\n"
    "log (as selfmotiond would) into another log.\n"
    "Exit code: 0 ok, 1 infeasible, 2 invalid input, 3 internal error.\n";

typedef struct {
    const char *path, *solver, *a6, *seed, *samples, *log_in, *log_out, *prefix;
    int compact, check;
} options;

/* Prints a result that has no trajectory (invalid or internal) and returns
 * the exit code. */
static int fail(sm_status status, const char *name, const char *message)
{
    sm_result res;
    memset(&res, 0, sizeof res);
    res.status = status;
    snprintf(res.message, sizeof res.message, "%s", message);
    char *text = sm_json_write_result(&res, name, 0);
    if (text)
        puts(text);
    free(text);
    fprintf(stderr, "selfmotion-plan: %s\n", message);
    return status < 0 ? -status : status;
}

static int parse_args(int argc, char **argv, options *opt)
{
    memset(opt, 0, sizeof *opt);
    for (int i = 1; i < argc; i++) {
        const char **dst = NULL;
        if (strcmp(argv[i], "--solver") == 0)
            dst = &opt->solver;
        else if (strcmp(argv[i], "--a6") == 0)
            dst = &opt->a6;
        else if (strcmp(argv[i], "--seed") == 0)
            dst = &opt->seed;
        else if (strcmp(argv[i], "--samples") == 0)
            dst = &opt->samples;
        else if (strcmp(argv[i], "--lcm-log-in") == 0)
            dst = &opt->log_in;
        else if (strcmp(argv[i], "--lcm-log-out") == 0)
            dst = &opt->log_out;
        else if (strcmp(argv[i], "--channel-prefix") == 0)
            dst = &opt->prefix;
        else if (strcmp(argv[i], "--compact") == 0)
            opt->compact = 1;
        else if (strcmp(argv[i], "--check") == 0)
            opt->check = 1;
        else if (argv[i][0] == '-' && argv[i][1] != '\0')
            return 0;
        else if (opt->path)
            return 0;
        else
            opt->path = argv[i];
        if (dst) {
            if (++i == argc)
                return 0;
            *dst = argv[i];
        }
    }
    if (opt->log_in || opt->log_out) /* the log's requests are planned as they are */
        return opt->log_in && opt->log_out && !opt->path && !opt->solver && !opt->a6 && !opt->seed &&
               !opt->samples && !opt->check;
    return opt->path != NULL;
}

static int replay(const options *opt)
{
    char msg[SM_MESSAGE_LEN];
    sm_replay_stats st;
    if (!sm_replay_log(opt->log_in, opt->log_out, opt->prefix ? opt->prefix : "", &st, msg, sizeof msg)) {
        fprintf(stderr, "selfmotion-plan: %s\n", msg);
        return 2;
    }
    fprintf(stderr, "selfmotion-plan: %ld requests, %ld replies, %ld undecodable messages\n",
            st.requests, st.replies, st.decode_errors);
    return st.replies == st.requests ? 0 : 3;
}

/* Command-line overrides, checked as strictly as the file's keys. */
static int apply_overrides(const options *opt, sm_request *req, char *msg, size_t len)
{
    char *end;
    int fixed_in_file = req->solver == SM_SOLVER_FIXED;
    if (opt->solver && !sm_solver_from_name(opt->solver, &req->solver))
        return snprintf(msg, len, "--solver: must be ga, ga+nlopt, exact or fixed, got '%s'", opt->solver), 0;
    if (opt->a6) {
        errno = 0;
        double v = strtod(opt->a6, &end);
        if (errno || *end || end == opt->a6)
            return snprintf(msg, len, "--a6: must be a number, got '%s'", opt->a6), 0;
        if (opt->solver && req->solver != SM_SOLVER_FIXED)
            return snprintf(msg, len, "--a6: only with --solver fixed"), 0;
        req->solver = SM_SOLVER_FIXED;
        req->a6 = v;
    } else if (opt->solver && req->solver == SM_SOLVER_FIXED && !fixed_in_file)
        return snprintf(msg, len, "--solver fixed: needs --a6 (or a6 in the request)"), 0;
    if (opt->seed) {
        errno = 0;
        unsigned long long v = strtoull(opt->seed, &end, 10);
        if (errno || *end || opt->seed[0] == '-' || end == opt->seed)
            return snprintf(msg, len, "--seed: must be a whole number >= 0, got '%s'", opt->seed), 0;
        req->ga.seed = v;
    }
    if (opt->samples) {
        errno = 0;
        long v = strtol(opt->samples, &end, 10);
        if (errno || *end || end == opt->samples || v < 2 || v > SM_MAX_SAMPLES)
            return snprintf(msg, len, "--samples: must be 2 to %d, got '%s'", SM_MAX_SAMPLES,
                            opt->samples), 0;
        req->num_samples = (int)v;
    }
    return 1;
}

int main(int argc, char **argv)
{
    options opt;
    char msg[SM_MESSAGE_LEN];
    if (!parse_args(argc, argv, &opt)) {
        fputs(usage, stderr);
        return 2;
    }
    if (opt.log_in)
        return replay(&opt);
    char *text = sm_json_read_file(opt.path, NULL, msg, sizeof msg);
    if (!text)
        return fail(SM_INVALID, NULL, msg);

    sm_json_request in;
    sm_status st = sm_json_read_request(text, &in, msg, sizeof msg);
    free(text);
    if (st != SM_OK)
        return fail(st, NULL, msg);
    if (!apply_overrides(&opt, &in.req, msg, sizeof msg)) {
        sm_json_request_free(&in);
        return fail(SM_INVALID, in.name, msg);
    }

    if (opt.check) {
        st = sm_request_validate(&in.req, msg, sizeof msg);
        sm_json_request_free(&in);
        if (st != SM_OK)
            return fail(st, in.name, msg);
        puts("{\"status\": \"ok\", \"message\": \"valid\"}");
        return 0;
    }

    sm_planner *planner = sm_planner_create();
    sm_result res;
    if (!planner) {
        sm_json_request_free(&in);
        return fail(SM_INTERNAL, in.name, "out of memory");
    }
    st = sm_planner_solve(planner, &in.req, &res);
    char *out = sm_json_write_result(&res, in.name, opt.compact);
    if (out)
        puts(out);
    else
        st = SM_INTERNAL;
    if (st < 0 || !out)
        fprintf(stderr, "selfmotion-plan: %s\n", out ? res.message : "out of memory");
    free(out);
    sm_result_free(&res);
    sm_planner_destroy(planner);
    sm_json_request_free(&in);
    return st < 0 ? -st : st;
}
