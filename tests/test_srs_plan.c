/* The seven-joint arm through the planner, against references of the
 * test's own (support/srs_reference.h): the reference cases of docs/seven-joint.md §9, 100
 * random iiwa14 problems re-checked densely with sphere distances by
 * projection (no libccd), `exact` against a scan and bisection over an
 * independent feasibility check, the flange on the path, psi as the arm
 * angle, rates against differences, every request field seen to arrive,
 * and bad input refused with the field named. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include <cmocka.h>

#include "sm_internal.h"
#include "support.h"
#include "srs_reference.h"
#include "planner_fixture.h"

static int read_request(const char *text, sm_json_request *out, char *msg, size_t len)
{
    return sm_json_read_request(text, out, msg, len) == SM_OK;
}

static int load_srs_case(const char *name, sm_json_request *out)
{
    char path[512], msg[SM_MESSAGE_LEN];
    snprintf(path, sizeof path, "%s/%s.json", SM_SRS_CASES_DIR, name);
    char *text = sm_json_read_file(path, NULL, msg, sizeof msg);
    int ok = text && read_request(text, out, msg, sizeof msg);
    if (!ok)
        fprintf(stderr, "%s: %s\n", name, msg);
    free(text);
    return ok;
}

static sm_srs arm_of(const sm_request *req)
{
    const sm_srs_request *s = &req->srs;
    return (sm_srs){s->d_bs, s->d_se, s->d_ew, s->d_wf};
}

/* ---- the independent check ---- */

/* r at tau = t / T: the time scaling written out (docs/method.md §8). */
static double r_of(const sm_request *req, double tau)
{
    return req->timing == SM_TIMING_LINEAR ? tau : tau * tau * tau * (10.0 - 15.0 * tau + 6.0 * tau * tau);
}

/* r at sample i. */
static double sample_r(const sm_request *req, int i) { return r_of(req, (double)i / (req->num_samples - 1)); }

/* The path's pose at r; the ends' orientations are kept for the last arm
 * and ends asked about (the reference FK is the checks' costliest part). */
static sm_pose3 path_pose(const sm_request *req, double r)
{
    static double key[18];
    static sm_pose3 a, b;
    double now[18];
    sm_srs arm = arm_of(req);
    memcpy(now, req->srs.q_initial, 7 * sizeof *now);
    memcpy(now + 7, req->srs.q_final, 7 * sizeof *now);
    memcpy(now + 14, &arm, sizeof arm);
    if (memcmp(now, key, sizeof key) != 0) {
        a = reference_flange(&arm, req->srs.q_initial);
        b = reference_flange(&arm, req->srs.q_final);
        memcpy(key, now, sizeof key);
    }
    return (sm_pose3){reference_orientation(&a.R, &b.R, r), bezier3(req->srs.points, req->srs.num_points, r)};
}

/* The signs of q2, q4 and q6 of q_initial: the global configuration. */
static const int *config_of(const sm_request *req)
{
    static int gc[3];
    for (int k = 0; k < 3; k++)
        gc[k] = remainder(req->srs.q_initial[2 * k + 1], SM_TWO_PI) > 0.0 ? 1 : -1;
    return gc;
}

/* What one configuration at a pose breaks: reach, the singular set, the
 * limits, a sphere; and by how much it clears the spheres and limits. */
typedef struct {
    int unreachable, singular, limit, collision;
    double clearance, limit_margin;
} verdict;

static void judge(const sm_request *req, const sm_pose3 *pose, double psi, double prev[7], verdict *v)
{
    sm_srs arm = arm_of(req);
    double q[7];
    double c4 = reference_ik(&arm, pose, psi, config_of(req), q);
    for (int j = 0; j < 7; j++) {
        q[j] += SM_TWO_PI * nearbyint((prev[j] - q[j]) / SM_TWO_PI);
        prev[j] = q[j];
    }
    v->unreachable |= fabs(c4) > 1.0;
    sm_vec3 pts[5];
    reference_points(&arm, q, pts);
    sm_vec3 x = minus(pts[3], pts[1]);
    v->singular |= fabs(q[1]) < 1e-3 || fabs(q[3]) < 1e-3 || fabs(q[5]) < 1e-3 ||
                   hypot(x.x, x.y) < 1e-3 * sqrt(dot3(x, x));
    for (int j = 0; j < 7 && req->has_joint_limits; j++) {
        double m = fmin(q[j] - req->srs.joint_min[j], req->srs.joint_max[j] - q[j]);
        v->limit_margin = fmin(v->limit_margin, m);
        v->limit |= m < 0.0;
    }
    for (int k = 0; k < req->srs.num_obstacles; k++) {
        const sm_obstacle3 *o = &req->srs.obstacles[k];
        if (o->kind != SM_OBSTACLE3_SPHERE)
            continue;
        for (int l = 0; l < 4; l++) {
            double gap = point_segment_distance(o->center, pts[l], pts[l + 1]) - o->radius -
                         req->srs.link_radius[l] - req->clearance;
            v->clearance = fmin(v->clearance, gap);
            v->collision |= gap < 0.0;
        }
    }
}

static void verdict_init(verdict *v) { *v = (verdict){0, 0, 0, 0, INFINITY, INFINITY}; }

/* Every sample of the plan: its flange on the path and with the path's
 * orientation, psi its arm angle, the flags the samples' own; then each
 * span at `dense` points between the samples (0: none). */
static void dense_check_from(const sm_request *req, const sm_result *res, const double q0[7], int dense, verdict *v)
{
    sm_srs arm = arm_of(req);
    double prev[7];
    memcpy(prev, q0, sizeof prev);
    verdict_init(v);
    for (int i = 0; i < res->num_samples; i++) {
        const sm_sample *s = &res->samples[i];
        double r = sample_r(req, i);
        assert_true(fabs(s->r - r) < 1e-14);
        sm_pose3 want = path_pose(req, r), got = reference_flange(&arm, s->q);
        assert_true(dist3(got.p, want.p) < 1e-9);
        assert_true(fabs(s->x - want.p.x) + fabs(s->y - want.p.y) + fabs(s->z - want.p.z) < 1e-12);
        for (int a = 0; a < 3; a++)
            for (int b = 0; b < 3; b++)
                assert_true(fabs(got.R.m[a][b] - want.R.m[a][b]) < 1e-9);
        double psi = psi_at(res->theta_g_initial, res->theta_g_final, res->a6, r);
        assert_true(fabs(s->theta_g - psi) < 1e-12);
        assert_true(fabs(remainder(reference_arm_angle(&arm, s->q) - psi, SM_TWO_PI)) < 1e-9);
        for (int j = 0; j < 7; j++) /* the plan's labels are the check's */
            assert_true(fabs(s->q[j] - prev[j]) < 0.5);
        verdict at = {0};
        verdict_init(&at);
        judge(req, &want, psi, prev, &at);
        assert_int_equal(at.collision || at.limit || at.unreachable || at.singular, s->flags != 0);
        for (int k = 1; i + 1 < res->num_samples && k < dense; k++) {
            double rk = r + (sample_r(req, i + 1) - r) * k / dense;
            sm_pose3 pose = path_pose(req, rk);
            double mid[7];
            memcpy(mid, prev, sizeof mid);
            judge(req, &pose, psi_at(res->theta_g_initial, res->theta_g_final, res->a6, rk), mid, v);
        }
        judge(req, &want, psi, prev, v);
    }
}

/* The same from q_initial's labels. */
static void dense_check(const sm_request *req, const sm_result *res, int dense, verdict *v)
{
    dense_check_from(req, res, req->srs.q_initial, dense, v);
}

static void assert_clear(const verdict *v)
{
    assert_false(v->unreachable);
    assert_false(v->singular);
    assert_false(v->limit);
    assert_false(v->collision);
}

/* ---- the reference cases (docs/seven-joint.md §9) ---- */

static void solve_case(const char *name, sm_solver solver, int swept, sm_timing timing, sm_json_request *in,
                       sm_result *res)
{
    assert_true(load_srs_case(name, in));
    in->req.solver = solver;
    in->req.swept_checks = swept;
    in->req.timing = timing;
    sm_planner_solve(planner, &in->req, res);
}

/* The table's optima are of the samples alone, at r = t / T. */
static void test_reference_optima(void **state)
{
    (void)state;
    static const struct {
        const char *name;
        double a6, arc, a6_tol;
    } table[] = {{"srs-free", 0.0, 1.252283, 1e-6}, {"srs-elbow-obstacle", -36.6208, 1.914723, 5e-5}};
    for (size_t k = 0; k < sizeof table / sizeof table[0]; k++) {
        sm_json_request in;
        sm_result res;
        solve_case(table[k].name, SM_SOLVER_EXACT, 0, SM_TIMING_LINEAR, &in, &res);
        assert_int_equal(res.status, SM_OK);
        assert_int_equal(res.num_joints, 7);
        assert_true(fabs(res.a6 - table[k].a6) < table[k].a6_tol);
        assert_true(fabs(res.objective - table[k].arc) < 5e-7);
        verdict v;
        dense_check(&in.req, &res, 0, &v);
        assert_clear(&v);
        sm_result_free(&res);
        sm_json_request_free(&in);
    }
    sm_json_request in;
    sm_result res;
    solve_case("srs-joint-limit", SM_SOLVER_EXACT, 0, SM_TIMING_LINEAR, &in, &res);
    assert_int_equal(res.status, SM_INFEASIBLE);
    assert_int_equal(res.flags, SM_FLAG_JOINT_LIMIT);
    sm_result_free(&res);
    sm_json_request_free(&in);
}

