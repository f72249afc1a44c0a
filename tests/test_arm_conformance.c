/* What every arm model must guarantee, checked through the interface
 * alone (sm_arm_model) on each arm's reference cases: a third arm added to
 * `arms` below gets every test here for free.
 * - FK∘IK: each sample's joints, through the arm's forward slot, give the
 *   sample's pose and redundancy;
 * - a ball proof holds at points inside it, and at each its check agrees
 *   with the arm's own evaluation of the samples;
 * - a blocked radius keeps its sample flagged by the arm's evaluation;
 * - exact gives the same answer with and without the map;
 * - the same request gives the same bits, on a fresh planner and a used one;
 * - bad input is refused with the field named.
 * The arms' own tests (test_trajectory, test_srs_plan and others) hold
 * each to references written apart from the core. */
#include <limits.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include <cmocka.h>

#include "sm_internal.h"
#include "support.h"
#include "planner_fixture.h"

#define MAX_CASES 8

typedef struct {
    const sm_arm_model *model;
    const char *cases_dir;
    const char *cases[MAX_CASES]; /* NULL-terminated */
    /* The request's start joints, for the tests that break them. */
    double *(*q_initial)(sm_request *req);
} arm_entry;

static double *planar_q_initial(sm_request *req) { return req->q_initial; }
static double *srs_q_initial(sm_request *req) { return req->srs.q_initial; }

static const arm_entry arms[] = {
    {&SM_PLANAR_MODEL, SM_CASES_DIR, {"paper-I", "paper-I-obstacles", "paper-II", "paper-II-bad1", NULL},
     planar_q_initial},
    {&SM_SRS_MODEL, SM_SRS_CASES_DIR, {"srs-free", "srs-elbow-obstacle", "srs-joint-limit", NULL}, srs_q_initial},
};
#define NUM_ARMS (sizeof arms / sizeof arms[0])

static void load(const arm_entry *arm, const char *name, sm_json_request *out)
{
    char path[512], msg[SM_MESSAGE_LEN];
    snprintf(path, sizeof path, "%s/%s.json", arm->cases_dir, name);
    char *text = sm_json_read_file(path, NULL, msg, sizeof msg);
    if (!text || sm_json_read_request(text, out, msg, sizeof msg) != SM_OK)
        fail_msg("%s: %s", name, msg);
    free(text);
    if (sm_arm_model_of(out->req.robot) != arm->model)
        fail_msg("%s: robot %s is not planned by the %s model", name, sm_robot_name(out->req.robot), arm->model->name);
}

/* The quaternions a and b are one rotation (q and -q are the same). */
static double rotation_gap(const double a[4], const double b[4])
{
    double minus = 0.0, plus = 0.0;
    for (int k = 0; k < 4; k++) {
        minus = fmax(minus, fabs(a[k] - b[k]));
        plus = fmax(plus, fabs(a[k] + b[k]));
    }
    return fmin(minus, plus);
}

static void test_forward_of_the_samples(void **state)
{
    (void)state;
    int samples = 0;
    for (size_t a = 0; a < NUM_ARMS; a++)
        for (int c = 0; arms[a].cases[c]; c++) {
            sm_json_request in;
            sm_result res;
            load(&arms[a], arms[a].cases[c], &in);
            sm_planner_solve(planner, &in.req, &res);
            const sm_problem *pb = sm_planner_last_problem(planner);
            assert_int_equal(res.num_joints, arms[a].model->joints);
            for (int i = 0; i < res.num_samples; i++) {
                const sm_sample *s = &res.samples[i];
                if (s->flags & (SM_FLAG_UNREACHABLE | SM_FLAG_SINGULAR))
                    continue;
                double p[3], o[4], redundancy;
                arms[a].model->forward(pb, s->q, p, o, &redundancy);
                double scale = 1.0 + fabs(s->x) + fabs(s->y) + fabs(s->z);
                if (fabs(p[0] - s->x) + fabs(p[1] - s->y) + fabs(p[2] - s->z) > 1e-9 * scale ||
                    rotation_gap(o, s->orientation) > 1e-9 || fabs(remainder(redundancy - s->theta_g, SM_TWO_PI)) > 1e-9)
                    fail_msg("%s sample %d: its joints put the flange at (%.12g, %.12g, %.12g), redundancy %.12g; "
                             "the sample says (%.12g, %.12g, %.12g), %.12g", arms[a].cases[c], i, p[0], p[1], p[2],
                             redundancy, s->x, s->y, s->z, s->theta_g);
                samples++;
            }
            sm_result_free(&res);
            sm_json_request_free(&in);
        }
    print_message("%d samples' joints put the flange where the samples say\n", samples);
    assert_true(samples > 1000);
}

