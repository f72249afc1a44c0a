/* The seven-joint arms' LCM glue (lcm_arm.c): an arm_path_request_t with
 * every field away from its default comes back from its bytes field by
 * field, to the bit, and encodes to the same bytes again; requests,
 * obstacle3 sets and replies cut short anywhere are refused before the
 * generated decoder allocates; a request's mistakes are named as the .lcm
 * file spells the field; a plan's arm_trajectory_t carries the core's
 * result sample by sample; and every byte of a reply but its times shows
 * in the log check's comparison. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <string.h>

#include "selfmotion_arm_path_request_t.h"
#include "selfmotion_arm_trajectory_t.h"
#include <selfmotion/lcm.h>
#include "lcm_internal.h"
#include "support.h"

static const char *const srs_cases[] = {"srs-free", "srs-elbow-obstacle", "srs-joint-limit"};

static void load_srs(const char *name, sm_json_request *out)
{
    char path[512], msg[SM_MESSAGE_LEN];
    snprintf(path, sizeof path, "%s/%s.json", SM_SRS_CASES_DIR, name);
    char *text = sm_json_read_file(path, NULL, msg, sizeof msg);
    int ok = text && sm_json_read_request(text, out, msg, sizeof msg) == SM_OK;
    if (!ok)
        fail_msg("%s: %s", name, msg);
    free(text);
}

static void assert_bits(const double *a, const double *b, int n)
{
    assert_memory_equal(a, b, sizeof *a * (size_t)n);
}

static void assert_same_arm_request(const sm_request *a, const sm_request *b)
{
    const sm_srs_request *x = &a->srs, *y = &b->srs;
    assert_int_equal(a->robot, b->robot);
    assert_bits(&x->d_bs, &y->d_bs, 1);
    assert_bits(&x->d_se, &y->d_se, 1);
    assert_bits(&x->d_ew, &y->d_ew, 1);
    assert_bits(&x->d_wf, &y->d_wf, 1);
    assert_bits(x->link_radius, y->link_radius, 4);
    assert_bits(&a->clearance, &b->clearance, 1);
    assert_int_equal(x->num_points, y->num_points);
    assert_bits(&x->points[0].x, &y->points[0].x, 3 * x->num_points);
    assert_bits(x->q_initial, y->q_initial, 7);
    assert_bits(x->q_final, y->q_final, 7);
    assert_int_equal(a->has_joint_limits, b->has_joint_limits);
    assert_bits(x->joint_min, y->joint_min, 7);
    assert_bits(x->joint_max, y->joint_max, 7);
    assert_int_equal(a->has_velocity_limits, b->has_velocity_limits);
    assert_bits(x->velocity_max, y->velocity_max, 7);
    assert_int_equal(a->has_acceleration_limits, b->has_acceleration_limits);
    assert_bits(x->acceleration_max, y->acceleration_max, 7);
    assert_int_equal(a->swept_checks, b->swept_checks);
    assert_int_equal(a->path_kind, b->path_kind);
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

/* srs-elbow-obstacle with every field away from its default: a custom
 * robot of its own lengths, limits and rates given, the GA's parameters,
 * solver "fixed" and repair (which the core refuses, not the glue). */
static void every_field(sm_json_request *in, int spline)
{
    load_srs("srs-elbow-obstacle", in);
    sm_request *r = &in->req;
    sm_srs_request *s = &r->srs;
    r->robot = SM_ROBOT_SRS;
    s->d_bs = 0.3601, s->d_se = 0.4203, s->d_ew = 0.3995, s->d_wf = 0.1257;
    for (int k = 0; k < 4; k++)
        s->link_radius[k] = 0.031 + 0.007 * k;
    r->clearance = 0.0125;
    for (int j = 0; j < 7; j++) {
        s->joint_min[j] = -2.5 + 0.01 * j, s->joint_max[j] = 2.25 - 0.02 * j;
        s->velocity_max[j] = 1.5 + 0.1 * j, s->acceleration_max[j] = 7.0 + j;
    }
    r->has_joint_limits = r->has_velocity_limits = r->has_acceleration_limits = 1;
    if (spline) {
        r->path_kind = SM_PATH_SPLINE;
        s->num_points = 40;
        for (int k = 0; k < s->num_points; k++)
            s->points[k] = (sm_vec3){-0.5 + 0.01 * k, 0.3 * sin(0.1 * k), 0.7 + 0.005 * k};
    }
    r->pose_tolerance = 0.0021;
    r->num_samples = 77;
    r->duration = 3.75;
    r->timing = SM_TIMING_LINEAR;
    r->solver = SM_SOLVER_FIXED;
    r->a6 = -36.5;
    r->repair = 1;
    r->deadline_ms = 123456;
    r->ga = (sm_ga_params){31, 57, 0.35, 0.15, -150.5, 175.25, 987654321};
    r->scan_resolution = 0.0375;
    r->feasible_intervals = 1;
    r->swept_checks = 0;
}

