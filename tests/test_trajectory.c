/* A planned trajectory against independent computations: FK of every
 * sample, joint rates against central differences of the closed-form IK,
 * unwrapping, joint limits, goal mismatch and position errors. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include <cmocka.h>

#include "sm_internal.h"
#include "support.h"

static sm_arm arm_of(const sm_request *req)
{
    sm_arm a = {req->link_length[0], req->link_length[1], req->link_length[2]};
    return a;
}

static sm_status evaluate(const sm_request *req, double a6, sm_result *res)
{
    sm_planner *pl = sm_planner_create();
    sm_status st = sm_planner_evaluate(pl, req, a6, res);
    sm_planner_destroy(pl);
    return st;
}

/* q at r from the closed-form IK alone, carried onto the labels of near. */
static void ik_at(const sm_request *req, double a6, double r, const double near[3], double q[3])
{
    const double *qi = req->q_initial, *qf = req->q_final;
    sm_theta_poly p = sm_theta_g_coeffs(a6, qi[0] + qi[1] + qi[2], qf[0] + qf[1] + qf[2]);
    sm_vec2 at;
    sm_bezier_eval(req->control_points, req->num_control_points, r, &at, NULL, NULL);
    sm_arm arm = arm_of(req);
    sm_ik(&arm, at, sm_theta_g_eval(&p, r, NULL, NULL), sin(qi[1]) < 0 ? -1 : 1, q);
    for (int j = 0; j < 3; j++)
        q[j] += SM_TWO_PI * nearbyint((near[j] - q[j]) / SM_TWO_PI);
}

/* r at time t, written out here from docs/method.md §8 rather than taken from the
 * code: t / T, or s(t / T) with s(τ) = 10τ³ − 15τ⁴ + 6τ⁵. */
static double r_at(const sm_request *req, double t)
{
    double tau = t / req->duration;
    return req->timing == SM_TIMING_LINEAR ? tau : tau * tau * tau * (10 - 15 * tau + 6 * tau * tau);
}

/* Central differences of q(t) at steps h and h/2, combined by Richardson
 * extrapolation so that the truncation error (O(h^4)) stays far below the
 * tolerance even where the jerk is large, near the ends. */
static void differences(const sm_request *req, double a6, double t, const double near[3], double dtau,
                        double qd[3], double qdd[3])
{
    double d1[2][3], d2[2][3];
    for (int k = 0; k < 2; k++) {
        double dt = dtau / (1 << k) * req->duration, up[3], mid[3], dn[3];
        ik_at(req, a6, r_at(req, t + dt), near, up);
        ik_at(req, a6, r_at(req, t), near, mid);
        ik_at(req, a6, r_at(req, t - dt), near, dn);
        for (int j = 0; j < 3; j++) {
            d1[k][j] = (up[j] - dn[j]) / (2 * dt);
            d2[k][j] = (up[j] - 2 * mid[j] + dn[j]) / (dt * dt);
        }
    }
    for (int j = 0; j < 3; j++) {
        qd[j] = (4 * d1[1][j] - d1[0][j]) / 3;
        qdd[j] = (4 * d2[1][j] - d2[0][j]) / 3;
    }
}

/* Under both timings the reported rates are the derivatives in time of
 * the reported angles, which are the IK's at r(t). */
static void test_rates_match_differences(void **state)
{
    (void)state;
    static const sm_timing timings[] = {SM_TIMING_REST_TO_REST, SM_TIMING_LINEAR};
    for (int m = 0; m < 2; m++) {
        sm_json_request in;
        sm_result res;
        assert_true(load_case("paper-I", &in));
        in.req.duration = 2.5;
        in.req.num_samples = 1001;
        in.req.timing = timings[m];
        assert_int_equal(evaluate(&in.req, 30.0, &res), SM_OK);
        assert_int_equal(res.timing, timings[m]);
        for (int i = 1; i < res.num_samples - 1; i += 7) {
            const sm_sample *s = &res.samples[i];
            double qd[3], qdd[3], q[3];
            assert_true(fabs(s->t - 2.5 * i / (res.num_samples - 1)) < 1e-14);
            assert_true(fabs(s->r - r_at(&in.req, s->t)) < 1e-14);
            differences(&in.req, 30.0, s->t, s->q, 1e-3, qd, qdd);
            ik_at(&in.req, 30.0, s->r, s->q, q);
            for (int j = 0; j < 3; j++) {
                assert_true(fabs(q[j] - s->q[j]) < 1e-10);
                assert_true(fabs(qd[j] - s->qd[j]) < 1e-7 * (1 + fabs(s->qd[j])));
                assert_true(fabs(qdd[j] - s->qdd[j]) < 1e-6 * (1 + fabs(s->qdd[j])));
            }
        }
        sm_result_free(&res);
        sm_json_request_free(&in);
    }
}

