/* Deadlines and stops: a plan that would take seconds, given 50 ms, is
 * answered within 50 ms and one evaluation of its answer, with the best
 * plan found by then, checked as any other; an infeasible best is
 * SM_TIMEOUT; a deadline that does not come changes nothing; and
 * sm_planner_stop from another thread ends a solve the same way. */
#include <pthread.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>
#include <time.h>

#include <cmocka.h>

#include "sm_internal.h"
#include "support.h"
#include "dense.h"
#include "planner_fixture.h"

#define DEADLINE_MS 50

/* paper-I-obstacles at 2001 samples and 1000 generations, kept off the
 * planner's map (wide joint limits bind nowhere) so that every candidate
 * costs a full evaluation: about 5 s here. */
static void slow_request(sm_json_request *in)
{
    assert_true(load_case("paper-I-obstacles", in));
    in->req.num_samples = 2001;
    in->req.ga.generations = 1000;
    /* Its first candidate is feasible: a plan however few evaluations a
     * loaded machine leaves time for before the deadline. */
    in->req.ga.seed = 11;
    in->req.feasible_intervals = 1;
    in->req.has_joint_limits = 1;
    for (int j = 0; j < 3; j++) {
        in->req.joint_min[j] = -100.0;
        in->req.joint_max[j] = 100.0;
    }
}