static void check_round_trip(int spline)
{
    sm_json_request in;
    every_field(&in, spline);
    sm_lcm_bytes b, again;
    assert_true(sm_lcm_encode_arm_request(4243, 98, "every-arm-field", &in.req, &b));
    static sm_lcm_path path;
    assert_int_equal(sm_lcm_arm_path_decode(b.data, b.size, &path), 1);
    assert_string_equal(path.error, "");
    assert_int_equal(path.family, SM_LCM_ARM);
    assert_true(path.request_id == 4243 && path.utime == 98);
    assert_string_equal(path.name, "every-arm-field");
    assert_same_arm_request(&path.req, &in.req);
    /* what the list may miss: the decoded request encodes to its own bytes */
    assert_true(sm_lcm_encode_arm_request(4243, 98, path.name, &path.req, &again));
    assert_int_equal(again.size, b.size);
    assert_memory_equal(again.data, b.data, (size_t)b.size);
    /* and the planar decoder takes none of it */
    assert_int_equal(sm_lcm_path_decode(b.data, b.size, &path), 0);
    sm_lcm_bytes_free(&b);
    sm_lcm_bytes_free(&again);
    sm_json_request_free(&in);
}

static void test_request_keeps_every_field(void **state)
{
    (void)state;
    check_round_trip(0);
    check_round_trip(1);
}

static void test_requests_and_sets_cut_short_are_refused(void **state)
{
    (void)state;
    for (size_t c = 0; c < sizeof srs_cases / sizeof *srs_cases; c++) {
        sm_json_request in;
        load_srs(srs_cases[c], &in);
        sm_lcm_bytes b, set;
        assert_true(sm_lcm_encode_arm_request(7, 5, srs_cases[c], &in.req, &b));
        assert_true(sm_lcm_encode_arm_obstacles(9, in.req.srs.obstacles, in.req.srs.num_obstacles, &set));
        static sm_lcm_path path;
        for (int k = 0; k < b.size; k++)
            assert_int_equal(sm_lcm_arm_path_decode(b.data, k, &path), 0);
        assert_int_equal(sm_lcm_arm_path_decode(b.data, b.size, &path), 1);
        assert_string_equal(path.error, "");
        for (int k = 0; k < set.size; k++)
            assert_null(sm_lcm_arm_obstacles_decode(set.data, k));
        sm_lcm_obstacles *o = sm_lcm_arm_obstacles_decode(set.data, set.size);
        assert_non_null(o);
        assert_null(sm_lcm_obstacles_error(o));
        assert_int_equal(sm_lcm_obstacles_family(o), SM_LCM_ARM);
        assert_int_equal(sm_lcm_obstacles_count(o), in.req.srs.num_obstacles);
        assert_null(sm_lcm_obstacles_decode(set.data, set.size)); /* not the planar type */
        sm_lcm_obstacles_release(o);
        sm_lcm_bytes_free(&b);
        sm_lcm_bytes_free(&set);
        sm_json_request_free(&in);
    }
}

/* Spheres, a rotated box and a hull come back as they went; a hull of
 * three points is refused with its field named. */
