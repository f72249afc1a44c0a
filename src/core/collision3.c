/* Collision in 3-D, for the seven-joint arm (../shared/SPEC-SRS.md): a
 * link's skeleton capsule against a sphere, a box (rotated) or a convex
 * hull, each given to libccd as a support function.  MPR answers whether
 * two shapes meet, with a tolerance far tighter than libccd's default (an
 * optimum lies exactly on such a boundary: collision.c says why), and how
 * deep they are, the measure a refinement follows.  Not yet behind the
 * planner (issue 22). */
#include <math.h>

#include <ccd/ccd.h>
#include <ccd/vec3.h>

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

int sm_capsule3_hits(const sm_capsule3 *link, const sm_shape3 *o)
{
    ccd_t ccd;
    init_ccd3(&ccd, link, o);
    return ccdMPRIntersect(link, o, &ccd);
}

double sm_capsule3_penetration(const sm_capsule3 *link, const sm_shape3 *o)
{
    ccd_t ccd;
    ccd_real_t depth;
    ccd_vec3_t dir, pos;
    init_ccd3(&ccd, link, o);
    if (ccdMPRPenetration(link, o, &ccd, &depth, &dir, &pos) != 0)
        return 0.0;
    return depth;
}
