/* Link-obstacle collisions: a link's capsule and its swept hull decided in
 * the plane (a bounding-circle broadphase, then exact distances); how deep
 * a link is in an obstacle by libccd's MPR on thin prisms; and the planar
 * distances the map's ball proofs are guided by.
 *
 * libccd works in 3-D, so every planar shape becomes a prism of the same
 * half-height: two prisms overlap exactly when their sections do.  A zero
 * height makes MPR miss real overlaps (seen with libccd 2.1), hence
 * PRISM_HALF_HEIGHT.
 * Its yes/no answer rounds at about 1e-2 of a gap on thin links, too coarse
 * for a feasibility boundary, so only the depth comes from it. */
#include <math.h>
#include <stdio.h>

#include <ccd/ccd.h>

#include "collision.h"
#include "core.h"

#define PRISM_HALF_HEIGHT 1.0

static double cross(sm_vec2 a, sm_vec2 b) { return a.x * b.y - a.y * b.x; }
static double dot(sm_vec2 a, sm_vec2 b) { return a.x * b.x + a.y * b.y; }
static sm_vec2 sub(sm_vec2 a, sm_vec2 b)
{
    sm_vec2 d = {a.x - b.x, a.y - b.y};
    return d;
}

/* Convex and simple means: no zero-length edge, every turn the same way (or
 * straight on), and the turns adding up to one full revolution, which rules
 * out star-shaped polygons whose turns all agree. */
int sm_planar_polygon_is_convex(const sm_vec2 *v, int n, char *why, size_t len)
{
    int sign = 0;
    double turning = 0.0;
    if (n < 3) {
        snprintf(why, len, "a polygon needs at least 3 vertices, got %d", n);
        return 0;
    }
    for (int i = 0; i < n; i++) {
        sm_vec2 e1 = sub(v[(i + 1) % n], v[i]), e2 = sub(v[(i + 2) % n], v[(i + 1) % n]);
        double c = cross(e1, e2), scale = sqrt(dot(e1, e1) * dot(e2, e2));
        if (scale == 0.0) {
            snprintf(why, len, "vertices %d and %d coincide", (i + 1) % n,
                     dot(e1, e1) == 0.0 ? i : (i + 2) % n);
            return 0;
        }
        if (fabs(c) <= 1e-12 * scale) {
            if (dot(e1, e2) < 0.0) {
                snprintf(why, len, "the polygon folds back at vertex %d", (i + 1) % n);
                return 0;
            }
            continue;
        }
        if (sign == 0)
            sign = c > 0 ? 1 : -1;
        else if ((c > 0 ? 1 : -1) != sign) {
            snprintf(why, len, "not convex at vertex %d", (i + 1) % n);
            return 0;
        }
        turning += atan2(c, dot(e1, e2));
    }
    if (sign == 0 || fabs(fabs(turning) - SM_TWO_PI) > 1e-6) {
        snprintf(why, len, "%s", sign == 0 ? "the vertices are collinear"
                                           : "the polygon winds around more than once");
        return 0;
    }
    return 1;
}

void sm_planar_collider_init(sm_collider *c, const sm_obstacle *shape)
{
    c->shape = shape;
    if (shape->kind == SM_OBSTACLE_CIRCLE) {
        c->bound_center = shape->center;
        c->bound_radius = shape->radius;
        return;
    }
    sm_vec2 m = {0.0, 0.0};
    for (int i = 0; i < shape->num_vertices; i++) {
        m.x += shape->vertices[i].x;
        m.y += shape->vertices[i].y;
    }
    m.x /= shape->num_vertices;
    m.y /= shape->num_vertices;
    double r2 = 0.0;
    for (int i = 0; i < shape->num_vertices; i++) {
        sm_vec2 d = sub(shape->vertices[i], m);
        r2 = fmax(r2, dot(d, d));
    }
    c->bound_center = m;
    c->bound_radius = sqrt(r2);
}

/* The support point of a prism is its section's support point in the
 * direction's xy part, at the top or bottom face as dir.z says. */
static void prism_point(sm_vec2 p, const ccd_vec3_t *dir, ccd_vec3_t *out)
{
    ccdVec3Set(out, p.x, p.y, ccdVec3Z(dir) >= 0.0 ? PRISM_HALF_HEIGHT : -PRISM_HALF_HEIGHT);
}

/* Adds radius times the unit xy part of dir: the support of a disc. */
static sm_vec2 inflate(sm_vec2 p, double radius, const ccd_vec3_t *dir)
{
    double dx = ccdVec3X(dir), dy = ccdVec3Y(dir), n = sqrt(dx * dx + dy * dy);
    if (n > 0.0) {
        p.x += radius * dx / n;
        p.y += radius * dy / n;
    }
    return p;
}

