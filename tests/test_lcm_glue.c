/* The LCM glue's decoding of what arrives from the bus: every request and
 * obstacle set encoded from the cases decodes to what was encoded, and every
 * shorter prefix of it is refused, without a leak (the sanitizer build and
 * its leak checker run this too).  A request with every field away from its
 * default, replies (two plans, and a result with every field set), a
 * progress report and a heartbeat each come back from their bytes field by
 * field, to the bit.  Two replies compare in every field but utime and
 * solve_seconds (a flipped bit anywhere else shows), doubles by bits or
 * within a tolerance.  LCM's C code puns doubles through int64_t; built
 * without -fno-strict-aliasing, the default build's glue decoded the
 * request's doubles as zeros, which the request test caught (at -O3 only
 * test_lcm_contract.py did). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <string.h>

#include "selfmotion_daemon_status_t.h"
#include "selfmotion_joint_trajectory_t.h"
#include "selfmotion_plan_progress_t.h"
#include <selfmotion/lcm.h>
#include "support.h"
#include "planner_fixture.h"

static const char *const cases[] = {"paper-I", "paper-I-obstacles", "paper-II-bad1", "both-sides",
                                    "repair-self-motion"};

static void test_requests_cut_short_are_refused(void **state)
{
    (void)state;
    for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
        sm_json_request in;
        assert_true(load_case(cases[c], &in));
        in.req.solver = SM_SOLVER_FIXED; /* every field set, a6 too */
        in.req.a6 = -12.5;
        sm_lcm_bytes b;
        assert_true(sm_lcm_encode_request(77, 5, cases[c], &in.req, &b));
        static sm_lcm_path path;
        for (int k = 0; k < b.size; k++)
            assert_int_equal(sm_lcm_path_decode(b.data, k, &path), 0);
        assert_int_equal(sm_lcm_path_decode(b.data, b.size, &path), 1);
        assert_int_equal(path.request_id, 77);
        assert_string_equal(path.name, cases[c]);
        assert_string_equal(path.error, "");
        assert_int_equal(path.req.num_control_points, in.req.num_control_points);
        assert_memory_equal(path.req.control_points, in.req.control_points,
                            sizeof in.req.control_points[0] * (size_t)in.req.num_control_points);
        assert_memory_equal(path.req.q_final, in.req.q_final, sizeof in.req.q_final);
        assert_true(path.req.a6 == -12.5 && path.req.solver == SM_SOLVER_FIXED);
        assert_int_equal(path.req.swept_checks, in.req.swept_checks);
        sm_lcm_bytes_free(&b);
        sm_json_request_free(&in);
    }
}

/* Another version's request (its fingerprint not this one's) is told so,
 * by its request_id, as long as its bytes reach that far; this version's
 * other types and short packets are garbage. */
static void test_other_versions_are_named(void **state)
{
    (void)state;
    sm_json_request in;
    assert_true(load_case("paper-I", &in));
    sm_lcm_bytes b;
    assert_true(sm_lcm_encode_request(-4242, 99, "old", &in.req, &b));
    static sm_lcm_path path;
    assert_int_equal(sm_lcm_path_other_version(b.data, b.size, &path), 0); /* this version's */
    ((unsigned char *)b.data)[3] ^= 0x10;
    assert_int_equal(sm_lcm_path_decode(b.data, b.size, &path), 0);
    for (int k = 0; k < 24; k++)
        assert_int_equal(sm_lcm_path_other_version(b.data, k, &path), 0);
    assert_int_equal(sm_lcm_path_other_version(b.data, 24, &path), 1);
    assert_true(path.request_id == -4242 && path.utime == 99);
    assert_non_null(strstr(path.error, "selfmotion.path_request_t of selfmotion " SM_VERSION));
    assert_non_null(strstr(path.error, "another version"));
    sm_lcm_bytes_free(&b);

    sm_lcm_counters c = {.version = "x", .instance = "y"};
    assert_true(sm_lcm_encode_status(1, &c, &b)); /* this version's heartbeat on the wrong channel */
    assert_int_equal(sm_lcm_path_other_version(b.data, b.size, &path), 0);
    sm_lcm_bytes_free(&b);
    sm_json_request_free(&in);
}

