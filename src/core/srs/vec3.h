/* Three-vectors and rotation matrices, inline, for the 3-D arm's files
 * (srs.c, rotation.c); private to the core. */
#ifndef SM_VEC3_H
#define SM_VEC3_H

#include <selfmotion/selfmotion.h>

#include "srs.h"

static inline sm_vec3 sm_v3(double x, double y, double z) { return (sm_vec3){x, y, z}; }
static inline sm_vec3 sm_v3_add(sm_vec3 a, sm_vec3 b) { return sm_v3(a.x + b.x, a.y + b.y, a.z + b.z); }
static inline sm_vec3 sm_v3_sub(sm_vec3 a, sm_vec3 b) { return sm_v3(a.x - b.x, a.y - b.y, a.z - b.z); }
static inline sm_vec3 sm_v3_scale(sm_vec3 a, double s) { return sm_v3(a.x * s, a.y * s, a.z * s); }
static inline sm_vec3 sm_v3_midpoint(sm_vec3 a, sm_vec3 b) { return sm_v3_scale(sm_v3_add(a, b), 0.5); }
static inline double sm_v3_dot(sm_vec3 a, sm_vec3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }

static inline sm_vec3 sm_v3_cross(sm_vec3 a, sm_vec3 b)
{
    return sm_v3(a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x);
}

static inline sm_vec3 sm_m3_column(const sm_mat3 *m, int j) { return sm_v3(m->m[0][j], m->m[1][j], m->m[2][j]); }

static inline sm_mat3 sm_m3_mul(const sm_mat3 *a, const sm_mat3 *b)
{
    sm_mat3 c;
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            c.m[i][j] = a->m[i][0] * b->m[0][j] + a->m[i][1] * b->m[1][j] + a->m[i][2] * b->m[2][j];
    return c;
}

static inline sm_mat3 sm_m3_transpose(const sm_mat3 *a)
{
    sm_mat3 t;
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            t.m[i][j] = a->m[j][i];
    return t;
}

static inline sm_mat3 sm_m3_identity(void) { return (sm_mat3){{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}}; }

#endif /* SM_VEC3_H */
