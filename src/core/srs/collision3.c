/* Collision in 3-D, for the seven-joint arm (docs/seven-joint.md §6): a
 * link's skeleton capsule against a sphere, a box (rotated) or a convex
 * hull, each given to libccd as a support function.  MPR answers whether
 * two shapes meet, with a tolerance far tighter than libccd's default (an
 * optimum lies exactly on such a boundary: collision.c says why), and how
 * deep they are, the measure a refinement follows.  A sphere, the common
 * case, is met in closed form instead. */
#include <math.h>

#include <ccd/ccd.h>
#include <ccd/vec3.h>

#include "collision3.h"
#include "srs.h"
#include "vec3.h"

static sm_vec3 from_ccd(const ccd_vec3_t *v) { return sm_v3(ccdVec3X(v), ccdVec3Y(v), ccdVec3Z(v)); }

static void to_ccd(sm_vec3 p, ccd_vec3_t *out) { ccdVec3Set(out, p.x, p.y, p.z); }

/* dir scaled to length r, or 0 for a zero dir (MPR's first probes). */
static sm_vec3 toward(sm_vec3 dir, double r)
{
    double n = sqrt(sm_v3_dot(dir, dir));
    return n > 0.0 ? sm_v3_scale(dir, r / n) : sm_v3(0, 0, 0);
}

static void capsule3_support(const void *obj, const ccd_vec3_t *dir, ccd_vec3_t *out)
{
    const sm_capsule3 *c = obj;
    sm_vec3 d = from_ccd(dir);
    sm_vec3 end = sm_v3_dot(sm_v3_sub(c->b, c->a), d) >= 0.0 ? c->b : c->a;
    to_ccd(sm_v3_add(end, toward(d, c->radius)), out);
}

static void capsule3_center(const void *obj, ccd_vec3_t *out)
{
    const sm_capsule3 *c = obj;
    to_ccd(sm_v3_scale(sm_v3_add(c->a, c->b), 0.5), out);
}

/* The box's corner furthest along dir: its axes are R's columns. */
static sm_vec3 box_support(const sm_shape3 *o, sm_vec3 d)
{
    sm_vec3 p = o->center;
    double half[3] = {o->half.x, o->half.y, o->half.z};
    for (int j = 0; j < 3; j++) {
        sm_vec3 axis = sm_m3_column(&o->R, j);
        p = sm_v3_add(p, sm_v3_scale(axis, sm_v3_dot(axis, d) >= 0.0 ? half[j] : -half[j]));
    }
    return p;
}

static sm_vec3 hull_support(const sm_shape3 *o, sm_vec3 d)
{
    int best = 0;
    for (int i = 1; i < o->num_vertices; i++)
        if (sm_v3_dot(o->vertices[i], d) > sm_v3_dot(o->vertices[best], d))
            best = i;
    return o->vertices[best];
}

static void shape3_support(const void *obj, const ccd_vec3_t *dir, ccd_vec3_t *out)
{
    const sm_shape3 *o = obj;
    sm_vec3 d = from_ccd(dir);
    switch (o->kind) {
    case SM_SHAPE3_SPHERE: to_ccd(sm_v3_add(o->center, toward(d, o->radius)), out); break;
    case SM_SHAPE3_BOX: to_ccd(box_support(o, d), out); break;
    default: to_ccd(hull_support(o, d), out); break;
    }
}

static void shape3_center(const void *obj, ccd_vec3_t *out)
{
    const sm_shape3 *o = obj;
    if (o->kind != SM_SHAPE3_HULL) {
        to_ccd(o->center, out);
        return;
    }
    sm_vec3 c = sm_v3(0, 0, 0);
    for (int i = 0; i < o->num_vertices; i++)
        c = sm_v3_add(c, o->vertices[i]);
    to_ccd(sm_v3_scale(c, 1.0 / o->num_vertices), out);
}

/* A length that bounds the shape, for MPR's relative tolerance. */
static double shape3_size(const sm_shape3 *o)
{
    if (o->kind == SM_SHAPE3_SPHERE)
        return 2.0 * o->radius;
    if (o->kind == SM_SHAPE3_BOX)
        return 2.0 * sqrt(sm_v3_dot(o->half, o->half));
    double size = 0.0;
    for (int i = 1; i < o->num_vertices; i++) {
        sm_vec3 d = sm_v3_sub(o->vertices[i], o->vertices[0]);
        size = fmax(size, sqrt(sm_v3_dot(d, d)));
    }
    return size;
}

static void init_ccd3(ccd_t *ccd, const sm_capsule3 *link, const sm_shape3 *o)
{
    sm_vec3 ab = sm_v3_sub(link->b, link->a);
    CCD_INIT(ccd);
    ccd->support1 = capsule3_support;
    ccd->center1 = capsule3_center;
    ccd->support2 = shape3_support;
    ccd->center2 = shape3_center;
    ccd->mpr_tolerance = 1e-11 * (sqrt(sm_v3_dot(ab, ab)) + 2.0 * link->radius + shape3_size(o));
}

