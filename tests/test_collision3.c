/* The seven-joint arm's link-obstacle tests (collision3.c, libccd's MPR)
 * against references of the test's own: a capsule meets a sphere when its
 * segment comes within the two radii of the center (the exact
 * segment-point distance), a box when the segment comes within the
 * capsule's radius of the box (the point-box distance, exact in the box's
 * frame, minimised densely along the segment), and the convex hull of a
 * box's eight corners as the box.  MPR's depth is never less than the
 * overlap (the least way out).  Random placements near the boundary and
 * away from it; those within the reference's own error of it are left
 * out. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include <cmocka.h>

#include "sm_internal.h"
#include "support.h"

#define TRIALS 3000
#define DENSE 4000

static sm_vec3 v3(double x, double y, double z) { return (sm_vec3){x, y, z}; }

static sm_vec3 lerp(sm_vec3 a, sm_vec3 b, double t)
{
    return v3(a.x + t * (b.x - a.x), a.y + t * (b.y - a.y), a.z + t * (b.z - a.z));
}

static double dist(sm_vec3 a, sm_vec3 b) { return sqrt(pow(a.x - b.x, 2) + pow(a.y - b.y, 2) + pow(a.z - b.z, 2)); }

static double segment_point(sm_vec3 a, sm_vec3 b, sm_vec3 p)
{
    sm_vec3 ab = v3(b.x - a.x, b.y - a.y, b.z - a.z), ap = v3(p.x - a.x, p.y - a.y, p.z - a.z);
    double l2 = ab.x * ab.x + ab.y * ab.y + ab.z * ab.z;
    double t = l2 > 0 ? (ap.x * ab.x + ap.y * ab.y + ap.z * ab.z) / l2 : 0.0;
    return dist(lerp(a, b, fmin(1.0, fmax(0.0, t))), p);
}

/* A rotation from three random angles (z-y-x). */
static sm_mat3 random_rotation(void)
{
    double a = uniform(-SM_PI, SM_PI), b = uniform(-SM_PI, SM_PI), c = uniform(-SM_PI, SM_PI);
    double ca = cos(a), sa = sin(a), cb = cos(b), sb = sin(b), cc = cos(c), sc = sin(c);
    return (sm_mat3){{{ca * cb, ca * sb * sc - sa * cc, ca * sb * cc + sa * sc},
                      {sa * cb, sa * sb * sc + ca * cc, sa * sb * cc - ca * sc},
                      {-sb, cb * sc, cb * cc}}};
}

/* The point's distance to the box: in the box's frame, past each face. */
static double point_box(sm_vec3 p, const sm_shape3 *box)
{
    double d[3] = {p.x - box->center.x, p.y - box->center.y, p.z - box->center.z}, half[3] = {box->half.x, box->half.y,
                                                                                              box->half.z};
    double out2 = 0.0;
    for (int j = 0; j < 3; j++) {
        double local = d[0] * box->R.m[0][j] + d[1] * box->R.m[1][j] + d[2] * box->R.m[2][j];
        double past = fabs(local) - half[j];
        if (past > 0)
            out2 += past * past;
    }
    return sqrt(out2);
}

static double segment_box(sm_vec3 a, sm_vec3 b, const sm_shape3 *box)
{
    double best = INFINITY;
    for (int k = 0; k <= DENSE; k++)
        best = fmin(best, point_box(lerp(a, b, (double)k / DENSE), box));
    return best;
}

static sm_capsule3 random_link(void)
{
    sm_vec3 a = v3(uniform(-0.5, 0.5), uniform(-0.5, 0.5), uniform(-0.5, 0.5));
    sm_vec3 b = v3(a.x + uniform(-0.4, 0.4), a.y + uniform(-0.4, 0.4), a.z + uniform(-0.4, 0.4));
    return (sm_capsule3){a, b, uniform(0.02, 0.12)};
}