/* Rest to rest (the default): every a6's joints start and stop at rest;
 * the paper's linear timing starts paper-I at about 15 rad/s. */
static void test_rest_to_rest_starts_and_stops_at_rest(void **state)
{
    (void)state;
    sm_json_request in;
    sm_result res;
    assert_true(load_case("paper-I", &in));
    assert_int_equal(in.req.timing, SM_TIMING_REST_TO_REST);
    for (double a6 = -150.0; a6 <= 150.0; a6 += 75.0) {
        assert_true(evaluate(&in.req, a6, &res) >= SM_OK);
        const sm_sample *ends[2] = {&res.samples[0], &res.samples[res.num_samples - 1]};
        for (int e = 0; e < 2; e++)
            for (int j = 0; j < 3; j++)
                assert_true(ends[e]->qd[j] == 0.0 && ends[e]->qdd[j] == 0.0);
        sm_result_free(&res);
    }
    in.req.timing = SM_TIMING_LINEAR;
    assert_int_equal(evaluate(&in.req, 0.0, &res), SM_OK);
    assert_true(fabs(res.samples[0].qd[0]) > 10.0);
    sm_result_free(&res);
    sm_json_request_free(&in);
}

/* The most any joint's rates need of the duration (rates scale as 1/T and
 * 1/T²), its joint and limit. */
static double rates_need(const sm_request *req, const double qd[3], const double qdd[3], int *joint, unsigned *limit)
{
    double need = 0.0;
    for (int j = 0; j < 3; j++) {
        double v = req->has_velocity_limits ? fabs(qd[j]) / req->velocity_max[j] : 0.0;
        double a = req->has_acceleration_limits ? sqrt(fabs(qdd[j]) / req->acceleration_max[j]) : 0.0;
        if (v > need)
            need = v, *joint = j, *limit = SM_FLAG_VELOCITY_LIMIT;
        if (a > need)
            need = a, *joint = j, *limit = SM_FLAG_ACCEL_LIMIT;
    }
    return need;
}

/* The need at t of the motion at T = 1, by differences of the IK alone. */
static double need_by_differences(const sm_request *req, double a6, double t, const double near[3], int *joint,
                                  unsigned *limit)
{
    sm_request at = *req;
    double qd[3], qdd[3];
    at.duration = 1.0;
    differences(&at, a6, t, near, 1e-3, qd, qdd);
    return rates_need(req, qd, qdd, joint, limit);
}

/* How far the need rises above that at time t between the times lo and
 * hi, by golden section over differences of the IK: their own error,
 * smooth in t, cancels in the rise. */
static double rise_between(const sm_request *req, double a6, double t, double lo, double hi, const double near[3])
{
    const double g = 0.5 * (sqrt(5.0) - 1.0);
    int j;
    unsigned l;
    for (int k = 0; k < 60; k++) {
        double a = hi - g * (hi - lo), b = lo + g * (hi - lo);
        if (need_by_differences(req, a6, a, near, &j, &l) >= need_by_differences(req, a6, b, near, &j, &l))
            hi = b;
        else
            lo = a;
    }
    return need_by_differences(req, a6, 0.5 * (lo + hi), near, &j, &l) - need_by_differences(req, a6, t, near, &j, &l);
}

/* The duration a6's motion needs under the request's limits: a dense
 * sampling of its exact rates at T = 1, each sampled peak within 1e-6 of
 * the highest raised by how far the need rises between its neighbours,
 * which the sampling alone misses (by up to 5e-8 of it in these cases). */
