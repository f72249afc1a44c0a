/* The map against the per-candidate route, which stays the reference (a
 * planner with the map off), on the reference cases and 200 random problems,
 * with and without swept checks, link radius, clearance, joint and rate
 * limits:
 * - what the map calls feasible (its regions, sampled densely) passes the
 *   per-candidate evaluation and, with swept checks, the independent dense
 *   re-check of tests/support/dense.h; every region's points re-checked;
 * - a ball proof holds across its ball and a blocked radius flags its
 *   sample throughout, by the tests' own IK and distances (not the
 *   planner's per-candidate test, which the proofs are built on);
 * - exact agrees with the per-candidate search to SM_BOUNDARY_TOL in a6,
 *   and the feasible band interval by interval;
 * - the GA gives the same bits on every run, and an answer the
 *   per-candidate route finds feasible when it says ok. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <string.h>

#include <cmocka.h>

#include "random_problem.h"
#include "sm_internal.h"
#include "support.h"
#include "planner_fixture.h"
#include "dense.h"

#define PROBLEMS 200

static sm_planner *reference; /* the map off */

static int setup_both(void **state)
{
    reference = sm_planner_create();
    if (!reference)
        return -1;
    sm_planner_set_map(reference, 0);
    return setup(state);
}

static int teardown_both(void **state)
{
    sm_planner_destroy(reference);
    return teardown(state);
}

/* Problem p of the seeded sequence, varied as p says: swept checks on
 * even p, a link radius and a clearance on some, joint or rate limits on
 * a few (where the map is off). */
static void problem(int p, sm_rng *rng, sm_random_problem_t *pr)
{
    sm_random_problem(rng, pr);
    sm_request *req = &pr->req;
    req->swept_checks = p % 2 == 0;
    req->link_radius = p % 3 == 1 ? 0.3 : 0.0;
    req->clearance = p % 5 == 2 ? 0.2 : 0.0;
    if (p % 10 == 3) {
        req->has_joint_limits = 1;
        for (int j = 0; j < 3; j++) {
            req->joint_min[j] = fmin(req->q_initial[j], req->q_final[j]) - 0.6;
            req->joint_max[j] = fmax(req->q_initial[j], req->q_final[j]) + 0.6;
        }
    }
    if (p % 10 == 7) {
        req->has_velocity_limits = 1;
        for (int j = 0; j < 3; j++)
            req->velocity_max[j] = 40.0;
    }
    if (p % 7 == 5) /* small obstacles: thin feasible islands, grazing contacts */
        for (int j = 0; j < req->num_obstacles; j++) {
            sm_obstacle *o = &pr->obstacles[j];
            o->radius *= 0.1;
            sm_vec2 c = {0.0, 0.0};
            for (int k = 0; k < o->num_vertices; k++)
                c.x += o->vertices[k].x / o->num_vertices, c.y += o->vertices[k].y / o->num_vertices;
            for (int k = 0; k < o->num_vertices; k++)
                o->vertices[k] = (sm_vec2){c.x + 0.1 * (o->vertices[k].x - c.x), c.y + 0.1 * (o->vertices[k].y - c.y)};
        }
}

static int per_candidate_feasible(const sm_request *req, double a6)
{
    sm_request plain = *req;
    plain.feasible_intervals = 0;
    sm_result res;
    sm_status st = sm_planner_evaluate(reference, &plain, a6, &res);
    if (st == SM_OK && req->swept_checks)
        assert_holds_throughout(req, &res);
    sm_result_free(&res);
    return st == SM_OK;
}

/* Every region of the planner's map, across all it claims to know (its
 * shadows included), says at each point what the reference says: at its
 * ends, by them and between; returns the points checked. */