static void capsule_support(const void *obj, const ccd_vec3_t *dir, ccd_vec3_t *out)
{
    const sm_capsule *c = obj;
    sm_vec2 d = {ccdVec3X(dir), ccdVec3Y(dir)};
    sm_vec2 end = dot(c->a, d) >= dot(c->b, d) ? c->a : c->b;
    prism_point(inflate(end, c->radius, dir), dir, out);
}

static void capsule_center(const void *obj, ccd_vec3_t *out)
{
    const sm_capsule *c = obj;
    ccdVec3Set(out, 0.5 * (c->a.x + c->b.x), 0.5 * (c->a.y + c->b.y), 0.0);
}

static void obstacle_support(const void *obj, const ccd_vec3_t *dir, ccd_vec3_t *out)
{
    const sm_obstacle *o = ((const sm_collider *)obj)->shape;
    if (o->kind == SM_OBSTACLE_CIRCLE) {
        prism_point(inflate(o->center, o->radius, dir), dir, out);
        return;
    }
    sm_vec2 d = {ccdVec3X(dir), ccdVec3Y(dir)};
    int best = 0;
    double best_dot = dot(o->vertices[0], d);
    for (int i = 1; i < o->num_vertices; i++) {
        double h = dot(o->vertices[i], d);
        if (h > best_dot) {
            best_dot = h;
            best = i;
        }
    }
    prism_point(o->vertices[best], dir, out);
}

static void obstacle_center(const void *obj, ccd_vec3_t *out)
{
    const sm_collider *c = obj;
    ccdVec3Set(out, c->bound_center.x, c->bound_center.y, 0.0);
}

static double orient(sm_vec2 a, sm_vec2 b, sm_vec2 c) { return cross(sub(b, a), sub(c, a)); }

/* Squared distance from point c to segment a-b. */
static double segment_point_dist2(sm_vec2 a, sm_vec2 b, sm_vec2 c)
{
    sm_vec2 ab = sub(b, a), ac = sub(c, a);
    double len2 = dot(ab, ab), t = len2 > 0.0 ? dot(ac, ab) / len2 : 0.0;
    t = t < 0.0 ? 0.0 : t > 1.0 ? 1.0 : t;
    sm_vec2 d = {ac.x - t * ab.x, ac.y - t * ab.y};
    return dot(d, d);
}

/* MPR of a link shape (support1, center1) against an obstacle; size is
 * the two shapes' extent together. */
static void init_mpr(ccd_t *ccd, ccd_support_fn support1, ccd_center_fn center1, double size)
{
    CCD_INIT(ccd);
    ccd->support1 = support1;
    ccd->support2 = obstacle_support;
    ccd->center1 = center1;
    ccd->center2 = obstacle_center;
    /* The default boundary tolerance (1e-4, absolute) lets a link graze an
     * obstacle by about that much and still pass, and the GA's optimum lies
     * exactly on such a boundary.  1e-11 of the shapes' size stays clear of
     * rounding, so MPR still terminates, and costs a few more iterations. */
    ccd->mpr_tolerance = 1e-11 * size;
}

static void init_ccd(ccd_t *ccd, const sm_capsule *link, const sm_collider *obstacle)
{
    init_mpr(ccd, capsule_support, capsule_center, 2.0 * link->half_length + link->radius + obstacle->bound_radius);
}

/* Squared distance between segments a-b and c-d: 0 when they cross, else
 * the nearest of their ends to the other segment. */
static double segment_segment_dist2(sm_vec2 a, sm_vec2 b, sm_vec2 c, sm_vec2 d)
{
    double o1 = orient(a, b, c), o2 = orient(a, b, d), o3 = orient(c, d, a), o4 = orient(c, d, b);
    if (((o1 > 0.0) != (o2 > 0.0)) && ((o3 > 0.0) != (o4 > 0.0)))
        return 0.0;
    double d2 = segment_point_dist2(a, b, c), e2;
    if ((e2 = segment_point_dist2(a, b, d)) < d2)
        d2 = e2;
    if ((e2 = segment_point_dist2(c, d, a)) < d2)
        d2 = e2;
    if ((e2 = segment_point_dist2(c, d, b)) < d2)
        d2 = e2;
    return d2;
}

/* How deep p lies inside the convex polygon: its distance to the nearest
 * edge's line, negative outside. */