static void test_obstacle_sets_cut_short_are_refused(void **state)
{
    (void)state;
    for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
        sm_json_request in;
        assert_true(load_case(cases[c], &in));
        sm_lcm_bytes b;
        assert_true(sm_lcm_encode_obstacles(9, in.obstacles, in.req.num_obstacles, &b));
        for (int k = 0; k < b.size; k++)
            assert_null(sm_lcm_obstacles_decode(b.data, k));
        sm_lcm_obstacles *set = sm_lcm_obstacles_decode(b.data, b.size);
        assert_non_null(set);
        assert_null(sm_lcm_obstacles_error(set));
        assert_int_equal(sm_lcm_obstacles_count(set), in.req.num_obstacles);
        assert_int_equal(sm_lcm_obstacles_utime(set), 9);
        sm_lcm_obstacles_release(set);
        sm_lcm_bytes_free(&b);
        sm_json_request_free(&in);
    }
}

/* Doubles compared as bits: NaN included, no tolerance. */
static void assert_bits(const double *a, const double *b, int n)
{
    assert_memory_equal(a, b, sizeof *a * (size_t)n);
}

static void assert_same_request(const sm_request *a, const sm_request *b)
{
    assert_bits(a->link_length, b->link_length, 3);
    assert_bits(&a->link_radius, &b->link_radius, 1);
    assert_bits(&a->clearance, &b->clearance, 1);
    assert_int_equal(a->has_joint_limits, b->has_joint_limits);
    assert_bits(a->joint_min, b->joint_min, 3);
    assert_bits(a->joint_max, b->joint_max, 3);
    assert_int_equal(a->has_velocity_limits, b->has_velocity_limits);
    assert_bits(a->velocity_max, b->velocity_max, 3);
    assert_int_equal(a->has_acceleration_limits, b->has_acceleration_limits);
    assert_bits(a->acceleration_max, b->acceleration_max, 3);
    assert_int_equal(a->swept_checks, b->swept_checks);
    assert_int_equal(a->path_kind, b->path_kind);
    assert_int_equal(a->num_control_points, b->num_control_points);
    assert_bits(&a->control_points[0].x, &b->control_points[0].x, 2 * a->num_control_points);
    assert_int_equal(a->num_waypoints, b->num_waypoints);
    assert_bits(&a->waypoints[0].x, &b->waypoints[0].x, 2 * a->num_waypoints);
    assert_bits(a->q_initial, b->q_initial, 3);
    assert_bits(a->q_final, b->q_final, 3);
    assert_bits(&a->pose_tolerance, &b->pose_tolerance, 1);
    assert_int_equal(a->num_samples, b->num_samples);
    assert_bits(&a->duration, &b->duration, 1);
    assert_int_equal(a->auto_duration, b->auto_duration);
    assert_int_equal(a->timing, b->timing);
    assert_int_equal(a->solver, b->solver);
    assert_bits(&a->a6, &b->a6, 1);
    assert_int_equal(a->ga.population, b->ga.population);
    assert_int_equal(a->ga.generations, b->ga.generations);
    assert_bits(&a->ga.selection_rate, &b->ga.selection_rate, 1);
    assert_bits(&a->ga.mutation_rate, &b->ga.mutation_rate, 1);
    assert_bits(&a->ga.a6_min, &b->ga.a6_min, 1);
    assert_bits(&a->ga.a6_max, &b->ga.a6_max, 1);
    assert_int_equal(a->ga.seed, b->ga.seed);
    assert_bits(&a->scan_resolution, &b->scan_resolution, 1);
    assert_int_equal(a->feasible_intervals, b->feasible_intervals);
    assert_int_equal(a->repair, b->repair);
    assert_int_equal(a->deadline_ms, b->deadline_ms);
}

/* every-field.json sets every field but these (its swept_checks is 0,
 * off, which is not the default); none is at its default then. */
static void every_field(sm_json_request *in)
{
    assert_true(load_case("every-field", in));
    in->req.solver = SM_SOLVER_FIXED;
    in->req.a6 = -140.25;
    in->req.repair = 1;
    assert_int_equal(in->req.swept_checks, 0);
    assert_int_equal(in->req.deadline_ms, 600000);
    assert_true(in->req.feasible_intervals && in->req.has_joint_limits && in->req.has_velocity_limits &&
                in->req.has_acceleration_limits);
}

