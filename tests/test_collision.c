/* libccd collisions against plain segment geometry, and polygon
 * validation. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include "sm_internal.h"
#include "support.h"

static int convex(const sm_vec2 *v, int n)
{
    char why[160];
    return sm_polygon_is_convex(v, n, why, sizeof why);
}

static void test_polygon_validation(void **state)
{
    (void)state;
    sm_vec2 ccw[4] = {{0, 0}, {2, 0}, {2, 1}, {0, 1}}, cw[4] = {{0, 0}, {0, 1}, {2, 1}, {2, 0}};
    sm_vec2 arrow[4] = {{0, 0}, {2, 1}, {0, 2}, {1, 1}};
    sm_vec2 star[5] = {{0, 1}, {0.588, -0.809}, {-0.951, 0.309}, {0.951, 0.309}, {-0.588, -0.809}};
    sm_vec2 line[3] = {{0, 0}, {1, 1}, {2, 2}}, dup[4] = {{0, 0}, {1, 0}, {1, 0}, {0, 1}};
    sm_vec2 with_collinear[5] = {{0, 0}, {1, 0}, {2, 0}, {2, 2}, {0, 2}};
    sm_vec2 spike[4] = {{0, 0}, {2, 0}, {1, 0}, {1, 1}};
    assert_true(convex(ccw, 4));
    assert_true(convex(cw, 4));
    assert_true(convex(with_collinear, 5));
    assert_false(convex(arrow, 4));
    assert_false(convex(star, 5));
    assert_false(convex(line, 3));
    assert_false(convex(dup, 4));
    assert_false(convex(spike, 4));
    assert_false(convex(ccw, 2));
}

static sm_obstacle random_polygon(void)
{
    sm_obstacle o = {.kind = SM_OBSTACLE_POLYGON};
    sm_vec2 c = {uniform(-20, 20), uniform(-20, 20)};
    double radius = uniform(1, 10), angle = uniform(0, SM_TWO_PI);
    o.num_vertices = 3 + rand() % 8;
    for (int i = 0; i < o.num_vertices; i++) { /* increasing angles: convex */
        angle += uniform(0.2, SM_TWO_PI / o.num_vertices);
        o.vertices[i] = (sm_vec2){c.x + radius * cos(angle), c.y + radius * sin(angle)};
    }
    if (rand() % 2) /* either orientation */
        for (int i = 0; i < o.num_vertices / 2; i++) {
            sm_vec2 t = o.vertices[i];
            o.vertices[i] = o.vertices[o.num_vertices - 1 - i];
            o.vertices[o.num_vertices - 1 - i] = t;
        }
    return o;
}

static sm_obstacle random_circle(void)
{
    sm_obstacle o = {.kind = SM_OBSTACLE_CIRCLE};
    o.center = (sm_vec2){uniform(-20, 20), uniform(-20, 20)};
    o.radius = uniform(0.5, 10);
    return o;
}

static int overlaps(sm_vec2 a, sm_vec2 b, double radius, const sm_obstacle *o)
{
    return seg_obstacle_dist(a, b, o) < radius;
}

/* A case is ambiguous when moving the capsule by 1e-3 in some direction
 * changes the answer: such near-contacts are test_grazing's. */
static int ambiguous(const sm_capsule *c, const sm_obstacle *o)
{
    static const double shift[4][2] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}};
    int base = overlaps(c->a, c->b, c->radius, o);
    for (int k = 0; k < 4; k++) {
        sm_vec2 a = {c->a.x + 1e-3 * shift[k][0], c->a.y + 1e-3 * shift[k][1]};
        sm_vec2 b = {c->b.x + 1e-3 * shift[k][0], c->b.y + 1e-3 * shift[k][1]};
        if (overlaps(a, b, c->radius, o) != base || overlaps(a, b, c->radius + 1e-3, o) != base)
            return 1;
    }
    return 0;
}

/* The capsule hits the obstacle exactly when its axis comes closer than its
 * radius. */
static void check_random(sm_obstacle (*make)(void), unsigned seed)
{
    srand(seed);
    int hits = 0, misses = 0;
    for (int k = 0; k < 20000; k++) {
        sm_obstacle o = make();
        char why[160];
        if (o.kind == SM_OBSTACLE_POLYGON && !sm_polygon_is_convex(o.vertices, o.num_vertices, why, sizeof why))
            continue;
        sm_capsule c = {{uniform(-20, 20), uniform(-20, 20)}, {0, 0}, k % 4 ? uniform(0, 5) : 0.0, 0};
        double len = uniform(0.5, 30), dir = uniform(0, SM_TWO_PI);
        c.b = (sm_vec2){c.a.x + len * cos(dir), c.a.y + len * sin(dir)};
        c.half_length = 0.5 * len;
        if (ambiguous(&c, &o))
            continue;
        sm_collider col;
        sm_collider_init(&col, &o);
        int expect = overlaps(c.a, c.b, c.radius, &o);
        assert_int_equal(sm_capsule_hits(&c, &col) != 0, expect);
        hits += expect;
        misses += !expect;
    }
    assert_true(hits > 2000 && misses > 2000);
}

static void test_capsule_circle(void **state)
{
    (void)state;
    check_random(random_circle, 41);
}

static void test_capsule_polygon(void **state)
{
    (void)state;
    check_random(random_polygon, 42);
}

/* A zero-radius link crossing a thin polygon, and one just beside it. */
static void test_thin_shapes(void **state)
{
    (void)state;
    sm_obstacle sliver = {.kind = SM_OBSTACLE_POLYGON, .num_vertices = 4,
                          .vertices = {{0, -10}, {0.01, -10}, {0.01, 10}, {0, 10}}};
    sm_collider col;
    sm_collider_init(&col, &sliver);
    sm_capsule across = {{-5, 0}, {5, 0}, 0.0, 5}, beside = {{0.02, -5}, {0.02, 5}, 0.0, 5};
    assert_true(sm_capsule_hits(&across, &col));
    assert_false(sm_capsule_hits(&beside, &col));
    beside.radius = 0.015;
    assert_true(sm_capsule_hits(&beside, &col));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_polygon_validation),
        cmocka_unit_test(test_capsule_circle),
        cmocka_unit_test(test_capsule_polygon),
        cmocka_unit_test(test_thin_shapes),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