/* As the cases come (swept checks, rest to rest), every solver; each ok
 * plan re-checked at 16 points a span; the GA refined meets exact. */
static void test_reference_cases_in_full(void **state)
{
    (void)state;
    const char *names[] = {"srs-free", "srs-elbow-obstacle", "srs-joint-limit"};
    const sm_solver solvers[] = {SM_SOLVER_EXACT, SM_SOLVER_GA_NLOPT, SM_SOLVER_GA};
    for (int k = 0; k < 3; k++) {
        double exact = NAN;
        for (int s = 0; s < 3; s++) {
            sm_json_request in;
            sm_result res;
            assert_true(load_srs_case(names[k], &in));
            in.req.solver = solvers[s];
            sm_planner_solve(planner, &in.req, &res);
            assert_int_equal(res.status, k == 2 ? SM_INFEASIBLE : SM_OK);
            for (int i = 0; i < res.num_samples; i++) /* past a limit unwrapped: flagged, whatever psi's interval */
                for (int j = 0; j < 7; j++)
                    if (res.samples[i].q[j] < in.req.srs.joint_min[j] || res.samples[i].q[j] > in.req.srs.joint_max[j])
                        assert_true(res.samples[i].flags & SM_FLAG_JOINT_LIMIT);
            if (res.status == SM_OK) {
                verdict v;
                dense_check(&in.req, &res, 16, &v);
                assert_clear(&v);
                if (s == 0)
                    exact = res.objective;
                assert_true(res.objective <= exact + (solvers[s] == SM_SOLVER_GA ? 1e-3 : 1e-7));
                assert_true(res.objective >= exact - 1e-9);
            }
            assert_true(res.checks & SM_CHECK_SWEPT);
            sm_result_free(&res);
            sm_json_request_free(&in);
        }
    }
}

/* ---- random iiwa14 problems ---- */

#define RANDOM_PROBLEMS 100

static double uniform_in(double lo, double hi) { return lo + (hi - lo) * rand() / (double)RAND_MAX; }

/* A random problem: ends clear of the singular set and within the limits,
 * a curved Bézier between their flanges; and for two in three up to two
 * spheres that the upper arm of the plan at the unconstrained optimum
 * runs into near the middle of the path, so that a plan must go around. */
static void random_problem(int seed, sm_request *req, sm_obstacle3 obstacles[2])
{
    srand((unsigned)seed);
    sm_request_init(req);
    sm_request_set_robot(req, SM_ROBOT_IIWA14);
    sm_srs_request *s = &req->srs;
    req->num_samples = 101;
    req->timing = seed % 2 ? SM_TIMING_LINEAR : SM_TIMING_REST_TO_REST;
    req->clearance = 0.01;
    const double radii[4] = {0.06, 0.06, 0.05, 0.04};
    memcpy(s->link_radius, radii, sizeof radii);
    for (int j = 0; j < 7; j++) {
        double sign = rand() % 2 ? 1.0 : -1.0, m = j % 2 ? uniform_in(0.3, 1.6) : uniform_in(-2.4, 2.4);
        s->q_initial[j] = j % 2 ? sign * m : m;
        double next = s->q_initial[j] + uniform_in(-0.5, 0.5);
        s->q_final[j] = j % 2 ? copysign(fmax(0.2, fmin(1.9, fabs(next))), s->q_initial[j]) : next;
    }
    sm_srs arm = arm_of(req);
    sm_vec3 a = reference_flange(&arm, s->q_initial).p, b = reference_flange(&arm, s->q_final).p;
    s->num_points = 4;
    s->points[0] = a;
    s->points[3] = b;
    for (int k = 1; k <= 2; k++)
        s->points[k] = (sm_vec3){a.x + (b.x - a.x) * k / 3.0 + uniform_in(-0.05, 0.05),
                                 a.y + (b.y - a.y) * k / 3.0 + uniform_in(-0.05, 0.05),
                                 a.z + (b.z - a.z) * k / 3.0 + uniform_in(-0.05, 0.05)};
    int count = seed % 3;
    s->obstacles = obstacles;
    s->num_obstacles = 0;
    if (!count)
        return;
    sm_result res;
    double best = sm_theta_g_best_a6(sm_srs_arm_angle(&arm, s->q_initial), sm_srs_arm_angle(&arm, s->q_final), -200, 200);
    if (sm_planner_evaluate(planner, req, best, &res) == SM_INVALID) {
        sm_result_free(&res);
        return;
    }
    for (int k = 0, tries = 0; k < count && tries < 50; tries++) {
        sm_vec3 pts[5];
        reference_points(&arm, res.samples[(int)(uniform_in(0.35, 0.65) * req->num_samples)].q, pts);
        sm_vec3 along = minus(pts[2], pts[1]), dir = {uniform_in(-1, 1), uniform_in(-1, 1), uniform_in(-1, 1)};
        double t = dot3(dir, along) / dot3(along, along), radius = uniform_in(0.01, 0.03);
        dir = (sm_vec3){dir.x - t * along.x, dir.y - t * along.y, dir.z - t * along.z};
        double len = sqrt(dot3(dir, dir)), d = radii[1] + req->clearance + radius - uniform_in(0.001, 0.004);
        double at = uniform_in(0.6, 0.95);
        obstacles[k] = (sm_obstacle3){.kind = SM_OBSTACLE3_SPHERE, .radius = radius,
                                      .center = {pts[1].x + at * along.x + d * dir.x / len,
                                                 pts[1].y + at * along.y + d * dir.y / len,
                                                 pts[1].z + at * along.z + d * dir.z / len}};
        /* kept when it leaves the ends clear and flags under a third of the path */
        s->num_obstacles = k + 1;
        sm_result with;
        sm_planner_evaluate(planner, req, best, &with);
        int n = with.num_samples, ends = with.samples[0].flags | with.samples[n - 1].flags;
        k += !ends && with.violations < n / 3;
        s->num_obstacles = k;
        sm_result_free(&with);
    }
    sm_result_free(&res);
}

/* Whether sample i at a6 breaks a check with its angles as the IK gives
 * them, in [-pi, pi]: the limits lie inside (-pi, pi), so an angle past
 * one there is past it with any label. */
static int reference_flagged_at(const sm_request *req, double psi_i, double psi_f, double a6, int i)
{
    double r = sample_r(req, i), raw[7];
    sm_pose3 pose = path_pose(req, r);
    sm_srs arm = arm_of(req);
    reference_ik(&arm, &pose, psi_at(psi_i, psi_f, a6, r), config_of(req), raw);
    verdict v;
    verdict_init(&v);
    judge(req, &pose, psi_at(psi_i, psi_f, a6, r), raw, &v);
    return v.unreachable || v.singular || v.limit || v.collision;
}

/* Feasibility of a6 at the samples by the independent check alone; the
 * sample that failed last is looked at first (a quick no), then all of
 * them in order with the angles unwrapped. */
static int reference_feasible(const sm_request *req, double psi_i, double psi_f, double a6)
{
    static int last;
    double prev[7];
    if (last < req->num_samples && reference_flagged_at(req, psi_i, psi_f, a6, last))
        return 0;
    memcpy(prev, req->srs.q_initial, sizeof prev);
    for (int i = 0; i < req->num_samples; i++) {
        double r = sample_r(req, i);
        sm_pose3 pose = path_pose(req, r);
        verdict v;
        verdict_init(&v);
        judge(req, &pose, psi_at(psi_i, psi_f, a6, r), prev, &v);
        if (v.unreachable || v.singular || v.limit || v.collision) {
            last = i;
            return 0;
        }
    }
    return 1;
}

static double reference_boundary(const sm_request *req, double psi_i, double psi_f, double good, double bad)
{
    while (fabs(good - bad) > 1e-11) {
        double mid = 0.5 * (good + bad);
        *(reference_feasible(req, psi_i, psi_f, mid) ? &good : &bad) = mid;
    }
    return good;
}

static double arc_length(double psi_i, double psi_f, double a6)
{
    sm_theta_poly p = sm_theta_g_coeffs(a6, psi_i, psi_f);
    return sm_theta_g_arc_length(&p);
}

/* The optimum by a scan from the unconstrained optimum outward on the
 * request's grid, each side to its first feasible point, then bisection:
 * NAN when nothing in [a6_min, a6_max] is feasible. */