static void test_request_keeps_every_field(void **state)
{
    (void)state;
    sm_json_request in;
    every_field(&in);
    sm_lcm_bytes b, again;
    assert_true(sm_lcm_encode_request(4242, 99, "every-field", &in.req, &b));
    static sm_lcm_path path;
    assert_int_equal(sm_lcm_path_decode(b.data, b.size, &path), 1);
    assert_string_equal(path.error, "");
    assert_int_equal(path.request_id, 4242);
    assert_int_equal(path.utime, 99);
    assert_string_equal(path.name, "every-field");
    assert_same_request(&path.req, &in.req);
    /* And what the list above might miss: the decoded request encodes to the
     * very bytes it came from. */
    assert_true(sm_lcm_encode_request(4242, 99, path.name, &path.req, &again));
    assert_int_equal(again.size, b.size);
    assert_memory_equal(again.data, b.data, (size_t)b.size);
    sm_lcm_bytes_free(&b);
    sm_lcm_bytes_free(&again);
    sm_json_request_free(&in);
}

/* The fields every-field leaves at their defaults: a spline path through
 * 200 waypoints, the linear timing and the shortest duration. */
static void test_spline_request_keeps_every_field(void **state)
{
    (void)state;
    sm_json_request in;
    every_field(&in);
    sm_request *req = &in.req;
    req->path_kind = SM_PATH_SPLINE;
    req->num_waypoints = 200;
    for (int k = 0; k < req->num_waypoints; k++)
        req->waypoints[k] = (sm_vec2){40.0 + 0.1 * k, -10.0 + 0.05 * k * (k % 3)};
    req->timing = SM_TIMING_LINEAR;
    req->auto_duration = 1;
    sm_lcm_bytes b;
    assert_true(sm_lcm_encode_request(7, 8, "spline", req, &b));
    static sm_lcm_path path;
    for (int k = 0; k < b.size; k++) /* cut short anywhere, the waypoints too */
        assert_int_equal(sm_lcm_path_decode(b.data, k, &path), 0);
    /* A count past what the bytes hold is refused before the decoder
     * allocates for it (under ASan, an allocation of 32 GiB aborts). */
    unsigned char *bytes = b.data;
    size_t at = (size_t)b.size - 16u * (size_t)req->num_waypoints - 4u;
    unsigned char saved[4];
    memcpy(saved, bytes + at, 4);
    memcpy(bytes + at, (const unsigned char[4]){0x7f, 0xff, 0xff, 0xff}, 4);
    assert_int_equal(sm_lcm_path_decode(b.data, b.size, &path), 0);
    memcpy(bytes + at, saved, 4);
    assert_int_equal(sm_lcm_path_decode(b.data, b.size, &path), 1);
    assert_string_equal(path.error, "");
    req->num_control_points = 0; /* a spline's request carries none */
    assert_same_request(&path.req, req);
    sm_lcm_bytes_free(&b);
    sm_json_request_free(&in);
}

static void assert_same_samples(const selfmotion_trajectory_sample_t *m, const sm_sample *s, int n)
{
    for (int i = 0; i < n; i++) {
        assert_bits(&m[i].t, &s[i].t, 1);
        assert_bits(&m[i].r, &s[i].r, 1);
        assert_bits(&m[i].position.x, &s[i].x, 1);
        assert_bits(&m[i].position.y, &s[i].y, 1);
        assert_bits(&m[i].theta_g, &s[i].theta_g, 1);
        assert_bits(m[i].q, s[i].q, 3);
        assert_bits(m[i].qd, s[i].qd, 3);
        assert_bits(m[i].qdd, s[i].qdd, 3);
        assert_bits(&m[i].position_error, &s[i].position_error, 1);
        assert_int_equal(m[i].flags, s[i].flags);
    }
}

