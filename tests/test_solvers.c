/* The three solvers (ga, ga+nlopt, exact) and the feasible band, checked
 * against plain geometry and against the test's own bisection. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include <cmocka.h>

#include "sm_internal.h"
#include "support.h"
#include "planner_fixture.h"

static const sm_solver solvers[] = {SM_SOLVER_GA, SM_SOLVER_GA_NLOPT, SM_SOLVER_EXACT};

static sm_status solve_with(sm_json_request *in, sm_solver solver, uint64_t seed, sm_result *res)
{
    in->req.solver = solver;
    in->req.ga.seed = seed;
    return sm_planner_solve(planner, &in->req, res);
}

static double clearance_at(const sm_json_request *in, double a6)
{
    sm_result res;
    sm_planner_evaluate(planner, &in->req, a6, &res);
    sm_arm arm = {in->req.link_length[0], in->req.link_length[1], in->req.link_length[2]};
    double gap = INFINITY;
    for (int i = 0; i < res.num_samples; i++)
        gap = fmin(gap, arm_clearance(&arm, res.samples[i].q, 0.0, in->obstacles, in->req.num_obstacles));
    sm_result_free(&res);
    return gap;
}

/* docs/method.md §12 for every solver. */
static void test_shared_cases_every_solver(void **state)
{
    (void)state;
    static const struct {
        const char *name;
        sm_status status;
        double a6, tol;
    } cases[] = {{"paper-I", SM_OK, 0.0, 0.01},
                 {"paper-II", SM_OK, 0.0, 0.05},
                 {"paper-I-obstacles", SM_OK, -97.88, 0.05},
                 {"paper-II-bad1", SM_INFEASIBLE, 0, 0},
                 {"paper-II-bad2", SM_INFEASIBLE, 0, 0}};
    for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++)
        for (size_t s = 0; s < 3; s++) {
            sm_json_request in;
            sm_result res;
            assert_true(load_case(cases[c].name, &in));
            assert_int_equal(solve_with(&in, solvers[s], 0, &res), cases[c].status);
            assert_int_equal(res.solver, solvers[s]);
            if (cases[c].status == SM_OK)
                assert_true(fabs(res.a6 - cases[c].a6) < cases[c].tol);
            else
                assert_true(res.flags & SM_FLAG_UNREACHABLE);
            sm_result_free(&res);
            sm_json_request_free(&in);
        }
}

/* exact lands on the boundary to 1e-6: clear there by plain geometry, in
 * contact 1e-6 further toward the unconstrained optimum.  At the samples
 * only, where a pose's clearance decides; test_swept checks the motion. */
static void test_exact_reaches_the_boundary(void **state)
{
    (void)state;
    sm_json_request in;
    sm_result res;
    assert_true(load_case("paper-I-obstacles", &in));
    in.req.swept_checks = 0;
    assert_int_equal(solve_with(&in, SM_SOLVER_EXACT, 0, &res), SM_OK);
    assert_true(fabs(res.a6 - (-97.88)) < 0.01);
    assert_true(clearance_at(&in, res.a6) >= 0.0);
    assert_true(clearance_at(&in, res.a6 + 1e-6) < 0.0);
    /* and it is the best feasible a6: the test's own scan finds none better */
    for (double a6 = res.a6 + 0.01; a6 < 200; a6 += 0.01)
        if (objective_at(&in.req, a6) < res.objective)
            assert_false(feasible_at(planner, &in.req, a6));
    sm_result_free(&res);
    sm_json_request_free(&in);
}

static void test_exact_reports_no_feasible_a6(void **state)
{
    (void)state;
    const char *names[] = {"paper-II-bad1", "paper-II-bad2"};
    for (int c = 0; c < 2; c++) {
        sm_json_request in;
        sm_result res;
        assert_true(load_case(names[c], &in));
        in.req.feasible_intervals = 1;
        assert_int_equal(solve_with(&in, SM_SOLVER_EXACT, 0, &res), SM_INFEASIBLE);
        assert_non_null(strstr(res.message, "scan resolution"));
        assert_int_equal(res.num_intervals, 0);
        sm_result_free(&res);
        sm_json_request_free(&in);
    }
}