static double reference_optimum(const sm_request *req, double psi_i, double psi_f)
{
    double best = sm_theta_g_best_a6(psi_i, psi_f, req->ga.a6_min, req->ga.a6_max), found = NAN;
    if (reference_feasible(req, psi_i, psi_f, best))
        return best;
    for (int side = -1; side <= 1; side += 2)
        for (int k = 1;; k++) {
            double x = best + side * k * req->scan_resolution, limit = side < 0 ? req->ga.a6_min : req->ga.a6_max;
            if (side * (x - limit) > 0.0)
                x = limit;
            if (reference_feasible(req, psi_i, psi_f, x)) {
                double b = reference_boundary(req, psi_i, psi_f, x, x - side * req->scan_resolution);
                if (isnan(found) || arc_length(psi_i, psi_f, b) < arc_length(psi_i, psi_f, found))
                    found = b;
                break;
            }
            if (x == limit)
                break;
        }
    return found;
}

static void test_random_problems(void **state)
{
    (void)state;
    int ok = 0, avoided = 0, compared = 0;
    for (int k = 0; k < RANDOM_PROBLEMS; k++) {
        sm_request req;
        sm_obstacle3 obstacles[2];
        sm_result res;
        random_problem(1000 + k, &req, obstacles);
        req.solver = SM_SOLVER_EXACT;
        sm_status st = sm_planner_solve(planner, &req, &res);
        assert_true(st == SM_OK || st == SM_INFEASIBLE);
        if (getenv("SRS_DEBUG")) {
            char names[128];
            sm_flag_names(res.flags, names, sizeof names);
            printf("%d: %s obstacles %d a6 %g %s %s\n", k, sm_status_name(st), req.srs.num_obstacles, res.a6, names, res.message);
        }
        if (st == SM_OK) {
            verdict v;
            dense_check(&req, &res, 8, &v);
            assert_clear(&v);
            ok++;
            avoided += fabs(res.a6 - sm_theta_g_best_a6(res.theta_g_initial, res.theta_g_final, -200, 200)) > 1e-6;
        }
        double psi_i = res.theta_g_initial, psi_f = res.theta_g_final;
        sm_result_free(&res);
        /* exact at the samples against the scan and bisection */
        req.swept_checks = 0;
        st = sm_planner_solve(planner, &req, &res);
        double want = reference_optimum(&req, psi_i, psi_f);
        if (st == SM_OK || !isnan(want)) {
            assert_int_equal(st, SM_OK);
            assert_false(isnan(want));
            assert_true(fabs(res.a6 - want) < 1e-9);
            compared++;
        }
        sm_result_free(&res);
    }
    printf("random iiwa14 problems: %d of %d ok with swept checks (%d avoiding), %d optima compared\n", ok,
           RANDOM_PROBLEMS, avoided, compared);
    assert_true(ok >= RANDOM_PROBLEMS / 3);
    assert_true(avoided >= 10);
    assert_true(compared >= ok);
}

/* Whether check c of pb holds at a6 by the independent check (judge): its
 * sample, or with swept checks the motion to the next sample at nine
 * points. */
static int reference_check_holds(const sm_request *req, const sm_problem *pb, int c, double a6)
{
    int steps = pb->swept ? 8 : 0;
    sm_srs arm = arm_of(req);
    for (int k = 0; k <= steps; k++) {
        double r = steps ? pb->r[c] + (pb->r[c + 1] - pb->r[c]) * k / steps : pb->r[c], raw[7];
        double psi = psi_at(pb->theta_i, pb->theta_f, a6, r);
        sm_pose3 pose = path_pose(req, r);
        reference_ik(&arm, &pose, psi, config_of(req), raw);
        verdict v;
        verdict_init(&v);
        judge(req, &pose, psi, raw, &v);
        if (v.unreachable || v.singular || v.limit || v.collision)
            return 0;
    }
    return 1;
}

/* The map's proofs for this arm: every check's largest ball holds at
 * points across it, every sample's blocked radius keeps it (or with swept
 * checks its span) flagged, both by the independent check rather than the
 * planner's per-candidate test, which the proofs are built on; and exact
 * with the map finds what it finds without, swept or not. */
static void test_map_proofs(void **state)
{
    (void)state;
    long balls = 0, blocked = 0, compared = 0;
    for (int k = 0; k < 30; k++) {
        sm_request req;
        sm_obstacle3 obstacles[2];
        random_problem(2000 + k, &req, obstacles);
        req.swept_checks = k % 2;
        sm_result scratch;
        const sm_problem *pb = sm_planner_problem(planner, &req, &scratch);
        assert_non_null(pb);
        assert_non_null(pb->map);
        for (int t = 0; t < 4; t++) {
            double a6 = -200.0 + 400.0 * uniform_in(0, 1);
            for (int c = 0; c < sm_map_check_count(pb); c++) {
                double rho = pb->swept ? sm_span_radius(pb, c, a6, 50.0) : sm_sample_radius(pb, c, a6, 50.0);
                for (double u = -1.0; rho > 0.0 && u <= 1.0; u += 0.25, balls++)
                    if (!reference_check_holds(&req, pb, c, a6 + u * rho))
                        fail_msg("problem %d: check %d's ball of %.9g about %.12g fails at %.12g", k, c, rho, a6,
                                 a6 + u * rho);
            }
            for (int i = 0; i < pb->num_samples; i++) { /* the sample flagged, or its span */
                double rho = fmin(sm_sample_blocked(pb, i, a6), 400.0);
                for (double u = -1.0; rho > 0.0 && u <= 1.0; u += 0.25, blocked++) {
                    double x = a6 + u * rho * (1.0 - 1e-12);
                    int span = pb->swept && i + 1 < pb->num_samples;
                    if (!reference_flagged_at(&req, pb->theta_i, pb->theta_f, x, i) &&
                        (!span || reference_check_holds(&req, pb, i, x)))
                        fail_msg("problem %d: sample %d's blocked radius %.9g about %.12g holds at %.12g", k, i, rho,
                                 a6, x);
                }
            }
        }
        sm_result with, without;
        req.solver = SM_SOLVER_EXACT;
        sm_planner_solve(planner, &req, &with);
        sm_planner_set_map(planner, 0);
        sm_planner_solve(planner, &req, &without);
        sm_planner_set_map(planner, 1);
        assert_int_equal(with.status, without.status);
        assert_true(fabs(with.a6 - without.a6) < 1e-9);
        compared += with.status == SM_OK;
        sm_result_free(&with);
        sm_result_free(&without);
    }
    printf("map: %ld points in balls, %ld in blocked radii, %ld optima the same with and without\n", balls, blocked,
           compared);
    assert_true(balls > 1000 && blocked > 1000 && compared > 10);
}

/* ---- rates, fields and front-end input ---- */

static double largest(const double *v, int n)
{
    double m = 0.0;
    for (int j = 0; j < n; j++)
        m = fmax(m, fabs(v[j]));
    return m;
}

/* A plan's motion as the test computes it: at time t the path's pose and
 * psi's polynomial at r(t / T), the joints by the reference IK in the
 * global configuration of q_initial. */
typedef struct {
    const sm_request *req;
    double psi_i, psi_f, a6, duration;
    int gc[3];
} motion;

static motion motion_of(const sm_request *req, const sm_result *res)
{
    motion m = {req, res->theta_g_initial, res->theta_g_final, res->a6, res->duration, {0}};
    memcpy(m.gc, config_of(req), sizeof m.gc);
    return m;
}

/* The joints at t, each carried to the 2 pi turn nearest near's. */
static void motion_joints(const motion *m, double t, const double near[7], double q[7])
{
    double r = r_of(m->req, t / m->duration);
    sm_pose3 pose = path_pose(m->req, r);
    sm_srs arm = arm_of(m->req);
    reference_ik(&arm, &pose, psi_at(m->psi_i, m->psi_f, m->a6, r), m->gc, q);
    for (int j = 0; j < 7; j++)
        q[j] += SM_TWO_PI * nearbyint((near[j] - q[j]) / SM_TWO_PI);
}

/* The rates at t by central differences of motion_joints at steps h and
 * h / 2, combined by Richardson extrapolation: the truncation error is
 * O(h^4), the rounding error that of the IK (about 1e-15 rad) over h and
 * h^2 times a few. */
static void motion_rates(const motion *m, double t, const double near[7], double h, double qd[7], double qdd[7])
{
    double d1[2][7], d2[2][7], mid[7];
    motion_joints(m, t, near, mid);
    for (int k = 0; k < 2; k++) {
        double dt = h / (1 << k), up[7], dn[7];
        motion_joints(m, t + dt, mid, up);
        motion_joints(m, t - dt, mid, dn);
        for (int j = 0; j < 7; j++) {
            d1[k][j] = (up[j] - dn[j]) / (2 * dt);
            d2[k][j] = (up[j] - 2 * mid[j] + dn[j]) / (dt * dt);
        }
    }
    for (int j = 0; j < 7; j++) {
        qd[j] = (4 * d1[1][j] - d1[0][j]) / 3;
        qdd[j] = (4 * d2[1][j] - d2[0][j]) / 3;
    }
}

/* The largest error of the plan's qd and qdd at its samples against
 * motion_rates, each relative to 1 plus the largest rate of its kind at
 * that sample.  At a step of 1e-3 T the differences' own error is some
 * 1e-9 of that (rounding over h^2; truncation is far less): the rest is
 * the plan's. */