static int check_regions(const sm_request *req)
{
    const sm_map *map = sm_planner_map(planner);
    const sm_problem *pb = sm_planner_last_problem(planner);
    int checked = 0;
    for (int k = 0; map && k < map->num_regions; k++) {
        const sm_map_region *r = &map->regions[k];
        const double at[] = {0.0, 1e-9, 1e-6, 0.1, 0.3, 0.5, 0.7, 0.9, 1.0 - 1e-6, 1.0 - 1e-9, 1.0};
        for (int part = 0; part < 3; part++) { /* the lower shadow, the feasible part, the upper shadow */
            double lo = part == 0 ? r->reach[0] : part == 1 ? r->end[0] : r->end[1];
            double hi = part == 0 ? r->end[0] : part == 1 ? r->end[1] : r->reach[1];
            for (size_t i = 0; i < sizeof at / sizeof at[0]; i++) {
                double a6 = at[i] == 1.0 ? hi : lo + (hi - lo) * at[i];
                int says;
                assert_true(sm_map_knows(pb, a6, &says));
                if (says != per_candidate_feasible(req, a6))
                    fail_msg("region [%.12g, %.12g] (core [%.12g, %.12g], reach [%.12g, %.12g]): at %.12g the map "
                             "says %s", r->end[0], r->end[1], r->core[0], r->core[1], r->reach[0], r->reach[1], a6,
                             says ? "feasible" : "infeasible");
                checked++;
            }
        }
    }
    return checked;
}

static void solve_both(sm_request *req, sm_solver solver, sm_result *with, sm_result *without)
{
    req->solver = solver;
    sm_planner_solve(planner, req, with);
    sm_planner_solve(reference, req, without);
    if (with->status != without->status)
        fail_msg("status %d with the map (%s), %d without (%s)", with->status, with->message, without->status,
                 without->message);
}

static int in_band(const sm_result *res, double a6)
{
    for (int i = 0; i < res->num_intervals; i++)
        if (a6 >= res->intervals[i].lo && a6 <= res->intervals[i].hi)
            return 1;
    return 0;
}

/* The bands agree but where the reference's grid stepped over something
 * narrower than the scan resolution; there the per-candidate evaluation,
 * at the middle of each stretch where they disagree, sides with the map.
 * Returns those stretches. */
static int assert_same_band(const sm_request *req, int p, const sm_result *with, const sm_result *without)
{
    double cuts[4 * SM_MAX_INTERVALS + 2];
    int n = 0, missed = 0;
    cuts[n++] = req->ga.a6_min;
    cuts[n++] = req->ga.a6_max;
    for (int i = 0; i < with->num_intervals; i++)
        cuts[n++] = with->intervals[i].lo, cuts[n++] = with->intervals[i].hi;
    for (int i = 0; i < without->num_intervals; i++)
        cuts[n++] = without->intervals[i].lo, cuts[n++] = without->intervals[i].hi;
    for (int i = 1; i < n; i++) /* insertion sort: a few dozen */
        for (int k = i; k > 0 && cuts[k] < cuts[k - 1]; k--) {
            double t = cuts[k];
            cuts[k] = cuts[k - 1];
            cuts[k - 1] = t;
        }
    for (int i = 0; i + 1 < n; i++) {
        double mid = 0.5 * (cuts[i] + cuts[i + 1]);
        if (cuts[i + 1] - cuts[i] <= 2.0 * SM_BOUNDARY_TOL || in_band(with, mid) == in_band(without, mid))
            continue;
        if (cuts[i + 1] - cuts[i] >= req->scan_resolution || per_candidate_feasible(req, mid) != in_band(with, mid))
            fail_msg("problem %d: on [%.12g, %.12g] the map says %s, the reference %s", p, cuts[i], cuts[i + 1],
                     in_band(with, mid) ? "feasible" : "infeasible", in_band(without, mid) ? "feasible" : "infeasible");
        missed++;
    }
    /* and the map's band splits nothing that is feasible */
    for (int i = 0; i + 1 < with->num_intervals; i++) {
        double gap = 0.5 * (with->intervals[i].hi + with->intervals[i + 1].lo);
        if (per_candidate_feasible(req, gap))
            fail_msg("problem %d: the map's band has a gap at %.15g, which is feasible", p, gap);
    }
    return missed;
}

static void test_regions_hold(void **state)
{
    (void)state;
    sm_rng rng;
    sm_rng_seed(&rng, 20261215);
    int points = 0, regions = 0;
    for (int p = 0; p < PROBLEMS; p++) {
        sm_random_problem_t pr;
        problem(p, &rng, &pr);
        pr.req.feasible_intervals = 1; /* the band grows a region over every feasible stretch */
        pr.req.scan_resolution = 0.2;
        sm_result with, without;
        solve_both(&pr.req, SM_SOLVER_GA, &with, &without); /* the GA's regions, then the band's */
        assert_same_band(&pr.req, p, &with, &without);
        const sm_map *map = sm_planner_map(planner);
        regions += map ? map->num_regions : 0;
        assert_true(!map == (pr.req.has_joint_limits || pr.req.has_velocity_limits));
        points += check_regions(&pr.req);
        sm_result_free(&with);
        sm_result_free(&without);
    }
    print_message("%d regions, %d points of them re-checked\n", regions, points);
    assert_true(regions >= 50);
    assert_int_equal(points, 33 * regions); /* 11 points in each of a region's three parts */
}