/* ga+nlopt is never worse than the GA it starts from. */
static void test_refinement_never_worse(void **state)
{
    (void)state;
    const char *names[] = {"paper-I", "paper-I-obstacles", "paper-II", "two-intervals", "both-sides"};
    int ga_infeasible = 0;
    for (int c = 0; c < 5; c++)
        for (uint64_t seed = 0; seed < 8; seed++)
            for (int tiny = 0; tiny < 2; tiny++) {
                sm_json_request in;
                sm_result ga, refined;
                assert_true(load_case(names[c], &in));
                if (tiny) { /* a GA too small to find the feasible set, often */
                    in.req.ga.population = 4;
                    in.req.ga.generations = 2;
                }
                sm_status st = solve_with(&in, SM_SOLVER_GA, seed, &ga);
                sm_status st2 = solve_with(&in, SM_SOLVER_GA_NLOPT, seed, &refined);
                if (st == SM_OK) {
                    assert_int_equal(st2, SM_OK);
                    assert_true(refined.objective <= ga.objective);
                } else if (st2 != SM_OK) { /* nothing feasible found: the GA's own answer */
                    ga_infeasible++;
                    assert_memory_equal(&refined.a6, &ga.a6, sizeof ga.a6);
                    assert_int_equal(refined.violations, ga.violations);
                } else {
                    ga_infeasible++; /* refinement found a feasible a6: better by the GA's own order */
                    assert_int_equal(refined.violations, 0);
                }
                sm_result_free(&ga);
                sm_result_free(&refined);
                sm_json_request_free(&in);
            }
    assert_true(ga_infeasible > 0); /* the infeasible branch was reached */
}

/* The band of paper-II is about [-102, 56] (docs/method.md §12), its ends bisected:
 * feasible at each end, infeasible 1e-8 beyond. */
static void test_feasible_band(void **state)
{
    (void)state;
    sm_json_request in;
    sm_result res;
    assert_true(load_case("paper-II", &in));
    in.req.feasible_intervals = 1;
    assert_int_equal(solve_with(&in, SM_SOLVER_GA_NLOPT, 0, &res), SM_OK);
    assert_int_equal(res.num_intervals, 1);
    assert_true(res.interval_resolution == SM_DEFAULT_SCAN_RESOLUTION);
    double lo = res.intervals[0].lo, hi = res.intervals[0].hi;
    assert_true(fabs(lo - (-102)) < 0.5 && fabs(hi - 56) < 0.5);
    in.req.feasible_intervals = 0;
    assert_true(feasible_at(planner, &in.req, lo) && feasible_at(planner, &in.req, hi));
    assert_false(feasible_at(planner, &in.req, lo - 1e-8));
    assert_false(feasible_at(planner, &in.req, hi + 1e-8));
    sm_result_free(&res);
    sm_json_request_free(&in);
}

/* exact's answer is the best of the band's interval ends (or of the
 * unconstrained optimum inside one), computed here from the band. */
static double best_from_band(const sm_request *req, const sm_result *band)
{
    const double *qi = req->q_initial, *qf = req->q_final;
    double star = sm_theta_g_best_a6(qi[0] + qi[1] + qi[2], qf[0] + qf[1] + qf[2], req->ga.a6_min, req->ga.a6_max);
    double best = INFINITY;
    for (int i = 0; i < band->num_intervals; i++)
        best = fmin(best, objective_at(req, fmin(band->intervals[i].hi, fmax(band->intervals[i].lo, star))));
    return best;
}

/* Two problems whose feasible sets are separate intervals (tests/cases):
 * two-intervals, drawn by selfmotion-quality, where the better interval is
 * narrow and far from the worse; both-sides, where feasible boundaries lie
 * close on both sides of the unconstrained optimum and the better one is
 * on the side first searched less (their objectives differ by 1.5e-6).
 * exact picks the better end; ga+nlopt, a local method, finds the better
 * interval of two-intervals from most seeds. */