/* ---- spheres in closed form: a sphere meets a capsule (or a sweep)
 * where its center is within the two radii of the segment (or of the
 * segments' hull), a test a few hundred times cheaper than MPR ---- */

static double segment_distance2(sm_vec3 p, sm_vec3 a, sm_vec3 b)
{
    sm_vec3 ab = sm_v3_sub(b, a), ap = sm_v3_sub(p, a);
    double len2 = sm_v3_dot(ab, ab), t = len2 > 0.0 ? sm_v3_dot(ap, ab) / len2 : 0.0;
    t = t < 0.0 ? 0.0 : t > 1.0 ? 1.0 : t;
    sm_vec3 d = sm_v3_sub(ap, sm_v3_scale(ab, t));
    return sm_v3_dot(d, d);
}

/* The squared distance from p to the triangle abc (Ericson, Real-Time
 * Collision Detection, 5.1.5), by the region of the triangle p projects to. */
static double triangle_distance2(sm_vec3 p, sm_vec3 a, sm_vec3 b, sm_vec3 c)
{
    sm_vec3 ab = sm_v3_sub(b, a), ac = sm_v3_sub(c, a), ap = sm_v3_sub(p, a);
    double d1 = sm_v3_dot(ab, ap), d2 = sm_v3_dot(ac, ap);
    if (d1 <= 0.0 && d2 <= 0.0)
        return sm_v3_dot(ap, ap);
    sm_vec3 bp = sm_v3_sub(p, b);
    double d3 = sm_v3_dot(ab, bp), d4 = sm_v3_dot(ac, bp);
    if (d3 >= 0.0 && d4 <= d3)
        return sm_v3_dot(bp, bp);
    double vc = d1 * d4 - d3 * d2;
    if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0)
        return segment_distance2(p, a, b);
    sm_vec3 cp = sm_v3_sub(p, c);
    double d5 = sm_v3_dot(ab, cp), d6 = sm_v3_dot(ac, cp);
    if (d6 >= 0.0 && d5 <= d6)
        return sm_v3_dot(cp, cp);
    double vb = d5 * d2 - d1 * d6;
    if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0)
        return segment_distance2(p, a, c);
    double va = d3 * d6 - d5 * d4;
    if (va <= 0.0 && d4 - d3 >= 0.0 && d5 - d6 >= 0.0)
        return segment_distance2(p, b, c);
    double denom = va + vb + vc;
    if (!(denom > 0.0)) /* a degenerate triangle: its longest edge is it */
        return fmin(segment_distance2(p, a, b), fmin(segment_distance2(p, a, c), segment_distance2(p, b, c)));
    double v = vb / denom, w = vc / denom;
    sm_vec3 d = sm_v3_sub(ap, sm_v3_add(sm_v3_scale(ab, v), sm_v3_scale(ac, w)));
    return sm_v3_dot(d, d);
}

static double volume6(sm_vec3 a, sm_vec3 b, sm_vec3 c, sm_vec3 d)
{
    return sm_v3_dot(sm_v3_sub(b, a), sm_v3_cross(sm_v3_sub(c, a), sm_v3_sub(d, a)));
}

/* The squared distance from p to the hull of four points: 0 inside the
 * tetrahedron, else the nearest of its faces (every point of the hull of
 * four points lies in the hull of three of them, flat or not). */
static double hull4_distance2(sm_vec3 p, const sm_vec3 v[4])
{
    static const int face[4][3] = {{0, 1, 2}, {0, 1, 3}, {0, 2, 3}, {1, 2, 3}};
    double whole = volume6(v[0], v[1], v[2], v[3]);
    if (whole != 0.0) {
        double s0 = volume6(p, v[1], v[2], v[3]), s1 = volume6(v[0], p, v[2], v[3]);
        double s2 = volume6(v[0], v[1], p, v[3]), s3 = volume6(v[0], v[1], v[2], p);
        if ((whole > 0.0 && s0 >= 0.0 && s1 >= 0.0 && s2 >= 0.0 && s3 >= 0.0) ||
            (whole < 0.0 && s0 <= 0.0 && s1 <= 0.0 && s2 <= 0.0 && s3 <= 0.0))
            return 0.0;
    }
    double best = INFINITY;
    for (int k = 0; k < 4; k++)
        best = fmin(best, triangle_distance2(p, v[face[k][0]], v[face[k][1]], v[face[k][2]]));
    return best;
}

static int sphere_within(double distance2, double reach) { return distance2 <= reach * reach; }

int sm_capsule3_hits(const sm_capsule3 *link, const sm_shape3 *o)
{
    ccd_t ccd;
    if (o->kind == SM_SHAPE3_SPHERE)
        return sphere_within(segment_distance2(o->center, link->a, link->b), link->radius + o->radius);
    init_ccd3(&ccd, link, o);
    return ccdMPRIntersect(link, o, &ccd);
}