/* Whether the arm of req at r, with θg of a6, is as a check requires, by
 * the tests' own IK and distances (support.h, dense.h): reachable, off the
 * singular band, every link at least link_radius + clearance from every
 * obstacle, to within slack (negative: a pose on the bar passes). */
static int pose_holds(const sm_request *req, double a6, int sigma, double r, double slack)
{
    const double near[3] = {0.0, 0.0, 0.0};
    double q[3];
    if (!dense_pose(req, a6, sigma, r, near, q) || fabs(sin(q[1])) < SM_SINGULAR_S2)
        return 0;
    sm_arm arm = {req->link_length[0], req->link_length[1], req->link_length[2]};
    return req->num_obstacles == 0 ||
           arm_clearance(&arm, q, 0.0, req->obstacles, req->num_obstacles) >= req->link_radius + req->clearance + slack;
}

/* Check c of pb at a6, as pose_holds sees it: its sample, or with swept
 * checks the motion to the next sample at DENSITY + 1 points. */
static int check_holds_independently(const sm_request *req, const sm_problem *pb, int c, double a6)
{
    int sigma = sm_elbow_branch(req->q_initial), steps = pb->swept ? DENSITY : 0;
    for (int k = 0; k <= steps; k++) {
        double r = steps ? pb->r[c] + (pb->r[c + 1] - pb->r[c]) * k / steps : pb->r[c];
        if (!pose_holds(req, a6, sigma, r, -1e-9))
            return 0;
    }
    return 1;
}

/* A few a6 of each problem: every check's largest ball (a span's with
 * swept checks, else a sample's) holds at points across it, and every
 * sample's blocked radius is flagged across it, both by pose_holds rather
 * than by the planner's own per-candidate test, which the proofs are
 * built on. */
static void test_balls_hold(void **state)
{
    (void)state;
    sm_rng rng;
    sm_rng_seed(&rng, 20261216);
    long balls = 0, blocked = 0;
    for (int p = 0; p < 60; p++) {
        sm_random_problem_t pr;
        problem(p, &rng, &pr);
        pr.req.has_joint_limits = pr.req.has_velocity_limits = 0;
        sm_result scratch;
        const sm_problem *pb = sm_planner_problem(planner, &pr.req, &scratch);
        assert_non_null(pb);
        int sigma = sm_elbow_branch(pr.req.q_initial);
        for (int t = 0; t < 5; t++) {
            double a6 = -200.0 + 400.0 * sm_rng_uniform(&rng);
            for (int c = 0; c < sm_map_check_count(pb); c++) {
                double rho = pb->swept ? sm_span_radius(pb, c, a6, 50.0) : sm_sample_radius(pb, c, a6, 50.0);
                for (double u = -1.0; rho > 0.0 && u <= 1.0; u += 0.25) {
                    if (!check_holds_independently(&pr.req, pb, c, a6 + u * rho))
                        fail_msg("problem %d: check %d's ball of %.9g about %.12g fails at %.12g", p, c, rho, a6,
                                 a6 + u * rho);
                    balls++;
                }
            }
            for (int i = 0; i < pb->num_samples; i++) {
                double rho = fmin(sm_sample_blocked(pb, i, a6), 400.0);
                for (double u = -1.0; rho > 0.0 && u <= 1.0; u += 0.25) {
                    if (pose_holds(&pr.req, a6 + u * rho * (1.0 - 1e-12), sigma, pb->r[i], 1e-9))
                        fail_msg("problem %d: sample %d's blocked radius %.9g about %.12g holds at %.12g", p, i, rho,
                                 a6, a6 + u * rho);
                    blocked++;
                }
            }
        }
    }
    print_message("%ld points in balls, %ld in blocked radii\n", balls, blocked);
    assert_true(balls > 1000 && blocked > 1000);
}