static void test_separate_intervals(void **state)
{
    (void)state;
    const char *names[] = {"two-intervals", "both-sides"};
    for (int c = 0; c < 2; c++) {
        sm_json_request in;
        sm_result band, ex;
        assert_true(load_case(names[c], &in));
        in.req.swept_checks = 0; /* drawn for samples-only checks: swept, both-sides has one interval */
        in.req.feasible_intervals = 1;
        solve_with(&in, SM_SOLVER_EXACT, 0, &band);
        assert_true(band.num_intervals >= 2);
        double best = best_from_band(&in.req, &band);
        in.req.feasible_intervals = 0;
        assert_int_equal(solve_with(&in, SM_SOLVER_EXACT, 0, &ex), SM_OK);
        assert_true(fabs(ex.objective - best) <= 1e-9 * best);
        int found = 0;
        for (uint64_t seed = 0; c == 0 && seed < 8; seed++) {
            sm_result r;
            if (solve_with(&in, SM_SOLVER_GA_NLOPT, seed, &r) == SM_OK)
                found += fabs(r.objective - best) <= 1e-6 * best;
            sm_result_free(&r);
        }
        assert_true(c != 0 || found >= 6);
        sm_result_free(&band);
        sm_result_free(&ex);
        sm_json_request_free(&in);
    }
}

/* The GA stops evaluating a candidate once it cannot survive selection
 * (more flagged samples than the bar allows, or a worse objective than a
 * feasible bar's: then none at all); that must change nothing: the same
 * best a6, bit for bit, and the same finalists, feasible or not, as when
 * every candidate is evaluated in full. */
static void full_cost(void *ctx, const double *a6, const sm_cost *bar, sm_cost *cost)
{
    (void)bar;
    cost->violations = sm_trajectory_evaluate(ctx, a6[0], NULL, INT32_MAX, NULL);
    cost->objective = sm_objective(ctx, a6[0]);
}

static void early_cost(void *ctx, const double *a6, const sm_cost *bar, sm_cost *cost)
{
    cost->objective = sm_objective(ctx, a6[0]);
    int give_up_after = sm_give_up_after(bar, cost->objective);
    cost->violations = give_up_after < 0 ? 0 : sm_trajectory_evaluate(ctx, a6[0], NULL, give_up_after, NULL);
}

static void test_early_exit_changes_nothing(void **state)
{
    (void)state;
    const char *names[] = {"paper-I-obstacles", "paper-II-bad1", "two-intervals"};
    for (int c = 0; c < 3; c++)
        for (uint64_t seed = 0; seed < 4; seed++) {
            sm_json_request in;
            sm_result res;
            assert_true(load_case(names[c], &in));
            in.req.ga.seed = seed;
            in.req.ga.population = seed % 2 ? 7 : 20;
            in.req.ga.selection_rate = seed % 2 ? 0.3 : 0.5;
            sm_problem *pb = (sm_problem *)sm_planner_problem(planner, &in.req, &res);
            assert_non_null(pb);
            sm_ga_outcome full, early;
            sm_ga_space space = {1, {in.req.ga.a6_min}, {in.req.ga.a6_max}};
            sm_ga_minimize(&in.req.ga, &space, full_cost, pb, NULL, NULL, NULL, &full);
            sm_ga_minimize(&in.req.ga, &space, early_cost, pb, NULL, NULL, NULL, &early);
            assert_memory_equal(&full.best_x, &early.best_x, sizeof full.best_x);
            assert_int_equal(full.best.violations, early.best.violations);
            assert_int_equal(full.evaluations, early.evaluations);
            /* The refinement reads the feasible finalists (a partial count
             * orders the others differently, and nothing reads them). */
            assert_int_equal(full.finalists, early.finalists);
            int feasible_full = 0, feasible_early = 0;
            for (int i = 0; i < full.finalists; i++) {
                feasible_full += full.finalist_violations[i] == 0;
                feasible_early += early.finalist_violations[i] == 0;
            }
            assert_int_equal(feasible_full, feasible_early);
            for (int i = 0, k = 0; i < full.finalists; i++) {
                if (full.finalist_violations[i] != 0)
                    continue;
                while (early.finalist_violations[k] != 0)
                    k++;
                assert_memory_equal(full.finalist_x[i], early.finalist_x[k++], sizeof full.finalist_x[i]);
            }
            sm_json_request_free(&in);
        }
}