double sm_capsule3_penetration(const sm_capsule3 *link, const sm_shape3 *o)
{
    ccd_t ccd;
    ccd_real_t depth;
    ccd_vec3_t dir, pos;
    if (o->kind == SM_SHAPE3_SPHERE)
        return fmax(0.0, link->radius + o->radius - sqrt(segment_distance2(o->center, link->a, link->b)));
    init_ccd3(&ccd, link, o);
    if (ccdMPRPenetration(link, o, &ccd, &depth, &dir, &pos) != 0)
        return 0.0;
    return depth;
}

/* The hull of two capsules of one radius is their segments' hull, grown:
 * its support is the further of theirs. */
typedef struct {
    const sm_capsule3 *from, *to;
} sweep3;

static void sweep3_support(const void *obj, const ccd_vec3_t *dir, ccd_vec3_t *out)
{
    const sweep3 *s = obj;
    ccd_vec3_t a, b;
    capsule3_support(s->from, dir, &a);
    capsule3_support(s->to, dir, &b);
    ccdVec3Copy(out, ccdVec3Dot(&a, dir) >= ccdVec3Dot(&b, dir) ? &a : &b);
}

static void sweep3_center(const void *obj, ccd_vec3_t *out)
{
    const sweep3 *s = obj;
    sm_vec3 c = sm_v3_add(sm_v3_add(s->from->a, s->from->b), sm_v3_add(s->to->a, s->to->b));
    to_ccd(sm_v3_scale(c, 0.25), out);
}

int sm_sweep3_hits(const sm_capsule3 *from, const sm_capsule3 *to, const sm_shape3 *o)
{
    ccd_t ccd;
    sweep3 s = {from, to};
    if (o->kind == SM_SHAPE3_SPHERE) {
        const sm_vec3 v[4] = {from->a, from->b, to->a, to->b};
        return sphere_within(hull4_distance2(o->center, v), from->radius + o->radius);
    }
    init_ccd3(&ccd, from, o);
    ccd.support1 = sweep3_support;
    ccd.center1 = sweep3_center;
    return ccdMPRIntersect(&s, o, &ccd);
}

/* R = Rz(yaw) Ry(pitch) Rx(roll). */
static sm_mat3 rpy_rotation(sm_vec3 rpy)
{
    double cr = cos(rpy.x), sr = sin(rpy.x), cp = cos(rpy.y), sp = sin(rpy.y), cy = cos(rpy.z), sy = sin(rpy.z);
    return (sm_mat3){{{cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr},
                      {sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr},
                      {-sp, cp * sr, cp * cr}}};
}

void sm_shape3_of(const sm_obstacle3 *o, sm_shape3 *out)
{
    *out = (sm_shape3){0};
    out->center = o->center;
    if (o->kind == SM_OBSTACLE3_SPHERE) {
        out->kind = SM_SHAPE3_SPHERE;
        out->radius = o->radius;
    } else if (o->kind == SM_OBSTACLE3_BOX) {
        out->kind = SM_SHAPE3_BOX;
        out->half = o->half_extents;
        out->R = rpy_rotation(o->rpy);
    } else {
        out->kind = SM_SHAPE3_HULL;
        out->vertices = o->vertices;
        out->num_vertices = o->num_vertices;
    }
}

double sm_shape3_bound(const sm_shape3 *o, sm_vec3 *center)
{
    if (o->kind != SM_SHAPE3_HULL) {
        *center = o->center;
        return o->kind == SM_SHAPE3_SPHERE ? o->radius : sqrt(sm_v3_dot(o->half, o->half));
    }
    sm_vec3 c = sm_v3(0, 0, 0);
    for (int i = 0; i < o->num_vertices; i++)
        c = sm_v3_add(c, o->vertices[i]);
    c = sm_v3_scale(c, 1.0 / o->num_vertices);
    double r = 0.0;
    for (int i = 0; i < o->num_vertices; i++) {
        sm_vec3 d = sm_v3_sub(o->vertices[i], c);
        r = fmax(r, sqrt(sm_v3_dot(d, d)));
    }
    *center = c;
    return r * (1.0 + 1e-12);
}

double sm_capsule3_sphere_gap(const sm_capsule3 *link, const sm_shape3 *sphere)
{
    return sqrt(segment_distance2(sphere->center, link->a, link->b)) - link->radius - sphere->radius;
}

double sm_sweep3_sphere_gap(const sm_capsule3 *from, const sm_capsule3 *to, const sm_shape3 *sphere)
{
    const sm_vec3 v[4] = {from->a, from->b, to->a, to->b};
    return sqrt(hull4_distance2(sphere->center, v)) - from->radius - sphere->radius;
}
