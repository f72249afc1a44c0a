/* Link and swept-hull collisions against plain segment geometry (support.h),
 * near contact too, and polygon validation. */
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
    return sm_planar_polygon_is_convex(v, n, why, sizeof why);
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
        if (o.kind == SM_OBSTACLE_POLYGON && !sm_planar_polygon_is_convex(o.vertices, o.num_vertices, why, sizeof why))
            continue;
        sm_capsule c = {{uniform(-20, 20), uniform(-20, 20)}, {0, 0}, k % 4 ? uniform(0, 5) : 0.0, 0};
        double len = uniform(0.5, 30), dir = uniform(0, SM_TWO_PI);
        c.b = (sm_vec2){c.a.x + len * cos(dir), c.a.y + len * sin(dir)};
        c.half_length = 0.5 * len;
        if (ambiguous(&c, &o))
            continue;
        sm_collider col;
        sm_planar_collider_init(&col, &o);
        int expect = overlaps(c.a, c.b, c.radius, &o);
        assert_int_equal(sm_planar_capsule_hits(&c, &col) != 0, expect);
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
    sm_planar_collider_init(&col, &sliver);
    sm_capsule across = {{-5, 0}, {5, 0}, 0.0, 5}, beside = {{0.02, -5}, {0.02, 5}, 0.0, 5};
    assert_true(sm_planar_capsule_hits(&across, &col));
    assert_false(sm_planar_capsule_hits(&beside, &col));
    beside.radius = 0.015;
    assert_true(sm_planar_capsule_hits(&beside, &col));
}

/* A zero-radius link passing a polygon's vertex at gaps from 1e-9 to 1e-2,
 * and crossing it by as much: MPR on such a flat prism once reported hits
 * at gaps of 2e-2. */
static void test_grazing_a_vertex(void **state)
{
    (void)state;
    srand(43);
    int checked = 0;
    for (int k = 0; k < 4000; k++) {
        sm_obstacle o = random_polygon();
        if (!convex(o.vertices, o.num_vertices))
            continue;
        sm_collider col;
        sm_planar_collider_init(&col, &o);
        sm_vec2 v = o.vertices[rand() % o.num_vertices], m = col.bound_center;
        double out = hypot(v.x - m.x, v.y - m.y), gap = pow(10.0, -uniform(2, 9)), dir = uniform(-1.2, 1.2);
        sm_vec2 n = {(v.x - m.x) / out, (v.y - m.y) / out}, t = {-n.y, n.x};
        for (int side = -1; side <= 1; side += 2) { /* past the vertex by gap, then into it by gap */
            double d = out + side * gap;
            sm_vec2 c = {m.x + d * n.x, m.y + d * n.y};
            sm_vec2 e = {cos(dir) * t.x + sin(dir) * n.x, cos(dir) * t.y + sin(dir) * n.y};
            sm_capsule link = {{c.x - 10 * e.x, c.y - 10 * e.y}, {c.x + 10 * e.x, c.y + 10 * e.y}, 0.0, 10.0};
            double dist = seg_obstacle_dist(link.a, link.b, &o); /* negative: they cross */
            if (fabs(dist) < 1e-12)
                continue; /* too close to call in doubles */
            assert_int_equal(sm_planar_capsule_hits(&link, &col) != 0, dist < 0.0);
            checked++;
        }
    }
    assert_true(checked > 4000);
}

/* The hull of two poses of a link, inflated, against an obstacle: the
 * nearest of the six segments between the four ends (the hull's edges are
 * among them) unless the obstacle lies inside the hull, a vertex or the
 * centre of it inside one of the four triangles. */
static int in_hull_triangles(const sm_sweep *s, sm_vec2 x)
{
    const sm_vec2 p[4] = {s->a0, s->b0, s->a1, s->b1};
    for (int t = 0; t < 4; t++) {
        sm_vec2 tri[3] = {p[t], p[(t + 1) % 4], p[(t + 2) % 4]};
        if (inside_convex(tri, 3, x))
            return 1;
    }
    return 0;
}

static double hull_gap(const sm_sweep *s, const sm_obstacle *o)
{
    const sm_vec2 p[4] = {s->a0, s->b0, s->a1, s->b1};
    sm_vec2 inner = o->kind == SM_OBSTACLE_CIRCLE ? o->center : o->vertices[0];
    if (in_hull_triangles(s, inner))
        return -1.0;
    double gap = INFINITY;
    for (int i = 0; i < 4; i++)
        for (int j = i + 1; j < 4; j++)
            gap = fmin(gap, seg_obstacle_dist(p[i], p[j], o));
    return gap - s->radius;
}

static void test_sweeps(void **state)
{
    (void)state;
    srand(44);
    int hits = 0, misses = 0;
    for (int k = 0; k < 3000; k++) {
        sm_obstacle o = k % 2 ? random_polygon() : random_circle();
        if (o.kind == SM_OBSTACLE_POLYGON && !convex(o.vertices, o.num_vertices))
            continue;
        sm_sweep s;
        s.a0 = (sm_vec2){uniform(-20, 20), uniform(-20, 20)};
        double len = uniform(0.5, 20), dir = uniform(0, SM_TWO_PI), turn = uniform(-0.5, 0.5);
        s.b0 = (sm_vec2){s.a0.x + len * cos(dir), s.a0.y + len * sin(dir)};
        s.a1 = (sm_vec2){s.a0.x + uniform(-2, 2), s.a0.y + uniform(-2, 2)};
        s.b1 = (sm_vec2){s.a1.x + len * cos(dir + turn), s.a1.y + len * sin(dir + turn)};
        s.radius = k % 3 ? uniform(0, 2) : 0.0;
        s.half_length = 0.5 * len;
        double gap = hull_gap(&s, &o);
        if (fabs(gap) < 1e-3 * (1.0 + len))
            continue;
        sm_collider col;
        sm_planar_collider_init(&col, &o);
        assert_int_equal(sm_planar_sweep_hits(&s, &col) != 0, gap < 0.0);
        hits += gap < 0.0;
        misses += gap >= 0.0;
    }
    assert_true(hits > 300 && misses > 300);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_polygon_validation),
        cmocka_unit_test(test_capsule_circle),
        cmocka_unit_test(test_capsule_polygon),
        cmocka_unit_test(test_thin_shapes),
        cmocka_unit_test(test_grazing_a_vertex),
        cmocka_unit_test(test_sweeps),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