/* What the arm's evaluation of the plan at a6, with the problem's own
 * checks, flags at sample i (with swept checks, a span flags its first
 * sample). */
static unsigned evaluation_flags(const sm_problem *pb, int i, double a6, sm_sample *samples)
{
    unsigned flags;
    pb->model->evaluate(pb, a6, samples, INT_MAX, &flags, pb->swept);
    return samples[i].flags;
}

/* What a search's checks must see of those: an arm with a recheck may test
 * its joint limits on wrapped angles in the search, and a plan whose
 * unwrapped angles pass one is searched again (the planner's
 * search_again). */
static unsigned searched_flags(const sm_problem *pb, unsigned flags)
{
    return pb->model->recheck ? flags & ~(unsigned)SM_FLAG_JOINT_LIMIT : flags;
}

static int check_holds(const sm_problem *pb, int c, double a6)
{
    return pb->swept ? pb->model->span_ball(pb, c, a6, 0.0) : pb->model->sample_ball(pb, c, a6, 0.0);
}

/* Each case at a few a6 of its range, with and without swept checks. */
static void test_balls_and_blocked_radii(void **state)
{
    (void)state;
    long balls = 0, agreed = 0, blocked = 0;
    sm_rng rng;
    sm_rng_seed(&rng, 20261222);
    static sm_sample samples[SM_MAX_SAMPLES];
    for (size_t a = 0; a < NUM_ARMS; a++)
        for (int c = 0; arms[a].cases[c]; c++)
            for (int swept = 0; swept < 2; swept++) {
                sm_json_request in;
                sm_result scratch;
                load(&arms[a], arms[a].cases[c], &in);
                in.req.swept_checks = swept;
                in.req.has_velocity_limits = in.req.has_acceleration_limits = in.req.auto_duration = 0;
                const sm_problem *pb = sm_planner_problem(planner, &in.req, &scratch);
                assert_non_null(pb);
                if (!pb->model->map_applies(pb)) {
                    sm_json_request_free(&in);
                    continue;
                }
                for (int t = 0; t < 6; t++) {
                    double a6 = in.req.ga.a6_min + (in.req.ga.a6_max - in.req.ga.a6_min) * sm_rng_uniform(&rng);
                    for (int k = 0; k < sm_map_check_count(pb); k++) {
                        double rho = pb->swept ? pb->model->span_radius(pb, k, a6, 50.0)
                                               : pb->model->sample_radius(pb, k, a6, 50.0);
                        for (double u = -1.0; rho > 0.0 && u <= 1.0; u += 0.5, balls++) {
                            if (!check_holds(pb, k, a6 + u * rho))
                                fail_msg("%s: check %d's ball of %.9g about %.12g fails at %.12g", arms[a].cases[c], k,
                                         rho, a6, a6 + u * rho);
                            if (!pb->swept && u == 0.0) {
                                unsigned f = searched_flags(pb, evaluation_flags(pb, k, a6, samples));
                                if (f)
                                    fail_msg("%s: check %d holds at %.12g, but the evaluation flags it 0x%x",
                                             arms[a].cases[c], k, a6, f);
                                agreed++;
                            }
                        }
                    }
                    for (int i = 0; i < pb->num_samples; i++) {
                        double rho = fmin(pb->model->sample_blocked(pb, i, a6), 400.0);
                        for (double u = -1.0; rho > 0.0 && u <= 1.0; u += 0.5, blocked++)
                            if (!evaluation_flags(pb, i, a6 + u * rho * (1.0 - 1e-12), samples))
                                fail_msg("%s: sample %d's blocked radius %.9g about %.12g is clear at %.12g",
                                         arms[a].cases[c], i, rho, a6, a6 + u * rho);
                    }
                }
                sm_json_request_free(&in);
            }
    print_message("%ld points in balls (%ld against the evaluation), %ld in blocked radii\n", balls, agreed, blocked);
    assert_true(balls > 1000 && agreed > 100 && blocked > 1000);
}

static void test_exact_with_and_without_the_map(void **state)
{
    (void)state;
    sm_planner *plain = sm_planner_create();
    sm_planner_set_map(plain, 0);
    for (size_t a = 0; a < NUM_ARMS; a++)
        for (int c = 0; arms[a].cases[c]; c++) {
            sm_json_request in;
            sm_result with, without;
            load(&arms[a], arms[a].cases[c], &in);
            in.req.solver = SM_SOLVER_EXACT;
            sm_planner_solve(planner, &in.req, &with);
            sm_planner_solve(plain, &in.req, &without);
            assert_int_equal(with.status, without.status);
            if (fabs(with.a6 - without.a6) > SM_BOUNDARY_TOL)
                fail_msg("%s: exact a6 %.12g with the map, %.12g without", arms[a].cases[c], with.a6, without.a6);
            sm_result_free(&with);
            sm_result_free(&without);
            sm_json_request_free(&in);
        }
    sm_planner_destroy(plain);
}