static void assert_reply_is_result(const selfmotion_joint_trajectory_t *m, const sm_result *res)
{
    assert_int_equal(m->status, res->status == SM_OK ? SM_LCM_OK : SM_LCM_INFEASIBLE);
    assert_true(res->status == SM_OK || res->status == SM_INFEASIBLE);
    assert_string_equal(m->message, res->message);
    assert_int_equal(m->flags, res->flags);
    assert_int_equal(m->violations, res->violations);
    assert_int_equal(m->checks, res->checks);
    assert_int_equal(m->goal, res->goal);
    assert_bits(&m->a6, &res->a6, 1);
    assert_bits(&m->objective, &res->objective, 1);
    assert_bits(&m->theta_g_initial, &res->theta_g_initial, 1);
    assert_bits(&m->theta_g_final, &res->theta_g_final, 1);
    assert_bits(m->q_initial, res->q_initial, 3);
    assert_bits(m->q_final, res->q_final, 3);
    assert_int_equal(m->evaluations, res->evaluations);
    assert_int_equal(m->deadline_reached, res->deadline_reached);
    assert_bits(&m->solve_seconds, &res->solve_seconds, 1);
    assert_int_equal(m->solver, res->solver);
    assert_bits(&m->duration, &res->duration, 1);
    assert_int_equal(m->timing, res->timing);
    assert_int_equal(m->duration_joint, res->duration_joint);
    assert_int_equal(m->duration_limit, res->duration_limit);
    assert_int_equal(m->num_samples, res->num_samples);
    assert_same_samples(m->samples, res->samples, res->num_samples);
    assert_int_equal(m->repaired, res->repaired);
    assert_int_equal(m->repair, res->repair);
    assert_int_equal(m->num_pre_samples, res->num_pre_samples);
    assert_same_samples(m->pre_samples, res->pre_samples, res->num_pre_samples);
    assert_int_equal(m->num_post_samples, res->num_post_samples);
    assert_same_samples(m->post_samples, res->post_samples, res->num_post_samples);
    assert_bits(&m->interval_resolution, &res->interval_resolution, 1);
    assert_int_equal(m->intervals_truncated, res->intervals_truncated);
    assert_int_equal(m->num_intervals, res->num_intervals);
    for (int i = 0; i < res->num_intervals; i++) {
        assert_bits(&m->feasible_intervals[i].lo, &res->intervals[i].lo, 1);
        assert_bits(&m->feasible_intervals[i].hi, &res->intervals[i].hi, 1);
    }
}

/* every-field's plan (the feasible band, rate checks), a repair with pre-
 * and post-samples and the band, and an infeasible plan with flagged
 * samples: every field of the reply is the result's. */
static void test_reply_keeps_every_field(void **state)
{
    (void)state;
    static const char *const names[] = {"every-field", "repair-self-motion", "paper-II-bad1"};
    for (size_t c = 0; c < 3; c++) {
        sm_json_request in;
        assert_true(load_case(names[c], &in));
        in.req.feasible_intervals = 1;
        sm_result res;
        sm_status st = sm_planner_solve(planner, &in.req, &res);
        assert_true(c == 2 ? st == SM_INFEASIBLE && res.violations > 0 : st == SM_OK && res.num_intervals > 0);
        assert_true(c != 1 || (res.num_pre_samples > 0 && res.num_post_samples > 0));
        sm_lcm_bytes b;
        assert_int_equal(sm_lcm_encode_result(31, 17, 23, &res, &b), st == SM_OK ? SM_LCM_OK : SM_LCM_INFEASIBLE);
        selfmotion_joint_trajectory_t m;
        assert_int_equal(selfmotion_joint_trajectory_t_decode(b.data, 0, b.size, &m), b.size);
        assert_true(m.request_id == 31 && m.obstacles_utime == 17 && m.utime == 23);
        assert_reply_is_result(&m, &res);
        selfmotion_joint_trajectory_t_decode_cleanup(&m);
        sm_lcm_bytes_free(&b);
        sm_result_free(&res);
        sm_json_request_free(&in);
    }
}

/* A sample whose every field is its own (k says which), NaN rates included. */
static sm_sample made_up_sample(int k)
{
    sm_sample s = {.t = 0.125 * k - 1.0, .r = 0.01 * k, .x = 3.5 + k, .y = -2.25 - k, .theta_g = 0.3 * k,
                   .q = {0.1 * k, -0.2 * k, 0.3}, .qd = {NAN, 1.5 * k, -0.0}, .qdd = {2.5, -k, 1e-300},
                   .position_error = 1e-14 * k, .flags = (unsigned)(1 + k % 127)};
    return s;
}

/* A result no plan gives (more than 64 feasible intervals, every flag). */
typedef struct {
    sm_sample samples[5], pre[2], post[3];
    sm_result res;
} made_up;