static double inside_depth(const sm_obstacle *o, sm_vec2 p)
{
    double depth = INFINITY, sign = 0.0;
    for (int i = 0; i < o->num_vertices && sign == 0.0; i++) {
        double c = cross(sub(o->vertices[(i + 1) % o->num_vertices], o->vertices[i]),
                         sub(o->vertices[(i + 2) % o->num_vertices], o->vertices[(i + 1) % o->num_vertices]));
        sign = c > 0.0 ? 1.0 : c < 0.0 ? -1.0 : 0.0; /* the polygon's orientation */
    }
    for (int i = 0; i < o->num_vertices; i++) {
        sm_vec2 a = o->vertices[i], e = sub(o->vertices[(i + 1) % o->num_vertices], a);
        double len = sqrt(dot(e, e));
        depth = fmin(depth, sign * cross(e, sub(p, a)) / len);
    }
    return depth;
}

/* A capsule overlaps a convex polygon when its segment starts inside it or
 * comes within the radius of an edge (crossing one included). */
static int capsule_polygon_overlap(const sm_capsule *link, const sm_obstacle *o)
{
    if (inside_depth(o, link->a) >= 0.0)
        return 1;
    double r2 = link->radius * link->radius;
    for (int i = 0; i < o->num_vertices; i++)
        if (segment_segment_dist2(link->a, link->b, o->vertices[i], o->vertices[(i + 1) % o->num_vertices]) <= r2)
            return 1;
    return 0;
}

/* Broadphase in two steps against the obstacle's bounding circle: the
 * link's own bounding circle (a few multiplications), then the exact
 * segment-to-centre distance, which is tight for long thin links and, for
 * a circle, the answer.  A polygon is decided in the plane too: on a link
 * of zero radius, a flat prism, MPR reported hits at gaps up to 2e-2. */
int sm_planar_capsule_hits(const sm_capsule *link, const sm_collider *obstacle)
{
    sm_vec2 mid = {0.5 * (link->a.x + link->b.x), 0.5 * (link->a.y + link->b.y)};
    sm_vec2 gap = sub(obstacle->bound_center, mid);
    double reach = link->radius + obstacle->bound_radius;
    double loose = reach + link->half_length;
    if (dot(gap, gap) > loose * loose)
        return 0;
    if (segment_point_dist2(link->a, link->b, obstacle->bound_center) > reach * reach)
        return 0;
    return obstacle->shape->kind == SM_OBSTACLE_CIRCLE || capsule_polygon_overlap(link, obstacle->shape);
}

/* Inside or on the triangle; a degenerate triangle errs towards inside. */
static int in_triangle(sm_vec2 a, sm_vec2 b, sm_vec2 c, sm_vec2 p)
{
    double o1 = orient(a, b, p), o2 = orient(b, c, p), o3 = orient(c, a, p);
    return (o1 >= 0.0 && o2 >= 0.0 && o3 >= 0.0) || (o1 <= 0.0 && o2 <= 0.0 && o3 <= 0.0);
}

static int in_hull(const sm_vec2 p[4], sm_vec2 c)
{
    return in_triangle(p[0], p[1], p[2], c) || in_triangle(p[0], p[1], p[3], c) || in_triangle(p[0], p[2], p[3], c) ||
           in_triangle(p[1], p[2], p[3], c);
}

/* Squared distance from c to the hull of the sweep's four ends: 0 inside,
 * else the nearest of the six segments between them (the hull's edges are
 * among them, and all of them lie in the hull). */
static double hull_point_dist2(const sm_sweep *s, sm_vec2 c)
{
    const sm_vec2 p[4] = {s->a0, s->b0, s->a1, s->b1};
    if (in_hull(p, c))
        return 0.0;
    double d2 = INFINITY;
    for (int i = 0; i < 4; i++)
        for (int j = i + 1; j < 4; j++) {
            double dij = segment_point_dist2(p[i], p[j], c);
            d2 = dij < d2 ? dij : d2;
        }
    return d2;
}

/* The hull of the sweep's four ends, inflated, against a convex polygon: a
 * polygon vertex inside the hull, a hull end inside the polygon, or one of
 * the six segments between the ends (the hull's edges among them) within
 * the radius of an edge.  In the plane, as for a capsule: MPR on a hull
 * that is nearly a segment (a link that hardly moves) reported false hits. */
static int hull_polygon_overlap(const sm_sweep *s, const sm_obstacle *o)
{
    const sm_vec2 p[4] = {s->a0, s->b0, s->a1, s->b1};
    if (inside_depth(o, p[0]) >= 0.0)
        return 1;
    for (int k = 0; k < o->num_vertices; k++)
        if (in_hull(p, o->vertices[k]))
            return 1;
    double r2 = s->radius * s->radius;
    for (int i = 0; i < 4; i++)
        for (int j = i + 1; j < 4; j++)
            for (int k = 0; k < o->num_vertices; k++)
                if (segment_segment_dist2(p[i], p[j], o->vertices[k], o->vertices[(k + 1) % o->num_vertices]) <= r2)
                    return 1;
    return 0;
}