static double dense_need(const sm_request *req, double a6, int *joint, unsigned *limit)
{
    sm_request d = *req;
    sm_result res;
    d.auto_duration = 0;
    d.duration = 1.0;
    d.num_samples = SM_MAX_SAMPLES;
    d.has_velocity_limits = d.has_acceleration_limits = 0;
    d.swept_checks = 0;
    assert_true(evaluate(&d, a6, &res) >= SM_OK);
    static double at[SM_MAX_SAMPLES];
    static int joints[SM_MAX_SAMPLES];
    static unsigned limits[SM_MAX_SAMPLES];
    double need = 0.0, sampled = 0.0;
    int n = res.num_samples;
    for (int i = 0; i < n; i++)
        sampled = fmax(sampled, at[i] = rates_need(req, res.samples[i].qd, res.samples[i].qdd, &joints[i], &limits[i]));
    for (int i = 0; i < n; i++) {
        int lo = i > 0 ? i - 1 : i, hi = i + 1 < n ? i + 1 : i;
        if (at[i] < sampled * (1.0 - 1e-6) || at[i] < at[lo] || at[i] < at[hi])
            continue;
        double peak = at[i] + fmax(0.0, rise_between(req, a6, res.samples[i].t, res.samples[lo].t,
                                                     res.samples[hi].t, res.samples[i].q));
        if (peak > need)
            need = peak, *joint = joints[i], *limit = limits[i];
    }
    sm_result_free(&res);
    return need;
}

/* How far past dense_need the shortest duration may lie: the search's own
 * margin over the need it finds (1e-7, docs/timing.md), and 1e-9 for
 * dense_need's error (the rise by differences moves by some 5e-10 with
 * their step).  Measured over the six cases below: 9.84e-8 to 1.0005e-7. */
#define DURATION_MARGIN (1e-7 + 1e-9)

/* At the result's duration, by differences of the IK alone at 4001 times:
 * every joint within its limits (to the differences' accuracy), and one
 * at its limit (to what 4001 times resolve), or T could be shorter. */
static void assert_at_limits(const sm_request *req, const sm_result *res)
{
    sm_request at = *req;
    double q[3], worst = 0.0;
    at.duration = res->duration;
    memcpy(q, res->samples[0].q, sizeof q);
    for (int k = 0; k <= 4000; k++) { /* the ends too: linear timing's rates peak there */
        double t = at.duration * k / 4000.0, qd[3], qdd[3];
        ik_at(&at, res->a6, r_at(&at, t), q, q);
        differences(&at, res->a6, t, q, 1e-3, qd, qdd);
        for (int j = 0; j < 3; j++) {
            if (at.has_velocity_limits)
                worst = fmax(worst, fabs(qd[j]) / at.velocity_max[j]);
            if (at.has_acceleration_limits)
                worst = fmax(worst, sqrt(fabs(qdd[j]) / at.acceleration_max[j]));
        }
    }
    print_message("  by differences at T: %.9f of the limits\n", worst);
    assert_true(worst <= 1.0 + 1e-6 && worst >= 1.0 - 1e-4);
}

/* duration "auto": the shortest T, proven for the whole motion, within
 * DURATION_MARGIN of what a dense scan finds; 0.99 T breaks a limit. */
static void test_shortest_duration(void **state)
{
    (void)state;
    static const struct {
        const char *name;
        sm_timing timing;
        int vel, acc, samples;
    } cases[] = {{"paper-I", SM_TIMING_REST_TO_REST, 1, 1, 201}, {"paper-I-obstacles", SM_TIMING_REST_TO_REST, 1, 0, 51},
                 {"paper-II", SM_TIMING_LINEAR, 0, 1, 201}, {"paper-II", SM_TIMING_REST_TO_REST, 1, 1, 21}};
    for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
        sm_json_request in;
        sm_result res, slow;
        assert_true(load_case(cases[c].name, &in));
        sm_request *req = &in.req;
        req->timing = cases[c].timing;
        req->num_samples = cases[c].samples;
        req->auto_duration = 1;
        req->duration = 123.0; /* ignored */
        req->solver = SM_SOLVER_EXACT;
        req->has_velocity_limits = cases[c].vel;
        req->has_acceleration_limits = cases[c].acc;
        double v[3] = {2.0, 3.5, 5.0}, acc[3] = {9.0, 30.0, 14.0};
        memcpy(req->velocity_max, v, sizeof v);
        memcpy(req->acceleration_max, acc, sizeof acc);
        sm_planner *pl = sm_planner_create();
        assert_int_equal(sm_planner_solve(pl, req, &res), SM_OK);
        sm_planner_destroy(pl);
        assert_true(res.checks & SM_CHECK_SWEPT_RATES);
        int joint = -1;
        unsigned limit = 0;
        double need = dense_need(req, res.a6, &joint, &limit);
        print_message("%s %s: T %.9g, dense %.9g (%.4g over; joint %d, %s)\n", cases[c].name,
                      sm_timing_name(req->timing), res.duration, need, res.duration / need - 1.0, joint,
                      limit == SM_FLAG_VELOCITY_LIMIT ? "velocity" : "acceleration");
        assert_true(res.duration >= need && res.duration <= need * (1 + DURATION_MARGIN));
        assert_int_equal(res.duration_joint, joint);
        assert_int_equal(res.duration_limit, limit);
        assert_at_limits(req, &res);
        req->auto_duration = 0;
        req->duration = 0.99 * res.duration;
        assert_int_equal(evaluate(req, res.a6, &slow), SM_INFEASIBLE);
        assert_true(slow.flags & limit);
        sm_result_free(&slow);
        sm_result_free(&res);
        sm_json_request_free(&in);
    }
}