static void rate_errors(const sm_request *req, const sm_result *res, double *vel, double *acc)
{
    motion m = motion_of(req, res);
    *vel = *acc = 0.0;
    for (int i = 0; i < res->num_samples; i++) {
        const sm_sample *s = &res->samples[i];
        double qd[7], qdd[7], vmax = largest(s->qd, 7), amax = largest(s->qdd, 7);
        motion_rates(&m, s->t, s->q, 1e-3 * res->duration, qd, qdd);
        for (int j = 0; j < 7; j++) {
            *vel = fmax(*vel, fabs(qd[j] - s->qd[j]) / (1.0 + vmax));
            *acc = fmax(*acc, fabs(qdd[j] - s->qdd[j]) / (1.0 + amax));
        }
    }
}

/* qd and qdd against differences of the test's own IK along the path at
 * the plan's timing, at every sample of a plan ten times as dense as the
 * case's, to 1e-6.  Measured: 1.3e-7 (qd) and 2.2e-7 (qdd) of 1 plus the
 * largest rate, the plan's own differences' error (a step of 1e-4 in r). */
static void test_rates_against_differences(void **state)
{
    (void)state;
    sm_json_request in;
    sm_result res;
    solve_case("srs-elbow-obstacle", SM_SOLVER_EXACT, 1, SM_TIMING_REST_TO_REST, &in, &res);
    assert_int_equal(res.status, SM_OK);
    in.req.solver = SM_SOLVER_FIXED;
    in.req.a6 = res.a6;
    in.req.num_samples = 2001;
    sm_result_free(&res);
    sm_planner_solve(planner, &in.req, &res);
    double vel, acc;
    rate_errors(&in.req, &res, &vel, &acc);
    print_message("rates against the reference's differences: %.2g (qd), %.2g (qdd)\n", vel, acc);
    assert_true(vel < 1e-6 && acc < 1e-6);
    for (int j = 0; j < 7; j++) /* rest to rest */
        assert_true(fabs(res.samples[0].qd[j]) < 1e-6 && fabs(res.samples[res.num_samples - 1].qd[j]) < 1e-6);
    sm_result_free(&res);
    sm_json_request_free(&in);
}

static void plan_json(const char *text, sm_json_request *in, sm_result *res)
{
    char msg[SM_MESSAGE_LEN];
    if (!read_request(text, in, msg, sizeof msg))
        fail_msg("%s", msg);
    sm_planner_solve(planner, &in->req, res);
}

#define ELBOW_CASE_KEYS                                                                                          \
    "\"q_initial\": [-0.9829817561622243, -1.4410252929187748, -1.041646062573479, -0.7169768146206923, "      \
    "-1.547099827829204, -1.386698615502283, 0.17249640917686948], "                                            \
    "\"q_final\": [-0.4412421144821339, -0.47934889430125005, -1.4269687245505578, -1.0192909845250906, "       \
    "-0.9857338023849764, -0.66530935648076, 0.6487798941618432], "                                             \
    "\"path\": {\"kind\": \"bezier\", \"control_points\": [[-0.5357993512352516, 0.4874464930634324, "          \
    "0.6999170570247238], [-0.4723748148193959, 0.24315129970786437, 0.7002294555762159], "                     \
    "[-0.3723817417491142, -0.054498653348886913, 0.7970098989160224], [-0.36788511426573334, "                 \
    "-0.256637260250856, 1.0533910402891578]]}, \"clearance\": 0.01, \"link_radii\": [0.06, 0.06, 0.05, 0.04], " \
    "\"solver\": \"exact\""

#define ELBOW_SPHERE "{\"kind\": \"sphere\", \"center\": [-0.17345578894003144, 0.3982439296174395, " \
                     "0.5365245461968996], \"radius\": 0.02151405072544902}"

/* A custom SRS arm of the iiwa14's lengths and limits plans as "iiwa14"
 * does, bit for bit; other lengths do not: robot's fields arrive. */
static void test_custom_robot(void **state)
{
    (void)state;
    const char *limits = "\"joint_limits\": {\"min\": [-2.9670597283903604, -2.0943951023931953, -2.9670597283903604, "
                         "-2.0943951023931953, -2.9670597283903604, -2.0943951023931953, -3.0543261909900767], "
                         "\"max\": [2.9670597283903604, 2.0943951023931953, 2.9670597283903604, 2.0943951023931953, "
                         "2.9670597283903604, 2.0943951023931953, 3.0543261909900767]}";
    char text[4096];
    sm_json_request a, b, c;
    sm_result ra, rb, rc;
    snprintf(text, sizeof text, "{\"robot\": \"iiwa14\", %s, \"obstacles\": [%s]}", ELBOW_CASE_KEYS, ELBOW_SPHERE);
    plan_json(text, &a, &ra);
    snprintf(text, sizeof text,
             "{\"robot\": {\"d_bs\": 0.36, \"d_se\": 0.42, \"d_ew\": 0.4, \"d_wf\": 0.126}, %s, %s, \"obstacles\": [%s]}",
             ELBOW_CASE_KEYS, limits, ELBOW_SPHERE);
    plan_json(text, &b, &rb);
    assert_int_equal(ra.status, SM_OK);
    assert_int_equal(rb.status, SM_OK);
    assert_memory_equal(&ra.a6, &rb.a6, sizeof ra.a6);
    for (int i = 0; i < ra.num_samples; i++)
        assert_memory_equal(ra.samples[i].q, rb.samples[i].q, sizeof ra.samples[i].q);
    /* a longer wrist-flange link: the same flange path needs another arm angle profile */
    snprintf(text, sizeof text,
             "{\"robot\": {\"d_bs\": 0.36, \"d_se\": 0.42, \"d_ew\": 0.4, \"d_wf\": 0.136}, %s, %s, "
             "\"pose_tolerance\": 0.02, \"obstacles\": [%s]}", ELBOW_CASE_KEYS, limits, ELBOW_SPHERE);
    plan_json(text, &c, &rc);
    assert_true(rc.a6 != ra.a6);
    verdict v;
    dense_check(&c.req, &rc, 4, &v);
    if (rc.status == SM_OK)
        assert_clear(&v);
    sm_result_free(&ra);
    sm_result_free(&rb);
    sm_result_free(&rc);
    sm_json_request_free(&a);
    sm_json_request_free(&b);
    sm_json_request_free(&c);
}

/* Limits past +-pi are checked on the unwrapped angles instead of the
 * intervals: where neither binds, the same plan. */
static void test_limits_either_way(void **state)
{
    (void)state;
    sm_json_request a, b;
    sm_result ra, rb;
    assert_true(load_srs_case("srs-elbow-obstacle", &a));
    assert_true(load_srs_case("srs-elbow-obstacle", &b));
    a.req.solver = b.req.solver = SM_SOLVER_EXACT;
    b.req.srs.joint_max[6] = 3.5; /* q7 stays near 0.2..0.7 */
    sm_planner_solve(planner, &a.req, &ra);
    sm_planner_solve(planner, &b.req, &rb);
    assert_int_equal(ra.status, SM_OK);
    assert_int_equal(rb.status, SM_OK);
    assert_true(fabs(ra.a6 - rb.a6) < 1e-9);
    /* and a limit that binds, on q1, is seen both ways */
    a.req.srs.joint_max[0] = b.req.srs.joint_max[0] = -0.6;
    sm_result_free(&ra);
    sm_result_free(&rb);
    sm_planner_solve(planner, &a.req, &ra);
    sm_planner_solve(planner, &b.req, &rb);
    assert_int_equal(ra.status, SM_INFEASIBLE);
    assert_int_equal(rb.status, SM_INFEASIBLE);
    assert_true(ra.flags & SM_FLAG_JOINT_LIMIT && rb.flags & SM_FLAG_JOINT_LIMIT);
    sm_result_free(&ra);
    sm_result_free(&rb);
    sm_json_request_free(&a);
    sm_json_request_free(&b);
    /* Sampled coarsely, srs-joint-limit's joints pass +-pi between checked
     * poses, where the intervals cannot see it: the search runs again on
     * the angles, and so answers as a search on the angles alone does. */
    for (int n = 11; n <= 31; n += 10)
        for (int t = 0; t < 2; t++) {
            assert_true(load_srs_case("srs-joint-limit", &a));
            assert_true(load_srs_case("srs-joint-limit", &b));
            a.req.num_samples = b.req.num_samples = n;
            a.req.timing = b.req.timing = t ? SM_TIMING_LINEAR : SM_TIMING_REST_TO_REST;
            a.req.solver = b.req.solver = SM_SOLVER_EXACT;
            b.req.srs.joint_max[6] = 3.5; /* past pi: the angles decide throughout */
            sm_planner_solve(planner, &a.req, &ra);
            sm_planner_solve(planner, &b.req, &rb);
            assert_int_equal(ra.status, rb.status);
            assert_true(fabs(ra.a6 - rb.a6) < 1e-9);
            for (int i = 0; i < ra.num_samples; i++)
                for (int j = 0; j < 7; j++)
                    if (ra.samples[i].q[j] < a.req.srs.joint_min[j] || ra.samples[i].q[j] > a.req.srs.joint_max[j])
                        assert_true(ra.samples[i].flags & SM_FLAG_JOINT_LIMIT);
            sm_result_free(&ra);
            sm_result_free(&rb);
            sm_json_request_free(&a);
            sm_json_request_free(&b);
        }
}