static void test_obstacles_keep_every_field(void **state)
{
    (void)state;
    sm_obstacle3 o[3];
    memset(o, 0, sizeof o);
    o[0] = (sm_obstacle3){.kind = SM_OBSTACLE3_SPHERE, .center = {0.1, -0.2, 0.3}, .radius = 0.05};
    o[1] = (sm_obstacle3){.kind = SM_OBSTACLE3_BOX, .center = {-0.4, 0.5, 0.6}, .half_extents = {0.1, 0.2, 0.3},
                          .rpy = {0.25, -0.5, 1.125}};
    o[2].kind = SM_OBSTACLE3_HULL;
    o[2].num_vertices = 5;
    for (int k = 0; k < 5; k++)
        o[2].vertices[k] = (sm_vec3){0.7 + 0.1 * (k & 1), 0.1 * (k >> 1), 0.2 + 0.05 * k * k};
    sm_lcm_bytes b;
    assert_true(sm_lcm_encode_arm_obstacles(-3, o, 3, &b));
    sm_lcm_obstacles *set = sm_lcm_arm_obstacles_decode(b.data, b.size);
    assert_non_null(set);
    assert_null(sm_lcm_obstacles_error(set));
    assert_int_equal(sm_lcm_obstacles_utime(set), -3);
    sm_lcm_bytes_free(&b);
    assert_int_equal(set->count, 3);
    for (int i = 0; i < 3; i++) {
        const sm_obstacle3 *a = &set->items3[i], *e = &o[i];
        assert_int_equal(a->kind, e->kind);
        assert_bits(&a->center.x, &e->center.x, 3);
        assert_bits(&a->radius, &e->radius, 1);
        assert_bits(&a->half_extents.x, &e->half_extents.x, 3);
        assert_bits(&a->rpy.x, &e->rpy.x, 3);
        assert_int_equal(a->num_vertices, e->num_vertices);
        assert_bits(&a->vertices[0].x, &e->vertices[0].x, 3 * e->num_vertices);
    }
    sm_lcm_obstacles_release(set);

    o[2].num_vertices = 3;
    assert_true(sm_lcm_encode_arm_obstacles(4, o, 3, &b));
    set = sm_lcm_arm_obstacles_decode(b.data, b.size);
    assert_non_null(set);
    assert_non_null(strstr(sm_lcm_obstacles_error(set), "obstacles[2].vertices"));
    sm_lcm_obstacles_release(set);
    sm_lcm_bytes_free(&b);
}

/* The generated message, filled from a case, for mistakes the core's
 * structs cannot hold (6 joints, an unknown robot). */
typedef struct {
    selfmotion_arm_path_request_t m;
    double joints[6][8];
    selfmotion_point3_t points[4];
} raw_request;

static void raw_from_case(const sm_json_request *in, raw_request *r, int joints)
{
    const sm_srs_request *s = &in->req.srs;
    memset(r, 0, sizeof *r);
    r->m.name = "raw";
    r->m.robot = SELFMOTION_ARM_PATH_REQUEST_T_ROBOT_IIWA14;
    r->m.num_points = s->num_points;
    r->m.points = r->points;
    for (int k = 0; k < s->num_points; k++)
        r->points[k] = (selfmotion_point3_t){s->points[k].x, s->points[k].y, s->points[k].z};
    r->m.num_joints = joints;
    double **arrays[6] = {&r->m.q_initial, &r->m.q_final, &r->m.joint_min, &r->m.joint_max, &r->m.velocity_max,
                          &r->m.acceleration_max};
    for (int a = 0; a < 6; a++)
        *arrays[a] = r->joints[a];
    for (int j = 0; j < joints && j < 7; j++)
        r->joints[0][j] = s->q_initial[j], r->joints[1][j] = s->q_final[j];
}

/* The reply sm_lcm_answer gives a raw request. */
static void answer_raw(const raw_request *r, char *message, size_t len, int *status)
{
    int size = selfmotion_arm_path_request_t_encoded_size(&r->m);
    void *buf = malloc((size_t)size);
    assert_int_equal(selfmotion_arm_path_request_t_encode(buf, 0, size, &r->m), size);
    static sm_lcm_path path;
    assert_int_equal(sm_lcm_arm_path_decode(buf, size, &path), 1);
    sm_planner *planner = sm_planner_create();
    sm_lcm_bytes reply;
    *status = sm_lcm_answer(planner, &path, NULL, 1, 0.0, &reply, NULL);
    selfmotion_arm_trajectory_t m;
    assert_int_equal(selfmotion_arm_trajectory_t_decode(reply.data, 0, reply.size, &m), reply.size);
    snprintf(message, len, "%s", m.message);
    assert_int_equal(m.status, *status);
    selfmotion_arm_trajectory_t_decode_cleanup(&m);
    sm_lcm_bytes_free(&reply);
    sm_planner_destroy(planner);
    free(buf);
}