/* Broadphase: the hull lies within e of the first segment, e being how far
 * the second segment's ends moved (distance to a segment is convex, so no
 * point of the hull is farther), so the capsule around the first segment
 * with radius + e bounds it: its bounding circle first, then the
 * segment-to-centre distance.  Against the obstacle's bounding circle the
 * hull's own distance is exact: conclusive for a circle, a last cheap
 * rejection for a polygon, which hull_polygon_overlap then decides. */
int sm_planar_sweep_hits(const sm_sweep *sweep, const sm_collider *obstacle)
{
    sm_vec2 da = sub(sweep->a1, sweep->a0), db = sub(sweep->b1, sweep->b0);
    double e2a = dot(da, da), e2b = dot(db, db), e = sqrt(e2a > e2b ? e2a : e2b);
    double tight = sweep->radius + obstacle->bound_radius, reach = tight + e;
    double loose = reach + sweep->half_length;
    sm_vec2 mid = {0.5 * (sweep->a0.x + sweep->b0.x), 0.5 * (sweep->a0.y + sweep->b0.y)};
    sm_vec2 gap = sub(obstacle->bound_center, mid);
    if (dot(gap, gap) > loose * loose)
        return 0;
    if (segment_point_dist2(sweep->a0, sweep->b0, obstacle->bound_center) > reach * reach)
        return 0;
    if (hull_point_dist2(sweep, obstacle->bound_center) > tight * tight)
        return 0;
    return obstacle->shape->kind == SM_OBSTACLE_CIRCLE || hull_polygon_overlap(sweep, obstacle->shape);
}

/* A lower bound on how far every point of the link may move and still
 * overlap the obstacle: for a circle, how much nearer its centre the
 * segment is than the two radii together; for a polygon, the capsule's
 * radius less the segment's distance to it, or, where the segment enters
 * it, plus the depth of the deepest of its ends and middle. */
double sm_planar_capsule_depth(const sm_capsule *link, const sm_collider *obstacle)
{
    const sm_obstacle *o = obstacle->shape;
    if (o->kind == SM_OBSTACLE_CIRCLE)
        return fmax(0.0, o->radius + link->radius - sqrt(segment_point_dist2(link->a, link->b, o->center)));
    sm_vec2 mid = {0.5 * (link->a.x + link->b.x), 0.5 * (link->a.y + link->b.y)};
    double inside = fmax(inside_depth(o, link->a), fmax(inside_depth(o, link->b), inside_depth(o, mid)));
    if (inside >= 0.0)
        return link->radius + inside;
    double d2 = INFINITY;
    for (int i = 0; i < o->num_vertices; i++)
        d2 = fmin(d2, segment_segment_dist2(link->a, link->b, o->vertices[i], o->vertices[(i + 1) % o->num_vertices]));
    return d2 == 0.0 ? link->radius : fmax(0.0, link->radius - sqrt(d2));
}

double sm_planar_capsule_clearance(const sm_capsule *link, const sm_collider *obstacle)
{
    const sm_obstacle *o = obstacle->shape;
    if (o->kind == SM_OBSTACLE_CIRCLE)
        return sqrt(segment_point_dist2(link->a, link->b, o->center)) - o->radius - link->radius;
    if (inside_depth(o, link->a) >= 0.0)
        return -link->radius;
    double d2 = INFINITY;
    for (int i = 0; i < o->num_vertices; i++)
        d2 = fmin(d2, segment_segment_dist2(link->a, link->b, o->vertices[i], o->vertices[(i + 1) % o->num_vertices]));
    return sqrt(d2) - link->radius;
}

/* In the prisms' 3-D the shallowest way out may be through a face, so the
 * depth is at most the prism height: a measure of violation, not a
 * distance.  Where MPR misses a grazing hit the planar lower bound stands
 * in. */
double sm_planar_capsule_penetration(const sm_capsule *link, const sm_collider *obstacle)
{
    if (!sm_planar_capsule_hits(link, obstacle))
        return 0.0;
    ccd_t ccd;
    ccd_real_t depth;
    ccd_vec3_t dir, pos;
    init_ccd(&ccd, link, obstacle);
    if (ccdMPRPenetration(link, obstacle, &ccd, &depth, &dir, &pos) != 0)
        return sm_planar_capsule_depth(link, obstacle);
    return depth;
}