/* Velocity and acceleration limits, per joint, flag the samples past them. */
static void test_rate_limits(void **state)
{
    (void)state;
    char text[4096];
    sm_json_request in;
    sm_result res;
    snprintf(text, sizeof text,
             "{\"robot\": \"iiwa7\", %s, \"pose_tolerance\": 0.05, \"duration\": 0.5, \"num_samples\": 51, "
             "\"velocity_limits\": [9, 9, 9, 9, 9, 9, 0.01], \"acceleration_limits\": [90, 90, 90, 90, 90, 90, 90]}",
             ELBOW_CASE_KEYS);
    plan_json(text, &in, &res);
    assert_int_equal(res.status, SM_INFEASIBLE);
    assert_true(res.flags & SM_FLAG_VELOCITY_LIMIT);
    assert_true(res.checks & SM_CHECK_VELOCITY && res.checks & SM_CHECK_ACCELERATION);
    for (int i = 0; i < res.num_samples; i++)
        assert_int_equal(!!(res.samples[i].flags & SM_FLAG_VELOCITY_LIMIT), fabs(res.samples[i].qd[6]) > 0.01);
    sm_result_free(&res);
    sm_json_request_free(&in);
}

/* The largest ratio of a rate to its limit over samples s, by the rates
 * the plan gives. */
static double rate_ratio(const sm_sample *s, int n, const double *vmax, const double *amax)
{
    double worst = 0.0;
    for (int i = 0; i < n; i++)
        for (int j = 0; j < 7; j++)
            worst = fmax(worst, fmax(fabs(s[i].qd[j]) / vmax[j], sqrt(fabs(s[i].qdd[j]) / amax[j])));
    return worst;
}

/* One shortest-duration plan checked: every sample holds; a plan of the
 * same a6 on 4001 samples (instants the estimate did not look at) holds
 * and meets the binding limit to 1e-5, its rates those of differences of
 * the test's own IK to 1e-6 (measured: at most 1.4e-7 for qd, 3.2e-7 for
 * qdd); a duration 1e-4 shorter breaks a limit. */
static void check_shortest(const char *text, const double *vmax, const double *amax)
{
    sm_json_request in;
    sm_result res, dense;
    plan_json(text, &in, &res);
    assert_int_equal(res.status, SM_OK);
    assert_true(res.duration_joint >= 0 && res.duration > 0.1);
    assert_true(res.duration_limit == SM_FLAG_VELOCITY_LIMIT || res.duration_limit == SM_FLAG_ACCEL_LIMIT);
    assert_true(res.checks & SM_CHECK_VELOCITY && !(res.checks & SM_CHECK_SWEPT_RATES));
    assert_true(rate_ratio(res.samples, res.num_samples, vmax, amax) <= 1.0);
    in.req.auto_duration = 0;
    in.req.solver = SM_SOLVER_FIXED;
    in.req.a6 = res.a6;
    in.req.duration = res.duration;
    in.req.num_samples = 4001;
    sm_planner_solve(planner, &in.req, &dense);
    double worst = rate_ratio(dense.samples, dense.num_samples, vmax, amax);
    if (!(worst <= 1.0 && worst > 1.0 - 1e-5))
        fail_msg("rates at most %.12g of their limits at the shortest duration %.9g", worst, res.duration);
    double vel, acc;
    rate_errors(&in.req, &dense, &vel, &acc);
    print_message("  T %.9g: rates at most %.12g of their limits; against the reference's differences %.2g (qd), "
                  "%.2g (qdd)\n", res.duration, worst, vel, acc);
    assert_true(vel < 1e-6 && acc < 1e-6);
    sm_result_free(&dense);
    in.req.duration = res.duration * (1.0 - 1e-4);
    sm_planner_solve(planner, &in.req, &dense);
    assert_int_equal(dense.status, SM_INFEASIBLE);
    assert_true(dense.flags & (SM_FLAG_VELOCITY_LIMIT | SM_FLAG_ACCEL_LIMIT));
    sm_result_free(&dense);
    sm_result_free(&res);
    sm_json_request_free(&in);
}

/* duration "auto": the shortest duration under the rate limits, for both
 * timings, and for a plan of two samples (the estimate does not lean on
 * them). */
static void test_shortest_duration(void **state)
{
    (void)state;
    static const double vmax[7] = {1.48, 1.48, 1.75, 1.31, 2.27, 2.36, 2.36}, amax[7] = {8, 8, 8, 8, 9, 9, 9};
    static const char *const limits = "\"velocity_limits\": [1.48, 1.48, 1.75, 1.31, 2.27, 2.36, 2.36], "
                                      "\"acceleration_limits\": [8, 8, 8, 8, 9, 9, 9]";
    char text[4096];
    for (int linear = 0; linear <= 1; linear++) {
        snprintf(text, sizeof text,
                 "{\"robot\": \"iiwa14\", %s, \"obstacles\": [%s], \"duration\": \"auto\", \"num_samples\": 101, "
                 "\"timing\": \"%s\", %s}",
                 ELBOW_CASE_KEYS, ELBOW_SPHERE, linear ? "linear" : "rest_to_rest", limits);
        check_shortest(text, vmax, amax);
    }
    for (int samples = 2; samples <= 51; samples += 49) {
        snprintf(text, sizeof text, "{\"robot\": \"iiwa14\", %s, \"duration\": \"auto\", \"num_samples\": %d, %s}",
                 ELBOW_CASE_KEYS, samples, limits);
        check_shortest(text, vmax, amax);
    }
}

/* The largest ratio of a joint's |qdd| to its limit over the motion, by
 * second differences of motion_joints on n + 1 evenly spaced instants, at
 * steps dt and 2 dt combined by Richardson extrapolation (the path and the
 * timing run on smoothly two steps past each end). */
static double dense_acceleration_ratio(const motion *m, int n, const double amax[7])
{
    double w[5][7] = {{0}}, dt = m->duration / n, worst = 0.0;
    memcpy(w[4], m->req->srs.q_initial, sizeof w[4]);
    for (int k = -2; k <= n + 2; k++) { /* w[4] is q at k, w[2] at the centre k - 2 */
        memmove(w[0], w[1], 4 * sizeof w[0]);
        motion_joints(m, k * dt, w[3], w[4]);
        for (int j = 0; k >= 2 && j < 7; j++) {
            double d1 = (w[3][j] - 2 * w[2][j] + w[1][j]) / (dt * dt);
            double d2 = (w[4][j] - 2 * w[2][j] + w[0][j]) / (4 * dt * dt);
            worst = fmax(worst, fabs(4 * d1 - d2) / 3 / amax[j]);
        }
    }
    return worst;
}

/* A straight path, the flange pointing down, on which the wrist passes
 * 1.7 mm from the vertical through the shoulder, at 0.45 m above it: there
 * the arm angle's reference plane turns half a turn within a few
 * millimetres, and q1 with it.  No joint limits: q1 starts near pi. */
static void near_singular_request(sm_request *req)
{
    static const double amax[7] = {8, 8, 8, 8, 9, 9, 9};
    static const int gc[3] = {1, 1, 1};
    sm_request_init(req);
    sm_request_set_robot(req, SM_ROBOT_IIWA14);
    sm_srs arm = arm_of(req);
    sm_pose3 a = {.R = {{{1, 0, 0}, {0, -1, 0}, {0, 0, -1}}}, .p = {-0.29925, 0.0017, 0.684}}, b = a;
    b.p.x = 0.3;
    reference_ik(&arm, &a, 0.5, gc, req->srs.q_initial);
    reference_ik(&arm, &b, 0.9, gc, req->srs.q_final);
    req->srs.num_points = 2;
    req->srs.points[0] = a.p;
    req->srs.points[1] = b.p;
    req->has_joint_limits = 0;
    req->num_samples = 11;
    req->solver = SM_SOLVER_FIXED;
    req->a6 = 0.0;
    req->auto_duration = 1;
    req->has_acceleration_limits = 1;
    memcpy(req->srs.acceleration_max, amax, sizeof amax);
}

/* Near a singular pose q1's acceleration is a spike a few of the
 * estimate's grid instants wide, whose two lobes the grid sees unequally.
 * At the shortest duration every joint's acceleration, re-sampled on 65537
 * instants (32 times the grid's density; at twice or four times that the
 * worst moves by 1e-8), is within its limit to 1e-3.  Not to 1e-6: the
 * plan's own rates are central differences at a step of 1e-4 in r, which
 * this spike's curvature puts 4.6e-4 low (measured: 1.00046 of the limit;
 * 1.0000015 at a step of 1e-5).  Refining only the grid peaks within 2 % of
 * the highest, in grid order, as the estimate once did, missed the other
 * lobe: 1.0039. */