static void test_exact_and_band_agree(void **state)
{
    (void)state;
    sm_rng rng;
    sm_rng_seed(&rng, 20261217);
    int boundaries = 0, intervals = 0, missed = 0;
    for (int p = 0; p < PROBLEMS; p++) {
        sm_random_problem_t pr;
        problem(p, &rng, &pr);
        pr.req.feasible_intervals = 1;
        pr.req.scan_resolution = 0.2; /* the reference's band walks 2000 grid points */
        sm_result with, without;
        solve_both(&pr.req, SM_SOLVER_EXACT, &with, &without);
        if (fabs(with.a6 - without.a6) > SM_BOUNDARY_TOL)
            fail_msg("problem %d: exact a6 %.12g with the map, %.12g without", p, with.a6, without.a6);
        boundaries += with.status == SM_OK && with.a6 != sm_theta_g_best_a6(with.theta_g_initial, with.theta_g_final,
                                                                            pr.req.ga.a6_min, pr.req.ga.a6_max);
        missed += assert_same_band(&pr.req, p, &with, &without);
        intervals += with.num_intervals;
        sm_result_free(&with);
        sm_result_free(&without);
    }
    print_message("exact: %d answers on a boundary; %d feasible intervals, %d stretches narrower than the "
                  "resolution that only the map resolved\n", boundaries, intervals, missed);
    assert_true(boundaries >= 15 && intervals >= 50);
}

static void test_shared_cases_agree(void **state)
{
    (void)state;
    static const char *const cases[] = {"paper-I", "paper-I-obstacles", "paper-II", "paper-II-bad1",
                                        "paper-II-bad2", "every-field", "two-intervals", "both-sides"};
    int total = 0;
    for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
        sm_json_request in;
        assert_true(load_case(cases[c], &in));
        in.req.feasible_intervals = 1;
        sm_result with, without;
        solve_both(&in.req, SM_SOLVER_EXACT, &with, &without);
        assert_true(fabs(with.a6 - without.a6) <= SM_BOUNDARY_TOL);
        assert_int_equal(with.num_intervals, without.num_intervals);
        for (int i = 0; i < with.num_intervals; i++)
            assert_true(fabs(with.intervals[i].lo - without.intervals[i].lo) <= SM_BOUNDARY_TOL &&
                        fabs(with.intervals[i].hi - without.intervals[i].hi) <= SM_BOUNDARY_TOL);
        const sm_map *map = sm_planner_map(planner);
        int regions = map ? map->num_regions : 0, checked = check_regions(&in.req);
        assert_int_equal(checked, 33 * regions);
        assert_true(regions > 0 || !map || with.status != SM_OK); /* a feasible answer's a6 lies in a region */
        total += regions;
        sm_result_free(&with);
        sm_result_free(&without);
        sm_json_request_free(&in);
    }
    assert_true(total >= 5);
}

/* The GA twice on a fresh planner and on one that planned others since:
 * the same bits; an ok answer feasible by the reference. */
static void test_ga_repeats(void **state)
{
    (void)state;
    sm_rng rng;
    sm_rng_seed(&rng, 20261218);
    int ok = 0;
    for (int p = 0; p < 40; p++) {
        sm_random_problem_t pr;
        problem(p, &rng, &pr);
        pr.req.solver = p % 2 ? SM_SOLVER_GA : SM_SOLVER_GA_NLOPT;
        sm_result first, again;
        sm_planner *fresh = sm_planner_create();
        sm_planner_solve(fresh, &pr.req, &first);
        sm_planner_solve(planner, &pr.req, &again);
        assert_memory_equal(&first.a6, &again.a6, sizeof first.a6);
        assert_int_equal(first.evaluations, again.evaluations);
        if (first.status == SM_OK) {
            assert_true(per_candidate_feasible(&pr.req, first.a6));
            ok++;
        }
        sm_result_free(&first);
        sm_result_free(&again);
        sm_planner_destroy(fresh);
    }
    assert_true(ok >= 20);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_shared_cases_agree),
        cmocka_unit_test(test_regions_hold),
        cmocka_unit_test(test_balls_hold),
        cmocka_unit_test(test_exact_and_band_agree),
        cmocka_unit_test(test_ga_repeats),
    };
    return cmocka_run_group_tests(tests, setup_both, teardown_both);
}