/* Requests where a first version of the search gave a duration far too
 * short (few samples, a span whose reach it could not bound within its
 * budget: 0.79 s for 6.04) or far too long (a smooth acceleration peak
 * its budget could not close on: 2.51 s for 0.555). */
static void test_shortest_duration_hard_cases(void **state)
{
    (void)state;
    static const struct {
        sm_vec2 path[6];
        double q_initial[3], q_final[3], velocity[3], acceleration[3], a6;
        int samples, swept, velocity_limits;
        sm_solver solver;
    } cases[] = {
        {{{-15.541, 12.647}, {-20.8, 7.95}, {-20.9, 15.8}, {-24.8, 9.27}, {-22.8, 23.5}, {-24.826, 31.006}},
         {0.2845, 2.384, 0.9648}, {0.8219, 1.804, 0.8079}, {9, 18, 18}, {270, 75, 390}, 106.6, 4, 0, 1,
         SM_SOLVER_FIXED},
        {{{-40.147, -25.034}, {-29.6, -23.6}, {-33.9, -25.4}, {-40.1, 10.3}, {-43.2, 4.51}, {-25.635, 10.871}},
         {-2.037, -0.4589, -2.081}, {-2.799, -1.31, -2.363}, {0, 0, 0}, {155, 266, 333}, 0.0, 51, 1, 0,
         SM_SOLVER_EXACT},
    };
    for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
        sm_request req;
        sm_request_init(&req);
        req.num_control_points = 6;
        memcpy(req.control_points, cases[c].path, sizeof cases[c].path);
        memcpy(req.q_initial, cases[c].q_initial, sizeof req.q_initial);
        memcpy(req.q_final, cases[c].q_final, sizeof req.q_final);
        req.num_samples = cases[c].samples;
        req.swept_checks = cases[c].swept;
        req.has_velocity_limits = cases[c].velocity_limits;
        memcpy(req.velocity_max, cases[c].velocity, sizeof req.velocity_max);
        req.has_acceleration_limits = 1;
        memcpy(req.acceleration_max, cases[c].acceleration, sizeof req.acceleration_max);
        req.solver = cases[c].solver;
        req.a6 = cases[c].a6;
        req.auto_duration = 1;
        sm_planner *pl = sm_planner_create();
        sm_result res;
        assert_int_equal(sm_planner_solve(pl, &req, &res), SM_OK);
        sm_planner_destroy(pl);
        int joint;
        unsigned limit;
        double need = dense_need(&req, res.a6, &joint, &limit);
        print_message("hard case %zu: T %.9g, dense %.9g (%.4g over)\n", c, res.duration, need, res.duration / need - 1.0);
        assert_true(res.duration >= need && res.duration <= need * (1 + DURATION_MARGIN));
        assert_at_limits(&req, &res);
        sm_result_free(&res);
    }
}

/* With a fixed duration, a rate limit broken only between samples is
 * flagged by the swept checks, and missed without them. */
