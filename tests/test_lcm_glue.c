/* The LCM glue's decoding of what arrives from the bus: every request and
 * obstacle set encoded from the cases decodes to what was encoded, and every
 * shorter prefix of it is refused, without a leak (the sanitizer build and
 * its leak checker run this too). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <string.h>

#include "sm_lcm.h"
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

int main(void)
{
    sm_lcm_prepare();
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_requests_cut_short_are_refused),
        cmocka_unit_test(test_obstacle_sets_cut_short_are_refused),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