static int by_value(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* The solving thread's CPU time.  Other load on a shared machine preempts
 * the planner, which moves wall-clock time past a deadline with the
 * planner doing nothing; its CPU time up to the deadline is at most the
 * deadline, so the deadline and what the planner does after it bound its
 * CPU time, however loaded the machine. */
static double busy_seconds(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

/* One evaluation step: the time of planning a fixed a6, which is one
 * evaluation of the whole motion with its samples (what the answer itself
 * costs once the deadline has come). */
static double evaluation_step(const sm_request *slow, double a6)
{
    sm_request req = *slow;
    req.solver = SM_SOLVER_FIXED;
    req.a6 = a6;
    req.feasible_intervals = 0;
    req.repair = 0;
    sm_result res;
    double t0 = busy_seconds();
    sm_planner_solve(planner, &req, &res);
    double took = busy_seconds() - t0;
    sm_result_free(&res);
    return took;
}

/* Answered within the deadline and one evaluation step, as the docs say:
 * after the deadline come the rest of the candidate under way (a search
 * evaluation looks at the clock every 64 samples, so at most 64 of this
 * plan's 2001) and the answer's own evaluation, which a step (a whole
 * fixed plan: set-up, evaluation, result) exceeds.  The median of five
 * runs against the median of five steps, each step right after its run,
 * in CPU time, which other load does not stretch.  Measured: 0.82 to
 * 0.93 of a step past the deadline. */
static void test_a_slow_plan_is_answered_at_its_deadline(void **state)
{
    (void)state;
    sm_json_request in;
    slow_request(&in);
    in.req.deadline_ms = DEADLINE_MS;
    sm_result res;
    double took[5], steps[5];
    for (int run = 0; run < 5; run++) {
        if (run)
            sm_result_free(&res);
        double t0 = busy_seconds();
        assert_int_equal(sm_planner_solve(planner, &in.req, &res), SM_OK);
        took[run] = busy_seconds() - t0;
        assert_true(sm_planner_deadline_reached(planner) && !sm_planner_was_stopped(planner));
        steps[run] = evaluation_step(&in.req, res.a6);
    }
    qsort(took, 5, sizeof took[0], by_value);
    qsort(steps, 5, sizeof steps[0], by_value);
    double step = steps[2];
    print_message("deadline %d ms: answered in %.2f ms of CPU (median of 5), one evaluation step %.2f ms, "
                  "%ld evaluations of the 20000 asked for\n",
                  DEADLINE_MS, 1e3 * took[2], 1e3 * step, res.evaluations);
    assert_true(took[2] <= 1e-3 * DEADLINE_MS + step);
    assert_true(res.deadline_reached);
    assert_true(res.evaluations > 0 && res.evaluations < 20L * 1000);
    assert_non_null(strstr(res.message, "deadline reached"));
    /* No band: one cut short would be wrong. */
    assert_int_equal(res.num_intervals, 0);
    /* The same checks as any plan: every sample clear and on the path (its
     * forward kinematics), the whole motion reachable and clear when
     * re-sampled densely. */
    assert_int_equal(res.num_samples, 2001);
    assert_int_equal(res.violations, 0);
    for (int i = 0; i < res.num_samples; i++)
        assert_int_equal(res.samples[i].flags, 0);
    assert_holds_throughout(&in.req, &res);
    sm_arm arm = {in.req.link_length[0], in.req.link_length[1], in.req.link_length[2]};
    for (int i = 0; i < res.num_samples; i++) {
        sm_vec2 p = sm_fk(&arm, res.samples[i].q, NULL), want = bernstein_point(&in.req, res.samples[i].r);
        assert_true(hypot(p.x - want.x, p.y - want.y) < 1e-9);
    }
    sm_result_free(&res);
    sm_json_request_free(&in);
}

/* Nothing feasible by the deadline: SM_TIMEOUT, the best candidate
 * described with its flags, as an infeasible result is. */
static void test_an_infeasible_best_is_a_timeout(void **state)
{
    (void)state;
    sm_json_request in;
    assert_true(load_case("paper-II-bad1", &in));
    in.req.num_samples = 2001;
    in.req.ga.generations = 1000;
    in.req.deadline_ms = 20;
    sm_result res;
    assert_int_equal(sm_planner_solve(planner, &in.req, &res), SM_TIMEOUT);
    assert_true(res.deadline_reached);
    assert_string_equal(sm_status_name(res.status), "timeout");
    assert_true(strncmp(res.message, "deadline: reached after", 23) == 0);
    assert_true(res.violations > 0 && res.num_samples == 2001);
    int flagged = 0;
    for (int i = 0; i < res.num_samples; i++)
        flagged += res.samples[i].flags != 0;
    assert_int_equal(flagged, res.violations);
    sm_result_free(&res);
    sm_json_request_free(&in);
}

/* A deadline that does not come, or a time limit, changes no bit. */
static void test_a_deadline_not_reached_changes_nothing(void **state)
{
    (void)state;
    sm_json_request in;
    assert_true(load_case("paper-I-obstacles", &in));
    in.req.feasible_intervals = 1;
    sm_result a, b;
    assert_int_equal(sm_planner_solve(planner, &in.req, &a), SM_OK);
    in.req.deadline_ms = SM_MAX_DEADLINE_MS;
    sm_planner_set_time_limit(planner, 600.0);
    assert_int_equal(sm_planner_solve(planner, &in.req, &b), SM_OK);
    sm_planner_set_time_limit(planner, 0.0);
    assert_false(a.deadline_reached || b.deadline_reached || sm_planner_deadline_reached(planner));
    assert_memory_equal(&a.a6, &b.a6, sizeof a.a6);
    assert_true(a.evaluations == b.evaluations && a.num_intervals == b.num_intervals && a.num_intervals > 0);
    assert_memory_equal(a.samples, b.samples, sizeof a.samples[0] * (size_t)a.num_samples);
    assert_string_equal(a.message, b.message);
    sm_result_free(&a);
    sm_result_free(&b);
    in.req.deadline_ms = -1;
    assert_int_equal(sm_planner_solve(planner, &in.req, &a), SM_INVALID);
    assert_true(strncmp(a.message, "deadline_ms:", 12) == 0);
    sm_result_free(&a);
    sm_json_request_free(&in);
}

/* The refinement and repair obey it too: COBYLA stops at the deadline
 * rather than finish its 200 passes over the path, and a repair tries
 * nothing more.  A plan still evaluates its answer (and a repair its
 * self-motions) in full after the deadline: a few steps. */
static void test_refinement_and_repair_stop_at_it(void **state)
{
    (void)state;
    sm_json_request in;
    slow_request(&in);
    in.req.solver = SM_SOLVER_GA_NLOPT;
    in.req.ga.generations = 8; /* the GA ends first: the deadline falls in COBYLA or after */
    in.req.feasible_intervals = 0;
    double steps[3];
    for (int k = 0; k < 3; k++)
        steps[k] = evaluation_step(&in.req, 0.0);
    qsort(steps, 3, sizeof steps[0], by_value);
    double step = steps[1];
    sm_result res;
    for (int deadline = 150; deadline <= 250; deadline += 50) {
        in.req.deadline_ms = deadline;
        double t0 = busy_seconds();
        sm_status st = sm_planner_solve(planner, &in.req, &res);
        double took = busy_seconds() - t0;
        assert_true(st == SM_OK || st == SM_TIMEOUT);
        assert_true(took <= 1e-3 * deadline + 3 * step);
        sm_result_free(&res);
    }
    sm_json_request_free(&in);

    assert_true(load_case("paper-II-bad1", &in)); /* infeasible as asked: repair runs */
    in.req.num_samples = 2001;
    in.req.repair = 1;
    in.req.ga.generations = 1000;
    in.req.deadline_ms = 100;
    step = evaluation_step(&in.req, 0.0);
    double t0 = busy_seconds();
    sm_status st = sm_planner_solve(planner, &in.req, &res);
    double took = busy_seconds() - t0;
    print_message("repair with a 100 ms deadline: answered in %.1f ms of CPU, one evaluation step %.2f ms\n", 1e3 * took,
                  1e3 * step);
    assert_true(st == SM_OK || st == SM_TIMEOUT);
    assert_true(res.deadline_reached);
    assert_true(took <= 0.1 + 6 * step); /* the answer, and a repair's two self-motions, in full */
    sm_result_free(&res);
    sm_json_request_free(&in);
}

static void *stop_soon(void *arg)
{
    struct timespec ts = {0, 30 * 1000000L};
    nanosleep(&ts, NULL);
    sm_planner_stop(arg);
    return NULL;
}

/* A stop from another thread (a daemon's drain time up) ends the solve as
 * a deadline would, and says so; the planner stays stopped. */
static void test_a_stop_from_another_thread(void **state)
{
    (void)state;
    sm_planner *pl = sm_planner_create();
    sm_json_request in;
    slow_request(&in);
    pthread_t t;
    assert_int_equal(pthread_create(&t, NULL, stop_soon, pl), 0);
    sm_result res;
    double t0 = sm_seconds_now();
    sm_status st = sm_planner_solve(pl, &in.req, &res);
    double took = sm_seconds_now() - t0;
    pthread_join(t, NULL);
    assert_true(st == SM_OK || st == SM_TIMEOUT);
    assert_true(res.deadline_reached && sm_planner_was_stopped(pl));
    assert_true(took < 1.0); /* not the seconds the plan would take */
    sm_result_free(&res);
    sm_planner_solve(pl, &in.req, &res);
    assert_true(res.deadline_reached && sm_planner_was_stopped(pl));
    sm_result_free(&res);
    sm_json_request_free(&in);
    sm_planner_destroy(pl);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_a_slow_plan_is_answered_at_its_deadline),
        cmocka_unit_test(test_an_infeasible_best_is_a_timeout),
        cmocka_unit_test(test_a_deadline_not_reached_changes_nothing),
        cmocka_unit_test(test_refinement_and_repair_stop_at_it),
        cmocka_unit_test(test_a_stop_from_another_thread),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