/* The memo: a candidate bit-identical to one fully costed before is not
 * evaluated again, so a converged run calls the cost function fewer times
 * than it reports evaluations, and (within the paper's budget, which the
 * memo holds) never twice for an a6 whose first count was complete. */
typedef struct {
    const sm_problem *pb;
    long calls;
    double seen[4096];
    int complete[4096];
} call_log;

static void logged_cost(void *ctx, const double *a6, const sm_cost *bar, sm_cost *cost)
{
    call_log *log = ctx;
    for (long k = 0; k < log->calls && k < 4096; k++)
        assert_false(log->seen[k] == a6[0] && log->complete[k]);
    early_cost((void *)log->pb, a6, bar, cost);
    if (log->calls < 4096) {
        log->seen[log->calls] = a6[0];
        log->complete[log->calls] = cost->violations <= sm_give_up_after(bar, cost->objective);
    }
    log->calls++;
}

static void test_memo_spares_repeats(void **state)
{
    (void)state;
    sm_json_request in;
    sm_result res;
    assert_true(load_case("paper-I-obstacles", &in));
    static call_log log;
    log.pb = sm_planner_problem(planner, &in.req, &res);
    assert_non_null(log.pb);
    sm_ga_outcome with_memo, plain;
    sm_ga_space space = {1, {in.req.ga.a6_min}, {in.req.ga.a6_max}};
    sm_ga_minimize(&in.req.ga, &space, logged_cost, &log, NULL, NULL, NULL, &with_memo);
    sm_ga_minimize(&in.req.ga, &space, early_cost, (void *)log.pb, NULL, NULL, NULL, &plain);
    assert_true(log.calls < with_memo.evaluations);
    assert_memory_equal(&with_memo.best_x, &plain.best_x, sizeof plain.best_x);
    sm_json_request_free(&in);
}

/* A feasibility probe starts where the last one found a flag; its answer
 * must be the in-order evaluation's, whatever the probes before it: a6
 * over the whole range in a scrambled order, with swept checks and without. */
static void test_probe_is_in_order_answer(void **state)
{
    (void)state;
    const char *names[] = {"paper-I-obstacles", "paper-II-bad1", "two-intervals", "both-sides"};
    for (int c = 0; c < 4; c++)
        for (int swept = 0; swept < 2; swept++) {
            sm_json_request in;
            sm_result res;
            assert_true(load_case(names[c], &in));
            in.req.swept_checks = swept;
            const sm_problem *pb = sm_planner_problem(planner, &in.req, &res);
            assert_non_null(pb);
            int disagree = 0, feasible = 0;
            for (int k = 0; k < 801; k++) {
                double a6 = -200.0 + 0.5 * (double)((k * 389) % 801); /* each grid point once */
                int full = sm_trajectory_evaluate(pb, a6, NULL, INT32_MAX, NULL);
                int probe = sm_trajectory_evaluate(pb, a6, NULL, 0, NULL);
                disagree += (full == 0) != (probe == 0);
                feasible += full == 0;
            }
            assert_int_equal(disagree, 0);
            assert_true(feasible > 0 || c == 1); /* bad1 is infeasible throughout */
            sm_json_request_free(&in);
        }
}

/* Rates come from the unwrapped labels, to the last bit: with start labels
 * a turn away from (-pi, pi] and a velocity limit bisected onto the
 * in-order evaluation's threshold at some a6, a probe that visited the
 * samples in another order could tip the flag.  The answers must agree. */