static void make_up(made_up *u)
{
    sm_sample *samples = u->samples, *pre = u->pre, *post = u->post;
    for (int k = 0; k < 5; k++)
        samples[k] = made_up_sample(k);
    for (int k = 0; k < 2; k++)
        pre[k] = made_up_sample(10 + k);
    for (int k = 0; k < 3; k++)
        post[k] = made_up_sample(20 + k);
    u->res = (sm_result){.status = SM_INFEASIBLE, .flags = 127, .checks = 63, .violations = 5, .a6 = -97.5,
                         .objective = 3.25, .theta_g_initial = 0.004, .theta_g_final = -6.2, .q_initial = {1, 2, 3},
                         .q_final = {-1, -2, -3.5}, .goal = SM_GOAL_WRAPPED, .solver = SM_SOLVER_EXACT,
                         .evaluations = 1234567, .solve_seconds = 0.0125, .duration = 2.75, .deadline_reached = 1,
                         .timing = SM_TIMING_LINEAR, .duration_joint = 2, .duration_limit = SM_FLAG_ACCEL_LIMIT,
                         .num_samples = 5, .samples = samples,
                         .num_intervals = SM_MAX_INTERVALS, .intervals_truncated = 1, .interval_resolution = 0.02,
                         .repaired = 1, .repair = SM_REPAIR_SELF_MOTION, .num_pre_samples = 2, .num_post_samples = 3,
                         .pre_samples = pre, .post_samples = post};
    snprintf(u->res.message, sizeof u->res.message, "made up: %s", "every field");
    for (int i = 0; i < SM_MAX_INTERVALS; i++)
        u->res.intervals[i] = (sm_interval){-200.0 + 3.0 * i, -199.0 + 3.0 * i};
}

/* What the encoder writes of the made-up result, field by field. */
static void test_made_up_result_keeps_every_field(void **state)
{
    (void)state;
    made_up u;
    make_up(&u);
    sm_lcm_bytes b;
    assert_int_equal(sm_lcm_encode_result(-8, 5, 6, &u.res, &b), SM_LCM_INFEASIBLE);
    selfmotion_joint_trajectory_t m;
    assert_int_equal(selfmotion_joint_trajectory_t_decode(b.data, 0, b.size, &m), b.size);
    assert_true(m.request_id == -8 && m.obstacles_utime == 5 && m.utime == 6);
    assert_reply_is_result(&m, &u.res);
    selfmotion_joint_trajectory_t_decode_cleanup(&m);
    sm_lcm_bytes_free(&b);
}

/* ---- replies compared (selfmotion-plan --lcm-log-check) ---- */

static sm_lcm_reply *decode_reply(const sm_lcm_bytes *b)
{
    sm_lcm_reply *r = sm_lcm_reply_decode(b->data, b->size, NULL);
    assert_non_null(r);
    return r;
}

/* The first byte at which two encodings differ, and the last. */
static void differing_bytes(const sm_lcm_bytes *a, const sm_lcm_bytes *b, int *first, int *last)
{
    assert_int_equal(a->size, b->size);
    const unsigned char *x = a->data, *y = b->data;
    *first = *last = -1;
    for (int i = 0; i < a->size; i++)
        if (x[i] != y[i]) {
            *last = i;
            if (*first < 0)
                *first = i;
        }
    assert_true(*first >= 0);
}

/* The made-up result with finite rates: a flipped bit of a NaN is another
 * NaN, which the comparison calls equal. */
static void finite_made_up(made_up *u)
{
    make_up(u);
    sm_sample *all[] = {u->samples, u->pre, u->post};
    int counts[] = {5, 2, 3};
    for (int p = 0; p < 3; p++)
        for (int k = 0; k < counts[p]; k++)
            all[p][k].qd[0] = 0.75 + k;
}

/* Every byte of an encoded reply, its lowest bit flipped (one ulp of a
 * double's last byte, a count one off, a boolean turned), is either refused
 * by the decoder or shows as a difference, but for the bytes of utime,
 * solve_seconds and queue_seconds, which are not compared.  So no field is
 * left out of the comparison, whatever the .lcm file grows.  queue_seconds
 * is the daemon's alone (sm_lcm_encode_result writes 0): its eight bytes
 * follow solve_seconds and the one of deadline_reached. */