static void expect_invalid(const raw_request *r, const char *field)
{
    char message[SM_MESSAGE_LEN];
    int status;
    answer_raw(r, message, sizeof message, &status);
    assert_int_equal(status, SM_LCM_INVALID);
    if (strncmp(message, field, strlen(field)) != 0)
        fail_msg("expected a message naming %s, got: %s", field, message);
}

static void test_mistakes_are_named_as_the_type_spells_them(void **state)
{
    (void)state;
    sm_json_request in;
    load_srs("srs-free", &in);
    raw_request r;
    char message[SM_MESSAGE_LEN];
    int status;
    raw_from_case(&in, &r, 7);
    r.m.solver = SELFMOTION_ARM_PATH_REQUEST_T_SOLVER_EXACT;
    answer_raw(&r, message, sizeof message, &status); /* the raw request itself is fine */
    assert_int_equal(status, SM_LCM_OK);
    for (int joints = 6; joints <= 8; joints += 2) {
        raw_from_case(&in, &r, joints);
        expect_invalid(&r, "num_joints: robot iiwa14 has 7 joints, got");
    }
    raw_from_case(&in, &r, 7);
    r.m.robot = 9;
    expect_invalid(&r, "robot:");
    raw_from_case(&in, &r, 7);
    r.m.link_length[1] = 0.4;
    expect_invalid(&r, "link_length:");
    raw_from_case(&in, &r, 7);
    r.m.robot = SELFMOTION_ARM_PATH_REQUEST_T_ROBOT_SRS;
    r.m.link_length[0] = 0.36, r.m.link_length[2] = 0.4, r.m.link_length[3] = 0.126;
    expect_invalid(&r, "link_length[1]:"); /* d_se 0 */
    raw_from_case(&in, &r, 7);
    r.m.link_radius[2] = -0.01;
    expect_invalid(&r, "link_radius[2]:");
    raw_from_case(&in, &r, 7);
    r.m.joint_limits = SELFMOTION_ARM_PATH_REQUEST_T_JOINT_LIMITS_GIVEN;
    for (int j = 0; j < 7; j++)
        r.joints[2][j] = -1.0, r.joints[3][j] = 1.0;
    r.joints[3][4] = -2.0;
    expect_invalid(&r, "joint_min[4]:");
    raw_from_case(&in, &r, 7);
    r.m.joint_limits = 3;
    expect_invalid(&r, "joint_limits: unknown value 3");
    raw_from_case(&in, &r, 7);
    r.m.has_velocity_limits = 1;
    expect_invalid(&r, "velocity_max[0]:");
    raw_from_case(&in, &r, 7);
    r.m.path_kind = SELFMOTION_ARM_PATH_REQUEST_T_PATH_SPLINE;
    r.points[1] = r.points[0];
    expect_invalid(&r, "points[1]:");
    raw_from_case(&in, &r, 7);
    r.m.num_points = 1;
    expect_invalid(&r, "points:");
    raw_from_case(&in, &r, 7);
    r.joints[0][2] += 0.2; /* the start pose off the path */
    expect_invalid(&r, "q_initial:");
    raw_from_case(&in, &r, 7);
    r.joints[1][3] = -r.joints[1][3]; /* another global configuration at the goal */
    expect_invalid(&r, "q_final: its global configuration");
    raw_from_case(&in, &r, 7);
    r.m.duration_auto = 1; /* and no rate limit */
    expect_invalid(&r, "duration:");
    raw_from_case(&in, &r, 7);
    r.m.mutation_rate = 1.5;
    expect_invalid(&r, "mutation_rate:");
    sm_json_request_free(&in);
}

/* Planned through sm_lcm_answer, against the set decoded from its bytes,
 * the reply holds the core's own plan of the case, field by field. */
