/* The seven-joint arm's links against obstacles, by libccd's MPR
 * (collision3.c). */
#ifndef SM_SRS_COLLISION3_H
#define SM_SRS_COLLISION3_H

#include <selfmotion/selfmotion.h>

#include "srs.h"

/* A link's skeleton: the segment a-b, inflated by radius (its own plus the
 * clearance). */
typedef struct {
    sm_vec3 a, b;
    double radius;
} sm_capsule3;

typedef enum { SM_SHAPE3_SPHERE, SM_SHAPE3_BOX, SM_SHAPE3_HULL } sm_shape3_kind;

/* A sphere (center, radius), a box (center, half extents along R's
 * columns) or the convex hull of vertices (not owned). */
typedef struct {
    sm_shape3_kind kind;
    sm_vec3 center, half;
    double radius;
    sm_mat3 R;
    const sm_vec3 *vertices;
    int num_vertices;
} sm_shape3;

/* Whether the link meets the obstacle (touching counts), and how deep it
 * is in it (0 when it is not): both by libccd's MPR. */
int sm_capsule3_hits(const sm_capsule3 *link, const sm_shape3 *obstacle);
double sm_capsule3_penetration(const sm_capsule3 *link, const sm_shape3 *obstacle);

/* The sweep of a link over a stretch of motion: the convex hull of its
 * capsules at the two ends (their radii the same), by MPR. */
int sm_sweep3_hits(const sm_capsule3 *from, const sm_capsule3 *to, const sm_shape3 *obstacle);
/* For a sphere: how far it is from the link (or the sweep), less the
 * radii; negative when they overlap. */
double sm_capsule3_sphere_gap(const sm_capsule3 *link, const sm_shape3 *sphere);
double sm_sweep3_sphere_gap(const sm_capsule3 *from, const sm_capsule3 *to, const sm_shape3 *sphere);
/* The shape of a request's obstacle; a hull's vertices stay the request's. */
void sm_shape3_of(const sm_obstacle3 *o, sm_shape3 *out);
/* A sphere about the shape: its center and radius. */
double sm_shape3_bound(const sm_shape3 *o, sm_vec3 *center);

#endif /* SM_SRS_COLLISION3_H */