static void test_shortest_duration_near_a_singular_pose(void **state)
{
    (void)state;
    sm_request req;
    sm_result res;
    near_singular_request(&req);
    sm_planner_solve(planner, &req, &res);
    assert_int_equal(res.status, SM_OK);
    assert_int_equal(res.duration_limit, SM_FLAG_ACCEL_LIMIT);
    assert_int_equal(res.duration_joint, 0);
    motion m = motion_of(&req, &res);
    double worst = dense_acceleration_ratio(&m, 65536, req.srs.acceleration_max);
    print_message("near a singular pose: T %.9g s, accelerations at most %.9f of their limits\n", res.duration, worst);
    assert_true(worst <= 1.0 + 1e-3 && worst >= 1.0 - 1e-3);
    sm_result_free(&res);
}

/* A reference case without its limits and its own obstacles, with one
 * sphere in the way and a6 kept to +-a6_max: infeasible as asked (plain),
 * and repaired as the kind says (res, ok); the request in in, its sphere
 * in *sphere (which in refers to). */
static void plan_blocked(const char *name, sm_obstacle3 *sphere, double a6_max, sm_repair_kind kind,
                         sm_json_request *in, sm_result *plain, sm_result *res)
{
    assert_true(load_srs_case(name, in));
    in->req.has_joint_limits = 0;
    in->req.solver = SM_SOLVER_EXACT;
    in->req.ga.a6_min = -a6_max, in->req.ga.a6_max = a6_max;
    in->req.srs.obstacles = sphere;
    in->req.srs.num_obstacles = 1;
    sm_planner_solve(planner, &in->req, plain);
    assert_int_equal(plain->status, SM_INFEASIBLE);
    in->req.repair = 1;
    sm_planner_solve(planner, &in->req, res);
    assert_int_equal(res->status, SM_OK);
    assert_true(res->repaired && res->repair == kind);
}

/* srs-joint-limit's path without its limits, a 10 cm sphere where the
 * elbow passes mid-path (at a6 = 0), and a6 kept to +-20: the elbow cannot
 * get past it the short way.  Repair relabels psi_final a turn up, the
 * same goal pose, and the elbow goes round the other way: clear when
 * re-checked at 8 points a span with the test's own kinematics, ending on
 * q_final's flange.  A sphere there that blocks both ways is no repair,
 * with the reason; a feasible request's plan is the same with repair on. */
static void test_repair_by_relabelling(void **state)
{
    (void)state;
    char text[4096];
    sm_json_request in, again;
    sm_result res, plain;
    sm_obstacle3 sphere = {.kind = SM_OBSTACLE3_SPHERE, .center = {0.09457241595377387, -0.2123775992610864,
                                                                   0.7097882409012112}, .radius = 0.1};
    plan_blocked("srs-joint-limit", &sphere, 20.0, SM_REPAIR_LABELS, &in, &plain, &res);
    assert_non_null(strstr(res.message, "psi_final taken as"));
    sm_srs arm = arm_of(&in.req);
    double psi_f = reference_arm_angle(&arm, in.req.srs.q_final);
    assert_true(fabs(res.theta_g_final - (psi_f + SM_TWO_PI)) < 1e-9);
    assert_true(res.theta_g_initial == plain.theta_g_initial);
    verdict v;
    dense_check(&in.req, &res, 8, &v);
    assert_clear(&v);
    assert_true(v.clearance > 0.0);
    sm_pose3 end = reference_flange(&arm, res.samples[res.num_samples - 1].q);
    sm_pose3 want = reference_flange(&arm, in.req.srs.q_final);
    assert_true(dist3(end.p, want.p) < 1e-9);
    assert_true(res.goal == SM_GOAL_REACHED || res.goal == SM_GOAL_WRAPPED);
    sm_result_free(&res);
    sm_result_free(&plain);
    sm_json_request_free(&in);

    snprintf(text, sizeof text,
             "{\"robot\": \"iiwa14\", %s, \"obstacles\": [{\"kind\": \"sphere\", \"center\": [-0.139, 0.3514, "
             "0.5432], \"radius\": 0.1}], \"ga\": {\"a6_min\": -20, \"a6_max\": 20}, \"repair\": true}",
             ELBOW_CASE_KEYS);
    plan_json(text, &in, &res);
    assert_int_equal(res.status, SM_INFEASIBLE);
    assert_false(res.repaired);
    assert_non_null(strstr(res.message, "no repair found: labels:"));
    sm_result_free(&res);
    sm_json_request_free(&in);

    assert_true(load_srs_case("srs-elbow-obstacle", &in) && load_srs_case("srs-elbow-obstacle", &again));
    again.req.repair = 1;
    sm_planner_solve(planner, &in.req, &plain);
    sm_planner_solve(planner, &again.req, &res);
    assert_true(plain.status == SM_OK && res.status == SM_OK && !res.repaired);
    assert_memory_equal(&plain.a6, &res.a6, sizeof res.a6);
    assert_memory_equal(res.samples, plain.samples, sizeof *res.samples * (size_t)res.num_samples);
    sm_result_free(&res);
    sm_result_free(&plain);
    sm_json_request_free(&in);
    sm_json_request_free(&again);
}

/* A self-motion's samples (pre or post): every flange on the fixed pose,
 * psi its arm angle and clear of everything (at 8 points between samples
 * too, by the test's own kinematics), from q_from to q_to (with the same
 * labels, or any of q_to's: wrapped). */
static void check_self_motion(const sm_request *req, const sm_sample *s, int n, const sm_pose3 *pose,
                              const double q_from[7], const double q_to[7], int wrapped)
{
    sm_srs arm = arm_of(req);
    double prev[7];
    verdict v;
    memcpy(prev, q_from, sizeof prev);
    verdict_init(&v);
    assert_true(n >= 2);
    for (int j = 0; j < 7; j++) {
        assert_true(fabs(s[0].q[j] - q_from[j]) < 1e-9);
        double miss = s[n - 1].q[j] - q_to[j];
        assert_true(fabs(wrapped ? remainder(miss, SM_TWO_PI) : miss) < 1e-9);
        assert_true(fabs(s[0].qd[j]) < 1e-9 && fabs(s[n - 1].qd[j]) < 1e-9); /* at rest at both ends */
    }
    for (int i = 0; i < n; i++) {
        sm_pose3 got = reference_flange(&arm, s[i].q);
        assert_true(dist3(got.p, pose->p) < 1e-9);
        for (int a = 0; a < 3; a++)
            for (int b = 0; b < 3; b++)
                assert_true(fabs(got.R.m[a][b] - pose->R.m[a][b]) < 1e-9);
        assert_true(fabs(remainder(reference_arm_angle(&arm, s[i].q) - s[i].theta_g, SM_TWO_PI)) < 1e-9);
        assert_int_equal(s[i].flags, 0u);
        for (int k = 0; k < 8 && i + 1 < n; k++) {
            double r = s[i].r + (s[i + 1].r - s[i].r) * k / 8.0;
            judge(req, pose, psi_at(s[0].theta_g, s[n - 1].theta_g, 0.0, r), prev, &v);
        }
    }
    assert_clear(&v);
}

/* A 2 cm sphere the forearm meets a third of the way along
 * srs-elbow-obstacle's path (without its own sphere or limits) at the
 * start's arm angle, whatever a6 within +-40: neither the plan as asked
 * nor another label of psi_final clears it.  (With a6 kept to +-20 the one
 * repair there passes q6 within 0.009 of zero, where q7 swings 1.1 rad
 * between two samples: the label check below would fail it.)  Repair turns the elbow at B0
 * first and at Bn last: both self-motions hold the flange and are clear,
 * the path between them re-checked densely, all by the test's own
 * kinematics, one clock from the first pre-sample to the last post-sample. */