static void test_probe_with_rate_limits(void **state)
{
    (void)state;
    for (int swept = 0; swept < 2; swept++)
        for (int at = 0; at < 2; at++) {
            sm_json_request in;
            sm_result res;
            assert_true(load_case("paper-I", &in));
            in.req.q_initial[1] += SM_TWO_PI;
            in.req.q_initial[2] -= SM_TWO_PI;
            in.req.swept_checks = swept;
            in.req.has_velocity_limits = 1;
            in.req.velocity_max[0] = in.req.velocity_max[2] = 1e6;
            double a6 = at ? 90.0 : -120.0, lo = 0.0, hi = 1e6;
            const sm_problem *pb = NULL;
            for (int it = 0; it < 200 && lo < hi; it++) {
                double mid = 0.5 * (lo + hi);
                if (mid == lo || mid == hi)
                    break;
                in.req.velocity_max[1] = mid;
                pb = sm_planner_problem(planner, &in.req, &res);
                assert_non_null(pb);
                if (sm_trajectory_evaluate(pb, a6, NULL, INT32_MAX, NULL))
                    lo = mid;
                else
                    hi = mid;
            }
            for (int side = 0; side < 2; side++) {
                in.req.velocity_max[1] = side ? hi : lo;
                pb = sm_planner_problem(planner, &in.req, &res);
                assert_non_null(pb);
                for (int k = 0; k < 161; k++) {
                    double x = -200.0 + 2.5 * (double)((k * 67) % 161);
                    int full = sm_trajectory_evaluate(pb, x, NULL, INT32_MAX, NULL);
                    assert_int_equal(full == 0, sm_trajectory_evaluate(pb, x, NULL, 0, NULL) == 0);
                }
                int full = sm_trajectory_evaluate(pb, a6, NULL, INT32_MAX, NULL);
                assert_int_equal(full == 0, sm_trajectory_evaluate(pb, a6, NULL, 0, NULL) == 0);
            }
            sm_json_request_free(&in);
        }
}

/* Sets every obstacle's bit in a mask of the problem's mask_words words. */
static void set_every(const sm_planar_problem *planar, uint64_t *mask)
{
    for (int j = 0; j < planar->num_obstacles; j++)
        mask[j / 64] |= UINT64_C(1) << (j % 64);
}

/* The obstacle culling skips only pairs that cannot collide: with every
 * obstacle's bit set, the flags of every sample are the same, with the
 * swept checks and without. */
static void test_culling_is_conservative(void **state)
{
    (void)state;
    const char *names[] = {"paper-I-obstacles", "two-intervals", "both-sides"};
    for (int c = 0; c < 3; c++)
        for (int swept = 0; swept <= 1; swept++) {
            sm_json_request in;
            sm_result res;
            assert_true(load_case(names[c], &in));
            in.req.swept_checks = swept;
            sm_problem *pb = (sm_problem *)sm_planner_problem(planner, &in.req, &res);
            assert_non_null(pb);
            static sm_sample culled[SM_MAX_SAMPLES], all[SM_MAX_SAMPLES];
            sm_planar_problem *planar = pb->arm_state;
            size_t w = (size_t)planar->mask_words;
            for (double a6 = -200; a6 <= 200; a6 += 0.5) {
                sm_trajectory_evaluate(pb, a6, culled, INT32_MAX, NULL);
                set_every(planar, planar->near_base);
                for (int i = 0; i < pb->num_samples; i++) {
                    set_every(planar, planar->near_link2 + i * w);
                    set_every(planar, planar->near_link3 + i * w);
                    set_every(planar, planar->sweep_link2 + i * w);
                    set_every(planar, planar->sweep_link3 + i * w);
                }
                sm_trajectory_evaluate(pb, a6, all, INT32_MAX, NULL);
                for (int i = 0; i < pb->num_samples; i++)
                    assert_int_equal(culled[i].flags, all[i].flags);
                sm_planner_problem(planner, &in.req, &res); /* the masks again */
            }
            sm_json_request_free(&in);
        }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_shared_cases_every_solver),
        cmocka_unit_test(test_exact_reaches_the_boundary),
        cmocka_unit_test(test_exact_reports_no_feasible_a6),
        cmocka_unit_test(test_refinement_never_worse),
        cmocka_unit_test(test_feasible_band),
        cmocka_unit_test(test_separate_intervals),
        cmocka_unit_test(test_early_exit_changes_nothing),
        cmocka_unit_test(test_memo_spares_repeats),
        cmocka_unit_test(test_probe_is_in_order_answer),
        cmocka_unit_test(test_probe_with_rate_limits),
        cmocka_unit_test(test_culling_is_conservative),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