static void test_every_byte_of_a_reply_is_compared(void **state)
{
    (void)state;
    made_up u;
    finite_made_up(&u);
    sm_lcm_bytes b, later, slower;
    assert_int_equal(sm_lcm_encode_result(-8, 5, 6, &u.res, &b), SM_LCM_INFEASIBLE);
    assert_int_equal(sm_lcm_encode_result(-8, 5, ~INT64_C(6), &u.res, &later), SM_LCM_INFEASIBLE);
    u.res.solve_seconds = -u.res.solve_seconds * 3.0;
    assert_int_equal(sm_lcm_encode_result(-8, 5, 6, &u.res, &slower), SM_LCM_INFEASIBLE);
    int utime_from, utime_to, solve_from, solve_to;
    differing_bytes(&b, &later, &utime_from, &utime_to);
    differing_bytes(&b, &slower, &solve_from, &solve_to);
    assert_int_equal(utime_to - utime_from, 7);
    assert_int_equal(solve_to - solve_from, 7);

    sm_lcm_reply *orig = decode_reply(&b);
    unsigned char *bytes = b.data;
    int shown = 0, refused = 0;
    for (int i = 0; i < b.size; i++) {
        bytes[i] ^= 1;
        sm_lcm_reply *flipped = sm_lcm_reply_decode(b.data, b.size, NULL);
        int queue_from = solve_to + 2;
        int ignored = (i >= utime_from && i <= utime_to) || (i >= solve_from && i <= solve_to) ||
                      (i >= queue_from && i < queue_from + 8);
        if (ignored)
            assert_non_null(flipped);
        if (flipped) {
            long n = sm_lcm_reply_compare(orig, flipped, 0.0, NULL, 0);
            if (ignored ? n != 0 : n == 0)
                fail_msg("byte %d of %d flipped: %ld differences", i, b.size, n);
            shown += n > 0;
        }
        refused += flipped == NULL;
        sm_lcm_reply_free(flipped);
        bytes[i] ^= 1;
    }
    /* refused: the fingerprint, and counts that no longer fit */
    assert_true(refused >= 8 && shown > b.size - 64);
    sm_lcm_reply_free(orig);
    sm_lcm_bytes_free(&b);
    sm_lcm_bytes_free(&later);
    sm_lcm_bytes_free(&slower);
}

/* As requests and obstacle sets are: cut short anywhere, or a count past
 * what the bytes hold, is refused before the decoder allocates for it. */
static void test_replies_cut_short_are_refused(void **state)
{
    (void)state;
    made_up u;
    make_up(&u);
    sm_lcm_bytes b;
    sm_lcm_reply_info info;
    sm_lcm_encode_result(-8, 5, 6, &u.res, &b);
    for (int k = 0; k < b.size; k++)
        assert_null(sm_lcm_reply_decode(b.data, k, &info));
    unsigned char *bytes = b.data;
    size_t at = (size_t)b.size - 16u * SM_MAX_INTERVALS - 4u; /* num_intervals */
    memcpy(bytes + at, (const unsigned char[4]){0x7f, 0xff, 0xff, 0xff}, 4);
    assert_null(sm_lcm_reply_decode(b.data, b.size, &info));
    sm_lcm_bytes_free(&b);
    sm_lcm_encode_bare_reply(12, 34, 56, SM_LCM_BUSY, "busy", &b);
    sm_lcm_reply *r = sm_lcm_reply_decode(b.data, b.size, &info);
    assert_non_null(r);
    assert_true(info.request_id == 12 && info.obstacles_utime == 34 && info.status == SM_LCM_BUSY);
    sm_lcm_reply_free(r);
    sm_lcm_bytes_free(&b);
}

static long compare_results(const sm_result *a, const sm_result *b, double tolerance, sm_lcm_difference *d,
                            int max)
{
    sm_lcm_bytes x, y;
    sm_lcm_encode_result(1, 2, 3, a, &x);
    sm_lcm_encode_result(1, 2, 4, b, &y);
    sm_lcm_reply *p = decode_reply(&x), *q = decode_reply(&y);
    long n = sm_lcm_reply_compare(p, q, tolerance, d, max);
    sm_lcm_reply_free(p);
    sm_lcm_reply_free(q);
    sm_lcm_bytes_free(&x);
    sm_lcm_bytes_free(&y);
    return n;
}