static void assert_same_plan(const sm_result *a, const sm_result *b)
{
    assert_int_equal(a->status, b->status);
    assert_memory_equal(&a->a6, &b->a6, sizeof a->a6);
    assert_int_equal(a->evaluations, b->evaluations);
    assert_int_equal(a->num_samples, b->num_samples);
    for (int i = 0; i < a->num_samples; i++)
        assert_memory_equal(a->samples[i].q, b->samples[i].q, sizeof a->samples[i].q);
}

/* Every solver, on a fresh planner and on the shared one after the other
 * arm's requests. */
static void test_the_same_bits(void **state)
{
    (void)state;
    const sm_solver solvers[] = {SM_SOLVER_GA, SM_SOLVER_GA_NLOPT, SM_SOLVER_EXACT};
    for (size_t a = 0; a < NUM_ARMS; a++)
        for (int c = 0; arms[a].cases[c]; c++)
            for (size_t s = 0; s < sizeof solvers / sizeof solvers[0]; s++) {
                sm_json_request in, other;
                sm_result first, again, between;
                load(&arms[a], arms[a].cases[c], &in);
                load(&arms[(a + 1) % NUM_ARMS], arms[(a + 1) % NUM_ARMS].cases[0], &other);
                in.req.solver = solvers[s];
                sm_planner *fresh = sm_planner_create();
                sm_planner_solve(fresh, &in.req, &first);
                sm_planner_solve(planner, &other.req, &between);
                sm_planner_solve(planner, &in.req, &again);
                assert_same_plan(&first, &again);
                sm_planner_destroy(fresh);
                sm_result_free(&first);
                sm_result_free(&again);
                sm_result_free(&between);
                sm_json_request_free(&in);
                sm_json_request_free(&other);
            }
}

typedef struct {
    const char *field;
    void (*apply)(const arm_entry *arm, sm_request *req);
} breakage;

static void few_samples(const arm_entry *arm, sm_request *req) { (void)arm, req->num_samples = 1; }
static void no_duration(const arm_entry *arm, sm_request *req) { (void)arm, req->auto_duration = 0, req->duration = NAN; }
static void odd_timing(const arm_entry *arm, sm_request *req) { (void)arm, req->timing = (sm_timing)7; }
static void no_resolution(const arm_entry *arm, sm_request *req) { (void)arm, req->scan_resolution = 0.0; }
static void past_deadline(const arm_entry *arm, sm_request *req) { (void)arm, req->deadline_ms = -1; }
static void lone_gene(const arm_entry *arm, sm_request *req) { (void)arm, req->ga.population = 1; }
static void nan_start(const arm_entry *arm, sm_request *req) { arm->q_initial(req)[0] = NAN; }
static void start_off_the_path(const arm_entry *arm, sm_request *req) { arm->q_initial(req)[0] += 0.3; }
static void no_such_robot(const arm_entry *arm, sm_request *req) { (void)arm, req->robot = (sm_robot)99; }

static void test_bad_input_named(void **state)
{
    (void)state;
    static const breakage breakages[] = {
        {"num_samples", few_samples},     {"duration", no_duration}, {"timing", odd_timing},
        {"scan_resolution", no_resolution}, {"deadline_ms", past_deadline}, {"ga.population", lone_gene},
        {"q_initial", nan_start},         {"q_initial", start_off_the_path}, {"robot", no_such_robot},
    };
    for (size_t a = 0; a < NUM_ARMS; a++)
        for (size_t b = 0; b < sizeof breakages / sizeof breakages[0]; b++) {
            sm_json_request in;
            sm_result res;
            load(&arms[a], arms[a].cases[0], &in);
            breakages[b].apply(&arms[a], &in.req);
            assert_int_equal(sm_planner_solve(planner, &in.req, &res), SM_INVALID);
            if (strncmp(res.message, breakages[b].field, strlen(breakages[b].field)) != 0)
                fail_msg("%s, %s broken: \"%s\"", arms[a].cases[0], breakages[b].field, res.message);
            sm_result_free(&res);
            sm_json_request_free(&in);
        }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_forward_of_the_samples),
        cmocka_unit_test(test_balls_and_blocked_radii),
        cmocka_unit_test(test_exact_with_and_without_the_map),
        cmocka_unit_test(test_the_same_bits),
        cmocka_unit_test(test_bad_input_named),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
