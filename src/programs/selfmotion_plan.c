/* selfmotion-plan: plan one JSON request and print the result as JSON.
 * Exit code: 0 ok, 1 infeasible, 2 invalid input, 3 internal error, 4 the
 * request's deadline came with no feasible plan.  Or
 * replay an LCM log, or check a log's replies against a replay (the
 * usage text). */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <selfmotion/json.h>
#include <selfmotion/lcm.h>

static const char usage[] =
    "usage: selfmotion-plan [--solver ga|ga+nlopt|exact|fixed] [--a6 V] [--seed N] [--samples N]\n"
    "                       [--compact] [--check] CASE.json\n"
    "       selfmotion-plan --lcm-log-in IN --lcm-log-out OUT [--channel-prefix P]\n"
    "       selfmotion-plan --lcm-log-in IN --lcm-log-check [--tolerance REL] [--lcm-log-out OUT]\n"
    "                       [--channel-prefix P]\n"
    "CASE.json may be - for standard input; --a6 V evaluates that a6 without a\n"
    "search (solver fixed); --check validates the request and plans nothing.\n"
    "The second form answers the path requests of an LCM log (as selfmotiond\n"
    "would) into another log.  The third plans each request_id's request again\n"
    "(as last logged) and compares the reply with the one recorded for it (the\n"
    "first not STATUS_BUSY or STATUS_UNAVAILABLE against the obstacle set current\n"
    "when the request was logged, else against another set the log holds; planned\n"
    "against the set it names) in every field but utime, solve_seconds and\n"
    "queue_seconds:\n"
    "doubles to the bit (two NaNs are equal), or with --tolerance within\n"
    "|a - b| <= REL max(|a|, |b|) (0: to the bit).  It prints each difference,\n"
    "\"request ID (NAME): FIELD: RECORDED != REPLAYED\", the first 10 of a request,\n"
    "then a summary; OUT, if given, gets the replies it planned.  Requests with\n"
    "no recorded reply, only STATUS_BUSY or STATUS_UNAVAILABLE ones, only ones\n"
    "against sets the log does not hold, or whose recorded plan a deadline cut\n"
    "short, are listed as not compared and do not fail the check; a\n"
    "recorded reply that does not decode, or a check that compared nothing, fails.\n"
    "Exit code: 0 ok, 1 infeasible, 2 invalid input, 3 internal error, 4 timeout (the\n"
    "request's deadline_ms came with no feasible plan found); with\n"
    "--lcm-log-check 0 every compared reply equal, 1 a difference or nothing\n"
    "compared, 2 a bad command line or a log that cannot be read, 3 internal error.\n";

typedef struct {
    const char *path, *solver, *a6, *seed, *samples, *log_in, *log_out, *prefix, *tolerance;
    int compact, check, log_check;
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

/* Whether the log options go together; msg names the one that does not
 * (empty: the usage says it). */
static int log_options_fit(const options *opt, char *msg, size_t len)
{
    msg[0] = '\0';
    if (opt->tolerance && !opt->log_check)
        return snprintf(msg, len, "--tolerance: only with --lcm-log-check"), 0;
    if (opt->log_check && !opt->log_in)
        return snprintf(msg, len, "--lcm-log-check: needs --lcm-log-in LOG"), 0;
    if (!opt->log_in && !opt->log_out)
        return opt->path != NULL;
    /* the log's requests are planned as they are */
    return opt->log_in && (opt->log_out || opt->log_check) && !opt->path && !opt->solver && !opt->a6 &&
           !opt->seed && !opt->samples && !opt->check;
}

static int parse_args(int argc, char **argv, options *opt, char *msg, size_t len)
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
        else if (strcmp(argv[i], "--tolerance") == 0)
            dst = &opt->tolerance;
        else if (strcmp(argv[i], "--compact") == 0)
            opt->compact = 1;
        else if (strcmp(argv[i], "--check") == 0)
            opt->check = 1;
        else if (strcmp(argv[i], "--lcm-log-check") == 0)
            opt->log_check = 1;
        else if (argv[i][0] == '-' && argv[i][1] != '\0')
            return snprintf(msg, len, "%s: unknown option", argv[i]), 0;
        else if (opt->path)
            return snprintf(msg, len, "%s: one request file only", argv[i]), 0;
        else
            opt->path = argv[i];
        if (dst) {
            if (++i == argc)
                return snprintf(msg, len, "%s: needs a value", argv[i - 1]), 0;
            *dst = argv[i];
        }
    }
    return log_options_fit(opt, msg, len);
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

/* A relative tolerance: a number >= 0 (0 compares to the bit). */
static int parse_tolerance(const char *text, double *out)
{
    char *end;
    errno = 0;
    *out = text ? strtod(text, &end) : 0.0;
    return !text || (!errno && end != text && !*end && isfinite(*out) && *out >= 0.0);
}

static int check_log(const options *opt)
{
    char msg[SM_MESSAGE_LEN];
    double tolerance;
    sm_replay_check_stats st;
    if (!parse_tolerance(opt->tolerance, &tolerance)) {
        fprintf(stderr, "selfmotion-plan: --tolerance: must be a number >= 0, got '%s'\n", opt->tolerance);
        return 2;
    }
    sm_status s = sm_replay_check(opt->log_in, opt->log_out, opt->prefix ? opt->prefix : "", tolerance, stdout,
                                  &st, msg, sizeof msg);
    if (s != SM_OK) {
        fprintf(stderr, "selfmotion-plan: %s\n", msg);
        return -s;
    }
    printf("log check: %ld compared, %ld equal, %ld differ, %ld with no recorded reply, %ld recorded only BUSY "
           "or UNAVAILABLE, %ld cut short by a deadline\n",
           st.compared, st.equal, st.differ, st.no_reply, st.only_busy, st.cut_short);
    if (st.decode_errors)
        fprintf(stderr, "selfmotion-plan: %ld undecodable messages in the log\n", st.decode_errors);
    /* The daemon sent each of them: the log is damaged, or of other types. */
    if (st.reply_decode_errors)
        fprintf(stderr, "selfmotion-plan: --lcm-log-check: %ld recorded replies do not decode\n",
                st.reply_decode_errors);
    if (st.compared == 0) /* a check of nothing is no pass */
        fprintf(stderr, "selfmotion-plan: --lcm-log-check: no recorded reply to compare with\n");
    return st.differ || st.reply_decode_errors || !st.compared ? 1 : 0;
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
    if (!parse_args(argc, argv, &opt, msg, sizeof msg)) {
        if (msg[0])
            fprintf(stderr, "selfmotion-plan: %s\n", msg);
        fputs(usage, stderr);
        return 2;
    }
    if (opt.log_check)
        return check_log(&opt);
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
