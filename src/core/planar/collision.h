/* The planar arm's links against obstacles, by libccd (collision.c). */
#ifndef SM_PLANAR_COLLISION_H
#define SM_PLANAR_COLLISION_H

#include <selfmotion/selfmotion.h>

/* A link: the segment a-b inflated by radius; half_length = |b - a| / 2
 * (known in advance for a link, so the broadphase needs no sqrt). */
typedef struct {
    sm_vec2 a, b;
    double radius, half_length;
} sm_capsule;

/* An obstacle with the bounding circle its broadphase uses. */
typedef struct {
    const sm_obstacle *shape;
    sm_vec2 bound_center;
    double bound_radius;
} sm_collider;

/* Checks that a polygon is convex and simple; writes why not. */
int sm_planar_polygon_is_convex(const sm_vec2 *v, int n, char *why, size_t len);
void sm_planar_collider_init(sm_collider *c, const sm_obstacle *shape);
/* Non-zero when the capsule and the obstacle overlap. */
int sm_planar_capsule_hits(const sm_capsule *link, const sm_collider *obstacle);

/* A link over a stretch of motion: the convex hull of its segment at the
 * two ends (a0-b0 and a1-b1), inflated by radius; half_length = |b0 - a0| / 2. */
typedef struct {
    sm_vec2 a0, b0, a1, b1;
    double radius, half_length;
} sm_sweep;

/* Non-zero when the swept hull and the obstacle overlap. */
int sm_planar_sweep_hits(const sm_sweep *sweep, const sm_collider *obstacle);
/* How deep they overlap (0 when they do not), at most the prism height. */
double sm_planar_capsule_penetration(const sm_capsule *link, const sm_collider *obstacle);
/* A lower bound on how far every point of the link can move and the two
 * still overlap (0 when they do not). */
double sm_planar_capsule_depth(const sm_capsule *link, const sm_collider *obstacle);
/* The gap between them, at most 0 when they overlap (a guide, not a
 * proof: libccd decides overlaps). */
double sm_planar_capsule_clearance(const sm_capsule *link, const sm_collider *obstacle);

#endif /* SM_PLANAR_COLLISION_H */