static void test_reply_is_the_plan(void **state)
{
    (void)state;
    sm_planner *planner = sm_planner_create();
    for (size_t c = 0; c < sizeof srs_cases / sizeof *srs_cases; c++) {
        sm_json_request in;
        load_srs(srs_cases[c], &in);
        in.req.solver = SM_SOLVER_EXACT;
        in.req.feasible_intervals = c == 1;
        sm_lcm_bytes req, set, reply;
        assert_true(sm_lcm_encode_arm_request(50 + (int)c, 5, srs_cases[c], &in.req, &req));
        assert_true(sm_lcm_encode_arm_obstacles(77, in.req.srs.obstacles, in.req.srs.num_obstacles, &set));
        static sm_lcm_path path;
        assert_int_equal(sm_lcm_arm_path_decode(req.data, req.size, &path), 1);
        sm_lcm_obstacles *o = sm_lcm_arm_obstacles_decode(set.data, set.size);
        int status = sm_lcm_answer(planner, &path, o, 1234, 0.5, &reply, NULL);
        sm_result res;
        sm_status st = sm_planner_solve(planner, &in.req, &res);
        assert_int_equal(status, st == SM_OK ? SM_LCM_OK : SM_LCM_INFEASIBLE);
        selfmotion_arm_trajectory_t m;
        assert_int_equal(selfmotion_arm_trajectory_t_decode(reply.data, 0, reply.size, &m), reply.size);
        assert_true(m.request_id == 50 + (int)c && m.obstacles_utime == 77 && m.utime == 1234);
        assert_true(m.robot == SELFMOTION_ARM_PATH_REQUEST_T_ROBOT_IIWA14 && m.num_joints == 7);
        assert_true(m.queue_seconds == 0.5 && m.status == status && m.flags == (int32_t)res.flags);
        assert_true(m.checks == (int32_t)res.checks && m.violations == res.violations);
        assert_bits(&m.a6, &res.a6, 1);
        assert_bits(&m.objective, &res.objective, 1);
        assert_bits(&m.psi_initial, &res.theta_g_initial, 1);
        assert_bits(&m.psi_final, &res.theta_g_final, 1);
        assert_bits(m.q_initial, res.q_initial, 7);
        assert_bits(m.q_final, res.q_final, 7);
        assert_true(m.goal == (int8_t)res.goal && m.solver == SELFMOTION_ARM_PATH_REQUEST_T_SOLVER_EXACT);
        assert_int_equal(m.evaluations, res.evaluations);
        assert_int_equal(m.num_intervals, res.num_intervals);
        assert_true(c != 1 || (m.num_intervals > 0 && m.interval_resolution > 0.0));
        for (int i = 0; i < m.num_intervals; i++) {
            assert_bits(&m.feasible_intervals[i].lo, &res.intervals[i].lo, 1);
            assert_bits(&m.feasible_intervals[i].hi, &res.intervals[i].hi, 1);
        }
        assert_int_equal(m.num_samples, res.num_samples);
        for (int i = 0; i < m.num_samples; i++) {
            const selfmotion_arm_sample_t *a = &m.samples[i];
            const sm_sample *b = &res.samples[i];
            assert_int_equal(a->num_joints, 7);
            assert_bits(&a->t, &b->t, 1);
            assert_bits(&a->r, &b->r, 1);
            assert_bits(&a->position.x, &b->x, 1);
            assert_bits(&a->position.y, &b->y, 1);
            assert_bits(&a->position.z, &b->z, 1);
            assert_bits(a->orientation, b->orientation, 4);
            assert_bits(&a->psi, &b->theta_g, 1);
            assert_bits(a->q, b->q, 7);
            assert_bits(a->qd, b->qd, 7);
            assert_bits(a->qdd, b->qdd, 7);
            assert_bits(&a->position_error, &b->position_error, 1);
            assert_int_equal(a->flags, (int32_t)b->flags);
        }
        selfmotion_arm_trajectory_t_decode_cleanup(&m);
        /* a planar set attached to an arm request is refused, not planned */
        sm_lcm_bytes planar;
        assert_true(sm_lcm_encode_obstacles(3, NULL, 0, &planar));
        sm_lcm_obstacles *wrong = sm_lcm_obstacles_decode(planar.data, planar.size);
        sm_lcm_bytes_free(&reply);
        assert_int_equal(sm_lcm_answer(planner, &path, wrong, 1, 0.0, &reply, NULL), SM_LCM_INTERNAL);
        sm_lcm_obstacles_release(wrong);
        sm_lcm_bytes_free(&planar);
        sm_lcm_obstacles_release(o);
        sm_result_free(&res);
        sm_lcm_bytes_free(&reply);
        sm_lcm_bytes_free(&req);
        sm_lcm_bytes_free(&set);
        sm_json_request_free(&in);
    }
    sm_planner_destroy(planner);
}