static double bits_to_double(uint64_t bits)
{
    double v;
    memcpy(&v, &bits, sizeof v);
    return v;
}

/* Bit for bit: -0 is not 0, two NaNs are equal whatever their payloads;
 * with a tolerance |a - b| <= tol max(|a|, |b|), infinities only equal
 * themselves, and an integer is still exact.  The values read back to the
 * doubles they name. */
static void test_doubles_compare_by_bits_or_tolerance(void **state)
{
    (void)state;
    made_up u, v;
    finite_made_up(&u);
    finite_made_up(&v);
    sm_lcm_difference d[4];
    assert_int_equal(compare_results(&u.res, &v.res, 0.0, d, 4), 0);

    v.res.a6 = -0.0;
    u.res.a6 = 0.0;
    assert_int_equal(compare_results(&u.res, &v.res, 0.0, d, 4), 1);
    assert_string_equal(d[0].field, "a6");
    assert_string_equal(d[0].a, "0");
    assert_string_equal(d[0].b, "-0");
    assert_int_equal(compare_results(&u.res, &v.res, 1e-9, d, 4), 0);

    u.samples[3].qd[1] = bits_to_double(UINT64_C(0x7ff8000000000000));
    v.samples[3].qd[1] = bits_to_double(UINT64_C(0xfff8000000001234));
    assert_int_equal(compare_results(&u.res, &v.res, 1e-9, d, 4), 0);
    v.samples[3].qd[1] = 1.0;
    assert_int_equal(compare_results(&u.res, &v.res, 0.0, d, 4), 2);
    assert_string_equal(d[1].field, "samples[3].qd[1]");
    assert_string_equal(d[1].a, "nan");
    assert_int_equal(compare_results(&u.res, &v.res, 0.5, d, 4), 1);
    v.samples[3].qd[1] = u.samples[3].qd[1];

    v.post[2].q[1] = u.post[2].q[1] * (1.0 + 1e-10);
    v.res.intervals[7].hi = INFINITY;
    u.res.intervals[7].hi = 1e308;
    assert_int_equal(compare_results(&u.res, &v.res, 1e-9, d, 4), 1);
    assert_string_equal(d[0].field, "feasible_intervals[7].hi");
    assert_string_equal(d[0].b, "inf");
    assert_int_equal(compare_results(&u.res, &v.res, 1e-11, d, 4), 2);
    assert_string_equal(d[0].field, "post_samples[2].q[1]");
    assert_true(strtod(d[0].a, NULL) == u.post[2].q[1] && strtod(d[0].b, NULL) == v.post[2].q[1]);
    snprintf(d[1].field, sizeof d[1].field, "untouched");
    assert_int_equal(compare_results(&u.res, &v.res, 0.0, d, 1), 3); /* a6 too */
    assert_string_equal(d[0].field, "a6");
    assert_string_equal(d[1].field, "untouched");

    v.res.evaluations = u.res.evaluations + 1;
    assert_int_equal(compare_results(&u.res, &v.res, 0.5, d, 4), 2);
    assert_string_equal(d[0].field, "evaluations");
    assert_string_equal(d[1].field, "feasible_intervals[7].hi");
}

/* A count is a field, the elements are compared as far as both go, and
 * the message is text. */
static void test_counts_and_message_are_compared(void **state)
{
    (void)state;
    made_up u, v;
    finite_made_up(&u);
    finite_made_up(&v);
    sm_lcm_difference d[4];
    v.res.num_samples = 4;
    v.samples[1].flags ^= 4;
    snprintf(v.res.message, sizeof v.res.message, "made up otherwise");
    assert_int_equal(compare_results(&u.res, &v.res, 0.0, d, 4), 3);
    assert_string_equal(d[0].field, "message");
    assert_string_equal(d[0].a, "\"made up: every field\"");
    assert_string_equal(d[0].b, "\"made up otherwise\"");
    assert_string_equal(d[1].field, "num_samples");
    assert_true(strcmp(d[1].a, "5") == 0 && strcmp(d[1].b, "4") == 0);
    assert_string_equal(d[2].field, "samples[1].flags");
}