static void test_capsules_against_spheres(void **state)
{
    (void)state;
    srand(2026);
    int hits = 0, misses = 0, exact = 0;
    for (int k = 0; k < TRIALS; k++) {
        sm_capsule3 link = random_link();
        /* near the link: a point of its segment, moved up to 0.3 away */
        sm_vec3 on = lerp(link.a, link.b, uniform(-0.2, 1.2));
        sm_shape3 s = {.kind = SM_SHAPE3_SPHERE,
                       .center = v3(on.x + uniform(-0.3, 0.3), on.y + uniform(-0.3, 0.3), on.z + uniform(-0.3, 0.3)),
                       .radius = uniform(0.01, 0.2)};
        double gap = segment_point(link.a, link.b, s.center) - link.radius - s.radius;
        if (fabs(gap) < 1e-9)
            continue;
        int hit = sm_capsule3_hits(&link, &s);
        assert_int_equal(hit, gap < 0);
        hits += hit;
        misses += !hit;
        double depth = sm_capsule3_penetration(&link, &s);
        /* MPR's depth is how far the shapes part along the direction it
         * found: never less than the overlap, the least way out, and often
         * exactly it; a measure to follow, not a distance. */
        if (hit) {
            assert_true(depth >= -gap - 1e-9);
            assert_true(depth <= dist(link.a, link.b) + 2.0 * (link.radius + s.radius));
            exact += fabs(depth + gap) <= 1e-9 * (link.radius + s.radius);
        } else {
            assert_true(depth == 0.0);
        }
    }
    print_message("spheres: %d hits (%d with the exact depth), %d misses\n", hits, exact, misses);
    assert_true(hits > TRIALS / 10 && misses > TRIALS / 10);
}

/* Boxes, and the hull of each box's corners, which must answer as it does. */
static void test_capsules_against_boxes_and_hulls(void **state)
{
    (void)state;
    srand(77);
    int hits = 0, misses = 0;
    for (int k = 0; k < TRIALS / 3; k++) {
        sm_capsule3 link = random_link();
        sm_shape3 box = {.kind = SM_SHAPE3_BOX, .center = v3(uniform(-0.4, 0.4), uniform(-0.4, 0.4), uniform(-0.4, 0.4)),
                         .half = v3(uniform(0.02, 0.25), uniform(0.02, 0.25), uniform(0.02, 0.25)), .R = random_rotation()};
        sm_vec3 corners[8];
        for (int c = 0; c < 8; c++) {
            double s[3] = {c & 1 ? 1 : -1, c & 2 ? 1 : -1, c & 4 ? 1 : -1}, h[3] = {box.half.x, box.half.y, box.half.z};
            corners[c] = box.center;
            for (int j = 0; j < 3; j++) {
                corners[c].x += s[j] * h[j] * box.R.m[0][j];
                corners[c].y += s[j] * h[j] * box.R.m[1][j];
                corners[c].z += s[j] * h[j] * box.R.m[2][j];
            }
        }
        sm_shape3 hull = {.kind = SM_SHAPE3_HULL, .vertices = corners, .num_vertices = 8};
        /* the dense minimum overstates the distance by at most half a step */
        double gap = segment_box(link.a, link.b, &box) - link.radius, err = dist(link.a, link.b) / DENSE;
        if (gap > -1e-9 && gap < err + 1e-9)
            continue;
        int hit = sm_capsule3_hits(&link, &box);
        assert_int_equal(hit, gap < 0);
        assert_int_equal(sm_capsule3_hits(&link, &hull), hit);
        assert_true(hit ? sm_capsule3_penetration(&link, &box) > 0.0 : sm_capsule3_penetration(&link, &box) == 0.0);
        hits += hit;
        misses += !hit;
    }
    assert_true(hits > TRIALS / 30 && misses > TRIALS / 30);
}

/* A link grazing a sphere: on either side of the boundary by 1e-8 of the
 * shapes' size, MPR's tolerance (1e-11 of it) tells them apart. */
static void test_a_graze_is_told_apart(void **state)
{
    (void)state;
    sm_capsule3 link = {v3(-0.3, 0.0, 0.0), v3(0.3, 0.0, 0.0), 0.05};
    for (int side = -1; side <= 1; side += 2) {
        sm_shape3 s = {.kind = SM_SHAPE3_SPHERE, .center = v3(0.1, 0.0, 0.15 + side * 1e-8), .radius = 0.1};
        assert_int_equal(sm_capsule3_hits(&link, &s), side < 0);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_capsules_against_spheres),
        cmocka_unit_test(test_capsules_against_boxes_and_hulls),
        cmocka_unit_test(test_a_graze_is_told_apart),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