/* A plan's reply with every byte's lowest bit flipped in turn: refused by
 * the decoder, or a difference in the comparison, but for utime,
 * solve_seconds and queue_seconds.  A reply of the other family differs in
 * its type. */
static void test_every_byte_of_a_reply_is_compared(void **state)
{
    (void)state;
    sm_json_request in;
    load_srs("srs-elbow-obstacle", &in);
    in.req.solver = SM_SOLVER_EXACT;
    in.req.num_samples = 9;
    in.req.feasible_intervals = 1;
    static sm_lcm_path path;
    sm_lcm_bytes req, b;
    assert_true(sm_lcm_encode_arm_request(11, 5, "flip", &in.req, &req));
    assert_int_equal(sm_lcm_arm_path_decode(req.data, req.size, &path), 1);
    path.req.srs.obstacles = NULL, path.req.srs.num_obstacles = 0;
    sm_planner *planner = sm_planner_create();
    sm_lcm_answer(planner, &path, NULL, 6, 0.25, &b, NULL);
    selfmotion_arm_trajectory_t m;
    assert_int_equal(selfmotion_arm_trajectory_t_decode(b.data, 0, b.size, &m), b.size);
    assert_true(m.num_intervals > 0 && m.num_samples == 9);
    /* where utime, solve_seconds and queue_seconds sit: a fixed head */
    int utime_at = 8, solve_at = -1;
    for (int i = 0; i + 8 <= b.size && solve_at < 0; i++) {
        double v;
        unsigned char be[8];
        for (int k = 0; k < 8; k++)
            be[k] = ((unsigned char *)b.data)[i + 7 - k];
        memcpy(&v, be, 8);
        if (i > 40 && v == m.solve_seconds && m.solve_seconds > 0.0)
            solve_at = i;
    }
    assert_true(solve_at > 0);
    int queue_at = solve_at + 8 + 1; /* after deadline_reached */
    selfmotion_arm_trajectory_t_decode_cleanup(&m);
    sm_lcm_reply *orig = sm_lcm_reply_decode(b.data, b.size, NULL);
    assert_non_null(orig);
    unsigned char *bytes = b.data;
    int shown = 0, refused = 0;
    for (int i = 0; i < b.size; i++) {
        bytes[i] ^= 1;
        sm_lcm_reply *flipped = sm_lcm_reply_decode(b.data, b.size, NULL);
        int ignored = (i >= utime_at && i < utime_at + 8) || (i >= solve_at && i < solve_at + 8) ||
                      (i >= queue_at && i < queue_at + 8);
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
    /* refused: the fingerprint, and counts that no longer fit (each
     * sample's num_joints among them); every other byte shows */
    assert_true(refused >= 8);
    assert_int_equal(shown + refused, b.size - 3 * 8);
    for (int k = 0; k < b.size; k++)
        assert_null(sm_lcm_reply_decode(b.data, k, NULL));
    sm_lcm_bytes planar;
    sm_lcm_difference d;
    assert_true(sm_lcm_encode_bare_reply(11, 0, 6, SM_LCM_BUSY, "busy", &planar));
    sm_lcm_reply *other = sm_lcm_reply_decode(planar.data, planar.size, NULL);
    assert_int_equal(sm_lcm_reply_compare(orig, other, 0.0, &d, 1), 1);
    assert_string_equal(d.field, "type");
    sm_lcm_reply_free(other);
    sm_lcm_reply_free(orig);
    sm_lcm_bytes_free(&planar);
    sm_lcm_bytes_free(&b);
    sm_lcm_bytes_free(&req);
    sm_planner_destroy(planner);
    sm_json_request_free(&in);
}

int main(void)
{
    sm_lcm_prepare();
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_request_keeps_every_field),
        cmocka_unit_test(test_requests_and_sets_cut_short_are_refused),
        cmocka_unit_test(test_obstacles_keep_every_field),
        cmocka_unit_test(test_mistakes_are_named_as_the_type_spells_them),
        cmocka_unit_test(test_reply_is_the_plan),
        cmocka_unit_test(test_every_byte_of_a_reply_is_compared),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