static void test_progress_and_status_keep_every_field(void **state)
{
    (void)state;
    sm_progress p = {.generation = 37, .generations = 90, .best_objective = 3.3221141607574447,
                     .best_violations = 4, .evaluations = 123456789012L};
    sm_lcm_bytes b;
    assert_true(sm_lcm_encode_progress(-5, 1234567890123456, &p, 1, &b));
    selfmotion_plan_progress_t m;
    assert_int_equal(selfmotion_plan_progress_t_decode(b.data, 0, b.size, &m), b.size);
    assert_true(m.utime == 1234567890123456 && m.request_id == -5 && m.generation == 37 && m.generations == 90);
    assert_bits(&m.best_objective, &p.best_objective, 1);
    assert_true(m.best_feasible == 0 && m.best_violations == 4 && m.evaluations == 123456789012L && m.done == 1);
    selfmotion_plan_progress_t_decode_cleanup(&m);
    sm_lcm_bytes_free(&b);

    sm_lcm_counters c = {.version = "9.8.7", .instance = "host-b:4242", .stopping = 1, .fleet_size = 19,
                         .uptime_seconds = 12.75, .requests_received = 1, .replies_sent = 2,
                         .decode_errors = 3, .invalid_requests = 4, .busy_replies = 5, .duplicate_requests = 6,
                         .joined_retries = 7, .obstacle_sets = 8, .invalid_obstacle_sets = 9, .queue_depth = 10,
                         .queue_capacity = 11, .workers = 12, .in_flight = 13, .other_version_requests = 14,
                         .unavailable_replies = 15, .timeouts = 16, .deadlines_reached = 17,
                         .requests_for_others = 18, .mean_plan_ms = 0.625, .max_plan_ms = 1.875};
    assert_true(sm_lcm_encode_status(77, &c, &b));
    selfmotion_daemon_status_t s;
    assert_int_equal(selfmotion_daemon_status_t_decode(b.data, 0, b.size, &s), b.size);
    assert_string_equal(s.version, "9.8.7");
    assert_string_equal(s.instance, "host-b:4242");
    assert_true(s.stopping == 1);
    assert_bits(&s.uptime_seconds, &c.uptime_seconds, 1);
    int64_t got[] = {s.requests_received, s.replies_sent, s.decode_errors, s.invalid_requests, s.busy_replies,
                     s.duplicate_requests, s.joined_retries, s.obstacle_sets, s.invalid_obstacle_sets,
                     s.queue_depth, s.queue_capacity, s.workers, s.in_flight, s.other_version_requests,
                     s.unavailable_replies, s.timeouts, s.deadlines_reached, s.requests_for_others,
                     s.fleet_size};
    for (int k = 0; k < 19; k++)
        assert_int_equal(got[k], k + 1);
    assert_bits(&s.mean_plan_ms, &c.mean_plan_ms, 1);
    assert_bits(&s.max_plan_ms, &c.max_plan_ms, 1);
    assert_int_equal(s.utime, 77);
    selfmotion_daemon_status_t_decode_cleanup(&s);

    /* What the fleet reads of it. */
    sm_lcm_sender from;
    assert_true(sm_lcm_status_sender(b.data, b.size, &from));
    assert_string_equal(from.instance, "host-b:4242");
    assert_true(from.workers == 12 && from.stopping == 1 && from.fleet_size == 19);
    assert_false(sm_lcm_status_sender(b.data, b.size - 1, &from));
    sm_lcm_bytes_free(&b);
}

int main(void)
{
    sm_lcm_prepare();
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_requests_cut_short_are_refused),
        cmocka_unit_test(test_other_versions_are_named),
        cmocka_unit_test(test_obstacle_sets_cut_short_are_refused),
        cmocka_unit_test(test_request_keeps_every_field),
        cmocka_unit_test(test_spline_request_keeps_every_field),
        cmocka_unit_test(test_reply_keeps_every_field),
        cmocka_unit_test(test_made_up_result_keeps_every_field),
        cmocka_unit_test(test_every_byte_of_a_reply_is_compared),
        cmocka_unit_test(test_replies_cut_short_are_refused),
        cmocka_unit_test(test_doubles_compare_by_bits_or_tolerance),
        cmocka_unit_test(test_counts_and_message_are_compared),
        cmocka_unit_test(test_progress_and_status_keep_every_field),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