static void test_repair_by_self_motion(void **state)
{
    (void)state;
    sm_json_request in;
    sm_result res, plain;
    sm_obstacle3 sphere = {.kind = SM_OBSTACLE3_SPHERE, .center = {-0.4131836561028464, 0.2769626020504754,
                                                                   0.5460528815375433}, .radius = 0.02};
    plan_blocked("srs-elbow-obstacle", &sphere, 40.0, SM_REPAIR_SELF_MOTION, &in, &plain, &res);
    assert_true(res.num_pre_samples > 0 && res.num_post_samples > 0 && res.violations == 0);
    assert_non_null(strstr(res.message, "repaired by self-motion"));
    assert_true(res.theta_g_initial != plain.theta_g_initial);
    sm_pose3 b0 = path_pose(&in.req, 0.0), bn = path_pose(&in.req, 1.0);
    check_self_motion(&in.req, res.pre_samples, res.num_pre_samples, &b0, in.req.srs.q_initial, res.samples[0].q, 0);
    check_self_motion(&in.req, res.post_samples, res.num_post_samples, &bn, res.samples[res.num_samples - 1].q,
                      in.req.srs.q_final, 1);
    assert_true(fabs(res.pre_samples[0].theta_g - plain.theta_g_initial) < 1e-12);
    assert_true(fabs(res.post_samples[res.num_post_samples - 1].theta_g - plain.theta_g_final) < 1e-12);
    verdict v;
    dense_check_from(&in.req, &res, res.pre_samples[res.num_pre_samples - 1].q, 8, &v);
    assert_clear(&v);
    assert_true(res.pre_samples[res.num_pre_samples - 1].t == 0.0 && res.post_samples[0].t == res.duration);
    sm_result_free(&res);
    sm_result_free(&plain);

    /* With the iiwa's velocity limits and the shortest duration: each
     * self-motion runs at its own shortest, every sample of all three
     * within the limits.  With a duration too short for a turn's share
     * (2e-6 s), a plan still, not "out of memory". */
    static const double vmax[7] = {1.48, 1.48, 1.75, 1.31, 2.27, 2.36, 2.36}, amax[7] = {1e9, 1e9, 1e9, 1e9, 1e9, 1e9, 1e9};
    in.req.auto_duration = 1;
    in.req.has_velocity_limits = 1;
    memcpy(in.req.srs.velocity_max, vmax, sizeof vmax);
    sm_planner_solve(planner, &in.req, &res);
    assert_int_equal(res.status, SM_OK);
    assert_true(res.repair == SM_REPAIR_SELF_MOTION && res.num_pre_samples > 0);
    assert_true(rate_ratio(res.pre_samples, res.num_pre_samples, vmax, amax) <= 1.0);
    assert_true(rate_ratio(res.samples, res.num_samples, vmax, amax) <= 1.0);
    assert_true(rate_ratio(res.post_samples, res.num_post_samples, vmax, amax) <= 1.0);
    sm_result_free(&res);
    in.req.auto_duration = 0;
    in.req.has_velocity_limits = 0;
    in.req.duration = 2e-6;
    sm_planner_solve(planner, &in.req, &res);
    assert_true(res.status == SM_OK || res.status == SM_INFEASIBLE);
    sm_result_free(&res);
    sm_json_request_free(&in);
}

/* Distance from p to a box (center c, half extents h, axes R's columns). */
static double point_box_distance(sm_vec3 p, const sm_obstacle3 *o, const sm_mat3 *R)
{
    sm_vec3 d = minus(p, o->center);
    const double h[3] = {o->half_extents.x, o->half_extents.y, o->half_extents.z};
    double out2 = 0.0;
    for (int k = 0; k < 3; k++) {
        double along = d.x * R->m[0][k] + d.y * R->m[1][k] + d.z * R->m[2][k], excess = fabs(along) - h[k];
        out2 += excess > 0.0 ? excess * excess : 0.0;
    }
    return sqrt(out2);
}

/* A rotated box where the case's sphere is: the plan avoids it (points
 * every millimetre of each link, at 8 points a span, clear of it), and
 * the hull of the box's eight corners gives the same plan. */
static void test_box_and_hull(void **state)
{
    (void)state;
    char text[8192], hull[2048];
    const double c[3] = {-0.17345578894003144, 0.3982439296174395, 0.5365245461968996}, h[3] = {0.02, 0.015, 0.01};
    const double rpy[3] = {0.3, -0.2, 0.7};
    sm_obstacle3 box = {.kind = SM_OBSTACLE3_BOX, .center = {c[0], c[1], c[2]}, .half_extents = {h[0], h[1], h[2]},
                        .rpy = {rpy[0], rpy[1], rpy[2]}};
    sm_shape3 shape;
    sm_shape3_of(&box, &shape);
    size_t used = (size_t)snprintf(hull, sizeof hull, "{\"kind\": \"hull\", \"vertices\": [");
    for (int k = 0; k < 8; k++) {
        double s[3] = {k & 1 ? 1 : -1, k & 2 ? 1 : -1, k & 4 ? 1 : -1}, v[3];
        for (int a = 0; a < 3; a++)
            v[a] = c[a] + shape.R.m[a][0] * s[0] * h[0] + shape.R.m[a][1] * s[1] * h[1] + shape.R.m[a][2] * s[2] * h[2];
        used += (size_t)snprintf(hull + used, sizeof hull - used, "%s[%.17g, %.17g, %.17g]", k ? ", " : "", v[0], v[1], v[2]);
    }
    snprintf(hull + used, sizeof hull - used, "]}");
    sm_json_request a, b;
    sm_result ra, rb;
    snprintf(text, sizeof text,
             "{\"robot\": \"iiwa14\", %s, \"obstacles\": [{\"kind\": \"box\", \"center\": [%.17g, %.17g, %.17g], "
             "\"half_extents\": [%g, %g, %g], \"rpy\": [%g, %g, %g]}]}",
             ELBOW_CASE_KEYS, c[0], c[1], c[2], h[0], h[1], h[2], rpy[0], rpy[1], rpy[2]);
    plan_json(text, &a, &ra);
    snprintf(text, sizeof text, "{\"robot\": \"iiwa14\", %s, \"obstacles\": [%s]}", ELBOW_CASE_KEYS, hull);
    plan_json(text, &b, &rb);
    assert_int_equal(ra.status, SM_OK);
    assert_int_equal(rb.status, SM_OK);
    assert_true(fabs(ra.a6) > 1.0); /* it had to go around */
    assert_true(fabs(ra.a6 - rb.a6) < 1e-9); /* measured: the same bits */
    sm_srs arm = arm_of(&a.req);
    motion m = motion_of(&a.req, &ra);
    for (int i = 0; i + 1 < ra.num_samples; i++)
        for (int k = 0; k < 8; k++) {
            double r = sample_r(&a.req, i) + (sample_r(&a.req, i + 1) - sample_r(&a.req, i)) * k / 8.0, q[7];
            sm_pose3 pose = path_pose(&a.req, r);
            reference_ik(&arm, &pose, psi_at(ra.theta_g_initial, ra.theta_g_final, ra.a6, r), m.gc, q);
            sm_vec3 pts[5];
            reference_points(&arm, q, pts);
            for (int l = 0; l < 4; l++) {
                double len = dist3(pts[l], pts[l + 1]);
                for (double t = 0; t <= len; t += 1e-3) {
                    sm_vec3 p = {pts[l].x + (pts[l + 1].x - pts[l].x) * t / len,
                                 pts[l].y + (pts[l + 1].y - pts[l].y) * t / len,
                                 pts[l].z + (pts[l + 1].z - pts[l].z) * t / len};
                    assert_true(point_box_distance(p, &box, &shape.R) > a.req.srs.link_radius[l] + a.req.clearance - 1e-9);
                }
            }
        }
    sm_result_free(&ra);
    sm_result_free(&rb);
    sm_json_request_free(&a);
    sm_json_request_free(&b);
}

/* The natural cubic spline through four values at knots u, in its
 * textbook form: second derivatives M1, M2 from the two continuity
 * equations (M0 = M3 = 0), then each piece from its ends' values and M. */
static double natural_spline4(const double y[4], const double u[4], double x)
{
    double h[3] = {u[1] - u[0], u[2] - u[1], u[3] - u[2]};
    double b1 = 6.0 * ((y[2] - y[1]) / h[1] - (y[1] - y[0]) / h[0]);
    double b2 = 6.0 * ((y[3] - y[2]) / h[2] - (y[2] - y[1]) / h[1]);
    double a11 = 2.0 * (h[0] + h[1]), a12 = h[1], a22 = 2.0 * (h[1] + h[2]), det = a11 * a22 - a12 * a12;
    double M[4] = {0.0, (b1 * a22 - a12 * b2) / det, (a11 * b2 - a12 * b1) / det, 0.0};
    int j = x < u[1] ? 0 : x < u[2] ? 1 : 2;
    double hj = h[j], l = u[j + 1] - x, rgt = x - u[j];
    return M[j] * l * l * l / (6.0 * hj) + M[j + 1] * rgt * rgt * rgt / (6.0 * hj) +
           (y[j] / hj - M[j] * hj / 6.0) * l + (y[j + 1] / hj - M[j + 1] * hj / 6.0) * rgt;
}

/* Through the natural spline's waypoints, by their 3-D chord-length knots:
 * every sample's flange on the spline written out here. */
static void test_spline_path(void **state)
{
    (void)state;
    sm_json_request in;
    sm_result res;
    assert_true(load_srs_case("srs-free", &in));
    sm_srs_request *s = &in.req.srs;
    sm_vec3 w[4] = {s->points[0], bezier3(s->points, 4, 0.3), bezier3(s->points, 4, 0.7), s->points[3]};
    memcpy(s->points, w, sizeof w);
    in.req.path_kind = SM_PATH_SPLINE;
    in.req.solver = SM_SOLVER_EXACT;
    sm_planner_solve(planner, &in.req, &res);
    assert_int_equal(res.status, SM_OK);
    double knot[4] = {0}, total = 0;
    for (int k = 1; k < 4; k++)
        knot[k] = total += dist3(w[k - 1], w[k]);
    sm_path3 path;
    sm_path3_init(&path, SM_PATH_SPLINE, w, 4);
    for (int k = 0; k < 4; k++)
        assert_true(dist3(sm_path3_eval(&path, knot[k] / total), w[k]) < 1e-12);
    sm_srs arm = arm_of(&in.req);
    double u[4], xs[4], ys[4], zs[4];
    for (int k = 0; k < 4; k++)
        u[k] = knot[k] / total, xs[k] = w[k].x, ys[k] = w[k].y, zs[k] = w[k].z;
    for (int i = 0; i < res.num_samples; i++) {
        double r = res.samples[i].r;
        sm_vec3 want = {natural_spline4(xs, u, r), natural_spline4(ys, u, r), natural_spline4(zs, u, r)};
        assert_true(dist3(reference_flange(&arm, res.samples[i].q).p, want) < 1e-9);
        assert_true(dist3((sm_vec3){res.samples[i].x, res.samples[i].y, res.samples[i].z}, want) < 1e-12);
    }
    sm_result_free(&res);
    sm_json_request_free(&in);
}