static void test_rate_limits_between_samples(void **state)
{
    (void)state;
    sm_json_request in;
    sm_result res;
    assert_true(load_case("paper-I", &in));
    sm_request *req = &in.req;
    req->num_samples = 11;
    req->swept_checks = 0;
    assert_int_equal(evaluate(req, 40.0, &res), SM_OK);
    double at_samples = 0.0;
    for (int i = 0; i < res.num_samples; i++)
        at_samples = fmax(at_samples, fabs(res.samples[i].qd[1]));
    sm_result_free(&res);
    req->has_velocity_limits = 1;
    req->velocity_max[0] = req->velocity_max[2] = 1e6;
    req->velocity_max[1] = 1.0;
    int joint;
    unsigned limit;
    double peak = dense_need(req, 40.0, &joint, &limit);
    print_message("joint 1: %.6g rad/s at the samples, %.6g between\n", at_samples, peak);
    assert_int_equal(joint, 1);
    assert_true(peak > 1.01 * at_samples); /* the peak lies between samples */
    req->velocity_max[1] = 0.5 * (peak + at_samples);
    assert_int_equal(evaluate(req, 40.0, &res), SM_OK);
    assert_int_equal(res.checks & SM_CHECK_SWEPT_RATES, 0);
    sm_result_free(&res);
    req->swept_checks = 1;
    assert_int_equal(evaluate(req, 40.0, &res), SM_INFEASIBLE);
    assert_true(res.checks & SM_CHECK_SWEPT_RATES);
    assert_int_equal(res.flags, SM_FLAG_VELOCITY_LIMIT);
    sm_result_free(&res);
    req->velocity_max[1] = 1.01 * peak;
    assert_int_equal(evaluate(req, 40.0, &res), SM_OK);
    sm_result_free(&res);
    sm_json_request_free(&in);
}

/* Every reachable sample is an exact pose on the path with Σq = θg, the
 * angles are continuous, and the samples are even in time. */
static void test_samples_are_poses_on_path(void **state)
{
    (void)state;
    sm_json_request in;
    sm_result res;
    assert_true(load_case("paper-II", &in));
    in.req.duration = 3.0;
    assert_int_equal(evaluate(&in.req, -50.0, &res), SM_OK);
    sm_arm arm = arm_of(&in.req);
    for (int i = 0; i < res.num_samples; i++) {
        const sm_sample *s = &res.samples[i];
        sm_vec2 end = sm_fk(&arm, s->q, NULL), want;
        sm_bezier_eval(in.req.control_points, in.req.num_control_points, s->r, &want, NULL, NULL);
        assert_true(hypot(end.x - want.x, end.y - want.y) < 1e-9);
        assert_true(fabs(s->x - want.x) < 1e-12 && fabs(s->y - want.y) < 1e-12);
        assert_true(fabs(s->q[0] + s->q[1] + s->q[2] - s->theta_g) < 1e-12);
        assert_true(fabs(s->t - 3.0 * i / (res.num_samples - 1)) < 1e-14);
        assert_true(fabs(s->r - r_at(&in.req, s->t)) < 1e-14);
        assert_true(s->position_error < 1e-9);
        if (i > 0)
            for (int j = 0; j < 3; j++)
                assert_true(fabs(s->q[j] - res.samples[i - 1].q[j]) < 0.2);
    }
    sm_result_free(&res);
    sm_json_request_free(&in);
}

/* A start pose that lies exactly on B0 is sample 0, labels included; the
 * paper's rounded ones differ by the rounding only, on their own labels
 * (q3 = 4.5393 stays near 4.5393, not -1.7439). */
static void test_start_configuration_kept(void **state)
{
    (void)state;
    sm_json_request in;
    sm_result res;
    assert_true(load_case("paper-I", &in));
    sm_arm arm = arm_of(&in.req);
    double qi[3] = {-1.6551 + SM_TWO_PI, 2.3765, -0.717367 - SM_TWO_PI};
    memcpy(in.req.q_initial, qi, sizeof qi);
    in.req.control_points[0] = sm_fk(&arm, qi, NULL);
    evaluate(&in.req, 0.0, &res);
    for (int j = 0; j < 3; j++)
        assert_true(fabs(res.samples[0].q[j] - qi[j]) < 1e-12);
    sm_result_free(&res);
    sm_json_request_free(&in);

    assert_true(load_case("paper-II-bad1", &in));
    evaluate(&in.req, 0.0, &res);
    for (int j = 0; j < 3; j++)
        assert_true(fabs(res.samples[0].q[j] - in.req.q_initial[j]) < 1e-3);
    sm_result_free(&res);
    sm_json_request_free(&in);
}

