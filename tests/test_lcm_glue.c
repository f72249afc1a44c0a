/* The LCM glue's decoding of what arrives from the bus: every request and
 * obstacle set encoded from the cases decodes to what was encoded, and every
 * shorter prefix of it is refused, without a leak (the sanitizer build and
 * its leak checker run this too).  And the daemon's outbox, which keeps the
 * order of what it is handed but only the newest progress report of each
 * request. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <string.h>

#include "selfmotion_plan_progress_t.h"
#include "sm_lcm.h"
#include "sm_outbox.h"
#include "support.h"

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

static sm_lcm_bytes progress_bytes(int64_t request_id, int generation, int done)
{
    sm_progress p = {.generation = generation, .generations = 100, .best_objective = 3.0 + generation,
                     .best_violations = 0, .evaluations = 40L * generation};
    sm_lcm_bytes b;
    assert_true(sm_lcm_encode_progress(request_id, 1000 + generation, &p, done, &b));
    return b;
}

static sm_lcm_bytes reply_bytes(int64_t request_id)
{
    sm_lcm_bytes b;
    sm_lcm_encode_bare_reply(request_id, 0, 1, SM_LCM_OK, "ok", &b); /* returns the status */
    assert_non_null(b.data);
    return b;
}

/* The item is a progress report for request_id at generation, decoded from
 * its bytes. */
static void assert_progress(const sm_out_item *it, int64_t request_id, int generation, int done)
{
    assert_non_null(it);
    assert_string_equal(it->channel, SM_LCM_CHANNEL_PROGRESS);
    selfmotion_plan_progress_t m;
    assert_true(selfmotion_plan_progress_t_decode(it->bytes.data, 0, it->bytes.size, &m) == it->bytes.size);
    assert_int_equal(m.request_id, request_id);
    assert_int_equal(m.generation, generation);
    assert_int_equal(m.evaluations, 40L * generation);
    assert_int_equal(m.done, done);
    assert_int_equal(it->kind, done ? SM_OUT_PROGRESS_DONE : SM_OUT_PROGRESS);
    selfmotion_plan_progress_t_decode_cleanup(&m);
}

static void assert_reply(const sm_out_item *it, int64_t request_id)
{
    assert_non_null(it);
    assert_string_equal(it->channel, SM_LCM_CHANNEL_TRAJECTORY);
    assert_int_equal(it->kind, SM_OUT_REPLY);
    sm_lcm_reply_info info;
    assert_true(sm_lcm_reply_peek(it->bytes.data, it->bytes.size, &info));
    assert_int_equal(info.request_id, request_id);
    assert_int_equal(info.status, SM_LCM_OK);
}

/* Two requests report 100 and 50 times while the LCM thread is away: it then
 * finds one report for each, the newest, where the first one was, and
 * replies and closing reports in the order they were handed over. */
static void test_outbox_keeps_the_newest_progress(void **state)
{
    (void)state;
    const char *progress = SM_LCM_CHANNEL_PROGRESS, *trajectory = SM_LCM_CHANNEL_TRAJECTORY;
    sm_outbox o = {NULL, NULL};
    for (int g = 1; g <= 100; g++) {
        assert_true(sm_outbox_push_progress(&o, progress, progress_bytes(7, g, 0), 7, 0));
        if (g <= 50)
            assert_true(sm_outbox_push_progress(&o, progress, progress_bytes(8, g, 0), 8, 0));
    }
    assert_true(sm_outbox_push_progress(&o, progress, progress_bytes(7, 100, 1), 7, 1));
    assert_true(sm_outbox_push_reply(&o, trajectory, reply_bytes(7), 7));
    /* The same id again, a new request: its closing report stays. */
    assert_true(sm_outbox_push_progress(&o, progress, progress_bytes(7, 1, 0), 7, 0));
    assert_true(sm_outbox_push_reply(&o, trajectory, reply_bytes(8), 8));

    sm_out_item *all = sm_outbox_take(&o);
    assert_true(sm_outbox_empty(&o) && o.tail == NULL);
    sm_out_item *it = all;
    assert_progress(it, 7, 100, 1);
    assert_progress(it = it->next, 8, 50, 0);
    assert_reply(it = it->next, 7);
    assert_progress(it = it->next, 7, 1, 0);
    assert_reply(it = it->next, 8);
    assert_null(it->next);
    while (all) {
        sm_out_item *next = all->next;
        sm_out_item_free(all);
        all = next;
    }
    /* Taken, it starts again empty. */
    assert_true(sm_outbox_push_progress(&o, progress, progress_bytes(7, 2, 0), 7, 0));
    assert_true(o.head == o.tail && o.head);
    sm_out_item_free(sm_outbox_take(&o));
}

int main(void)
{
    sm_lcm_prepare();
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_requests_cut_short_are_refused),
        cmocka_unit_test(test_obstacle_sets_cut_short_are_refused),
        cmocka_unit_test(test_outbox_keeps_the_newest_progress),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