/* The same request and seed: the same bits. */
static void test_deterministic(void **state)
{
    (void)state;
    sm_json_request in;
    sm_result a, b;
    assert_true(load_srs_case("srs-elbow-obstacle", &in));
    in.req.solver = SM_SOLVER_GA_NLOPT;
    in.req.ga.seed = 77;
    sm_planner_solve(planner, &in.req, &a);
    sm_planner_solve(planner, &in.req, &b);
    assert_memory_equal(&a.a6, &b.a6, sizeof a.a6);
    assert_int_equal(a.evaluations, b.evaluations);
    for (int i = 0; i < a.num_samples; i++)
        assert_memory_equal(&a.samples[i], &b.samples[i], sizeof a.samples[i]);
    /* a planner that last planned for the planar arm plans the same bits */
    sm_json_request planar;
    sm_result p;
    assert_true(load_case("paper-I-obstacles", &planar));
    sm_planner_solve(planner, &planar.req, &p);
    sm_result_free(&b);
    sm_planner_solve(planner, &in.req, &b);
    assert_memory_equal(&a.a6, &b.a6, sizeof a.a6);
    assert_int_equal(a.evaluations, b.evaluations);
    sm_planner *fresh = sm_planner_create();
    sm_result c;
    sm_planner_solve(fresh, &in.req, &c);
    assert_memory_equal(&a.a6, &c.a6, sizeof a.a6);
    sm_planner_destroy(fresh);
    sm_result_free(&p);
    sm_result_free(&c);
    sm_json_request_free(&planar);
    sm_result_free(&a);
    sm_result_free(&b);
    sm_json_request_free(&in);
}

/* Labels 2 pi away are the same joints: q6 given as 2 pi - |q6| keeps its
 * global configuration (q6's sign in [-pi, pi]), and the plan starts on it. */
static void test_wrapped_labels(void **state)
{
    (void)state;
    sm_json_request in;
    sm_result res;
    assert_true(load_srs_case("srs-elbow-obstacle", &in));
    in.req.has_joint_limits = 0;
    in.req.robot = SM_ROBOT_SRS; /* its lengths are the iiwa14's, set from the case */
    in.req.srs.q_initial[5] += SM_TWO_PI;
    in.req.srs.q_final[5] += SM_TWO_PI;
    in.req.solver = SM_SOLVER_EXACT;
    sm_planner_solve(planner, &in.req, &res);
    assert_int_equal(res.status, SM_OK);
    assert_int_equal(res.goal, SM_GOAL_REACHED);
    for (int j = 0; j < 7; j++) {
        assert_true(fabs(res.samples[0].q[j] - in.req.srs.q_initial[j]) < 1e-3);
        assert_true(fabs(res.q_final[j] - in.req.srs.q_final[j]) < 1e-3);
    }
    sm_result_free(&res);
    sm_json_request_free(&in);
}

static void assert_refused(const char *text, const char *field)
{
    sm_json_request in;
    sm_result res;
    char msg[SM_MESSAGE_LEN];
    if (read_request(text, &in, msg, sizeof msg)) {
        sm_planner_solve(planner, &in.req, &res);
        assert_int_equal(res.status, SM_INVALID);
        snprintf(msg, sizeof msg, "%s", res.message);
        sm_result_free(&res);
        sm_json_request_free(&in);
    }
    if (strncmp(msg, field, strlen(field)) != 0)
        fail_msg("expected a message about %s, got: %s", field, msg);
}

static void test_bad_input(void **state)
{
    (void)state;
    char text[4096];
    const char *six = "\"q_initial\": [0.1, 0.5, 0.1, 0.9, 0.1, 0.5], \"q_final\": [0.1, 0.5, 0.1, 0.9, 0.1, 0.5, 0], "
                      "\"control_points\": [[0, 0, 1], [0, 0, 0.9]]";
    snprintf(text, sizeof text, "{\"robot\": \"iiwa14\", %s}", six);
    assert_refused(text, "q_initial");
    assert_refused("{\"robot\": \"iiwa14\", \"q_initial\": [0, 0.5, 0, 0.9, 0, 0.5, 0, 0], "
                   "\"q_final\": [0, 0.5, 0, 0.9, 0, 0.5, 0], \"control_points\": [[0, 0, 1], [0, 0, 0.9]]}",
                   "q_initial");
    /* another global configuration at the goal: q4's sign flipped */
    assert_refused("{\"robot\": \"iiwa14\", \"q_initial\": [-0.98, -1.44, -1.04, -0.72, -1.55, -1.39, 0.17], "
                   "\"q_final\": [-0.44, -0.48, -1.43, 1.02, -0.99, -0.67, 0.65], "
                   "\"control_points\": [[0, 0, 1], [0, 0, 0.9]]}",
                   "q_final");
    /* the start pose off the path: q1 turned a little */
    snprintf(text, sizeof text, "{\"robot\": \"iiwa14\", %s}", ELBOW_CASE_KEYS);
    char *q1 = strstr(text, "-0.9829817561622243");
    memcpy(q1, "-0.9729817561622243", 19);
    assert_refused(text, "q_initial: puts the flange at");
    snprintf(text, sizeof text, "{\"robot\": \"iiwa14\", %s, \"links\": [1, 1, 1]}", ELBOW_CASE_KEYS);
    assert_refused(text, "links");
    snprintf(text, sizeof text, "{\"robot\": \"iiwa14\", %s, \"obstacles\": [{\"kind\": \"circle\", \"center\": [0, 0], "
                                "\"radius\": 1}]}", ELBOW_CASE_KEYS);
    assert_refused(text, "obstacles[0].kind");
    snprintf(text, sizeof text, "{\"robot\": \"iiwa14\", %s, \"obstacles\": [{\"kind\": \"sphere\", \"center\": [0, 0, 1], "
                                "\"radius\": -1}]}", ELBOW_CASE_KEYS);
    assert_refused(text, "obstacles[0].radius");
    snprintf(text, sizeof text, "{\"robot\": \"iiwa14\", %s, \"obstacles\": [{\"kind\": \"hull\", \"vertices\": [[0, 0, 1], "
                                "[0, 1, 1], [1, 0, 1]]}]}", ELBOW_CASE_KEYS);
    assert_refused(text, "obstacles[0].vertices");
    snprintf(text, sizeof text, "{\"robot\": \"iiwa14\", %s, \"duration\": \"auto\"}", ELBOW_CASE_KEYS);
    assert_refused(text, "duration"); /* needs a rate limit */
    snprintf(text, sizeof text, "{\"robot\": \"iiwa14\", %s}", ELBOW_CASE_KEYS);
    memcpy(strstr(text, "0.05, 0.04]"), "-0.05,0.04", 10);
    assert_refused(text, "link_radii[2]");
    assert_refused("{\"robot\": \"kuka\", \"q_initial\": [0, 0, 0], \"q_final\": [0, 0, 0], \"control_points\": [[0, 0], [1, 1]]}",
                   "robot");
    assert_refused("{\"robot\": {\"d_bs\": 0.3, \"d_se\": 0.4, \"d_ew\": 0.4}, \"q_initial\": [0, 0.5, 0, 0.9, 0, 0.5, 0], "
                   "\"q_final\": [0, 0.5, 0, 0.9, 0, 0.5, 0], \"control_points\": [[0, 0, 1], [0, 0, 0.9]]}",
                   "robot.d_wf");
    assert_refused("{\"link_radii\": [0.1, 0.1, 0.1, 0.1], \"q_initial\": [0, 0, 0], \"q_final\": [0, 0, 0], "
                   "\"control_points\": [[0, 0], [1, 1]]}",
                   "link_radii");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_reference_optima),
        cmocka_unit_test(test_reference_cases_in_full),
        cmocka_unit_test(test_random_problems),
        cmocka_unit_test(test_map_proofs),
        cmocka_unit_test(test_shortest_duration),
        cmocka_unit_test(test_shortest_duration_near_a_singular_pose),
        cmocka_unit_test(test_repair_by_relabelling),
        cmocka_unit_test(test_repair_by_self_motion),
        cmocka_unit_test(test_rates_against_differences),
        cmocka_unit_test(test_custom_robot),
        cmocka_unit_test(test_limits_either_way),
        cmocka_unit_test(test_rate_limits),
        cmocka_unit_test(test_box_and_hull),
        cmocka_unit_test(test_spline_path),
        cmocka_unit_test(test_deterministic),
        cmocka_unit_test(test_wrapped_labels),
        cmocka_unit_test(test_bad_input),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
