/* Bézier paths of degree 1 to 15 against the Bernstein sum and finite
 * differences. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include "sm_internal.h"
#include "support.h"

static double binomial(int n, int k)
{
    double c = 1;
    for (int i = 1; i <= k; i++)
        c = c * (n - k + i) / i;
    return c;
}

static sm_vec2 bernstein(const sm_vec2 *b, int count, double r)
{
    int n = count - 1;
    sm_vec2 p = {0, 0};
    for (int k = 0; k <= n; k++) {
        double w = binomial(n, k) * pow(1 - r, n - k) * pow(r, k);
        p.x += w * b[k].x;
        p.y += w * b[k].y;
    }
    return p;
}

static void test_against_bernstein_and_differences(void **state)
{
    (void)state;
    srand(31);
    for (int count = 2; count <= SM_MAX_CONTROL_POINTS; count++)
        for (int trial = 0; trial < 200; trial++) {
            sm_vec2 b[SM_MAX_CONTROL_POINTS], p, d1, d2, up, dn, upd, dnd;
            for (int k = 0; k < count; k++)
                b[k] = (sm_vec2){uniform(-100, 100), uniform(-100, 100)};
            double r = uniform(0.001, 0.999), h = 1e-5;
            sm_bezier_eval(b, count, r, &p, &d1, &d2);
            sm_vec2 ref = bernstein(b, count, r);
            assert_true(hypot(p.x - ref.x, p.y - ref.y) < 1e-9);
            sm_bezier_eval(b, count, r + h, &up, &upd, NULL);
            sm_bezier_eval(b, count, r - h, &dn, &dnd, NULL);
            double scale1 = hypot(d1.x, d1.y) + 1, scale2 = hypot(d2.x, d2.y) + 1;
            assert_true(hypot((up.x - dn.x) / (2 * h) - d1.x, (up.y - dn.y) / (2 * h) - d1.y) <
                        1e-5 * scale1 * count);
            assert_true(hypot((upd.x - dnd.x) / (2 * h) - d2.x, (upd.y - dnd.y) / (2 * h) - d2.y) <
                        1e-5 * scale2 * count * count);
        }
}

static void test_endpoints_and_line(void **state)
{
    (void)state;
    sm_vec2 b[6] = {{40, -10}, {70, 50}, {20, 50}, {20, -10}, {38, 54}, {60, -10}}, p, d1, d2;
    sm_bezier_eval(b, 6, 0.0, &p, &d1, NULL);
    assert_true(p.x == 40 && p.y == -10);
    assert_true(fabs(d1.x - 5 * 30) < 1e-12 && fabs(d1.y - 5 * 60) < 1e-12);
    sm_bezier_eval(b, 6, 1.0, &p, NULL, NULL);
    assert_true(p.x == 60 && p.y == -10);
    sm_vec2 line[2] = {{1, 2}, {5, -6}};
    sm_bezier_eval(line, 2, 0.25, &p, &d1, &d2);
    assert_true(fabs(p.x - 2) < 1e-15 && fabs(p.y - 0) < 1e-15);
    assert_true(d1.x == 4 && d1.y == -8 && d2.x == 0 && d2.y == 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_against_bernstein_and_differences),
        cmocka_unit_test(test_endpoints_and_line),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