static void test_goal_mismatch_reported(void **state)
{
    (void)state;
    sm_json_request in;
    sm_result res;
    assert_true(load_case("paper-I", &in));
    sm_arm arm = arm_of(&in.req);
    /* The same goal pose, labelled one turn apart on q1 and q3. */
    in.req.q_final[0] += SM_TWO_PI;
    in.req.q_final[2] -= SM_TWO_PI;
    assert_int_equal(evaluate(&in.req, 0.0, &res), SM_OK);
    assert_int_equal(res.goal, SM_GOAL_WRAPPED);
    assert_non_null(strstr(res.message, "q_final"));
    assert_non_null(strstr(res.message, "(-1, 0, 1)"));
    sm_result_free(&res);

    /* The other elbow at Bn, with the same θf. */
    double theta_f = in.req.q_final[0] + in.req.q_final[1] + in.req.q_final[2], other[3];
    sm_ik(&arm, in.req.control_points[5], theta_f, -1, other);
    memcpy(in.req.q_final, other, sizeof other);
    assert_int_equal(evaluate(&in.req, 0.0, &res), SM_INFEASIBLE);
    assert_int_equal(res.goal, SM_GOAL_OTHER_BRANCH);
    assert_int_equal(res.flags, 0);
    assert_non_null(strstr(res.message, "other elbow branch"));
    sm_result_free(&res);
    sm_json_request_free(&in);
}

/* Joint limits flag exactly the samples whose unwrapped angle is outside
 * (checked at the samples only: test_swept covers the motion between). */
static void test_joint_limits(void **state)
{
    (void)state;
    sm_json_request in;
    sm_result free_run, limited;
    assert_true(load_case("paper-I", &in));
    in.req.swept_checks = 0;
    evaluate(&in.req, 40.0, &free_run);
    double hi = -INFINITY;
    for (int i = 0; i < free_run.num_samples; i++)
        hi = fmax(hi, free_run.samples[i].q[0]);
    in.req.has_joint_limits = 1;
    for (int j = 0; j < 3; j++) {
        in.req.joint_min[j] = -10;
        in.req.joint_max[j] = 10;
    }
    in.req.joint_max[0] = hi - 0.05;
    assert_int_equal(evaluate(&in.req, 40.0, &limited), SM_INFEASIBLE);
    int flagged = 0;
    for (int i = 0; i < limited.num_samples; i++) {
        int outside = free_run.samples[i].q[0] > hi - 0.05;
        assert_int_equal((limited.samples[i].flags & SM_FLAG_JOINT_LIMIT) != 0, outside);
        flagged += outside;
    }
    assert_true(flagged > 0 && flagged == limited.violations);
    sm_result_free(&free_run);
    sm_result_free(&limited);
    sm_json_request_free(&in);
}

/* Where s2 is imaginary the error is the wrist's distance outside the
 * reachable annulus, computed here from P and θg alone. */
static void test_position_errors(void **state)
{
    (void)state;
    sm_json_request in;
    sm_result res;
    assert_true(load_case("paper-II-bad1", &in));
    assert_int_equal(evaluate(&in.req, 0.0, &res), SM_INFEASIBLE);
    sm_arm arm = arm_of(&in.req);
    int unreachable = 0;
    for (int i = 0; i < res.num_samples; i++) {
        const sm_sample *s = &res.samples[i];
        double wx = s->x - arm.l3 * cos(s->theta_g), wy = s->y - arm.l3 * sin(s->theta_g);
        double w = hypot(wx, wy);
        double miss = fmax(0.0, fmax(w - (arm.l1 + arm.l2), fabs(arm.l1 - arm.l2) - w));
        assert_true(fabs(s->position_error - miss) < 1e-9);
        assert_int_equal((s->flags & SM_FLAG_UNREACHABLE) != 0, miss > 0);
        if (s->flags & SM_FLAG_UNREACHABLE) {
            unreachable++;
            assert_true(isnan(s->qd[0]) && isnan(s->qdd[2]));
        }
    }
    assert_true(unreachable > 10);
    assert_true(res.flags & SM_FLAG_UNREACHABLE);
    sm_result_free(&res);
    sm_json_request_free(&in);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_rates_match_differences),
        cmocka_unit_test(test_rest_to_rest_starts_and_stops_at_rest),
        cmocka_unit_test(test_shortest_duration),
        cmocka_unit_test(test_shortest_duration_hard_cases),
        cmocka_unit_test(test_rate_limits_between_samples),
        cmocka_unit_test(test_samples_are_poses_on_path),
        cmocka_unit_test(test_start_configuration_kept),
        cmocka_unit_test(test_goal_mismatch_reported),
        cmocka_unit_test(test_joint_limits),
        cmocka_unit_test(test_position_errors),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
