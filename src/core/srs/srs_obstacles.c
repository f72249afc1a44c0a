/* The seven-joint arm's links against the problem's obstacles: a
 * broadphase by bounding spheres, then collision3.c's tests. */
#include <math.h>

#include "collision3.h"
#include "srs_model.h"
#include "vec3.h"

/* The broadphase: whether the capsule may touch obstacle j.  A sphere's
 * test is exact and as cheap as any bound (collision3.c); for the others,
 * the spheres about the two. */
static int may_touch(const sm_srs_problem *sp, int j, const sm_capsule3 *c)
{
    if (sp->obstacles[j].kind == SM_SHAPE3_SPHERE)
        return sm_capsule3_hits(c, &sp->obstacles[j]);
    sm_vec3 mid = sm_v3_scale(sm_v3_add(c->a, c->b), 0.5), d = sm_v3_sub(sp->bound_center[j], mid);
    sm_vec3 ab = sm_v3_sub(c->b, c->a);
    double reach = 0.5 * sqrt(sm_v3_dot(ab, ab)) + c->radius + sp->bound_radius[j];
    return sm_v3_dot(d, d) <= reach * reach * (1.0 + 1e-9);
}

int sm_srs_link_hits(const sm_srs_problem *sp, const sm_capsule3 *c)
{
    for (int j = 0; j < sp->num_obstacles; j++)
        if (may_touch(sp, j, c) && (sp->obstacles[j].kind == SM_SHAPE3_SPHERE || sm_capsule3_hits(c, &sp->obstacles[j])))
            return 1;
    return 0;
}

double sm_srs_link_depth(const sm_srs_problem *sp, const sm_capsule3 *c)
{
    double depth = 0.0;
    for (int j = 0; j < sp->num_obstacles; j++)
        if (may_touch(sp, j, c))
            depth = fmax(depth, sm_capsule3_penetration(c, &sp->obstacles[j]));
    return depth;
}


/* The hull of a link's capsules at a span's ends, both grown.  It lies
 * within the capsule between the middles of the ends' chords, grown by
 * half the longer chord: the broadphase's capsule. */
int sm_srs_sweep_hits(const sm_srs_problem *sp, sm_capsule3 from, sm_capsule3 to, double grown)
{
    if (sp->num_obstacles == 0)
        return 0;
    from.radius += grown;
    to.radius += grown;
    sm_vec3 da = sm_v3_sub(to.a, from.a), db = sm_v3_sub(to.b, from.b);
    double half = 0.5 * sqrt(fmax(sm_v3_dot(da, da), sm_v3_dot(db, db))) * (1.0 + 1e-9);
    sm_capsule3 around = {sm_v3_midpoint(from.a, to.a), sm_v3_midpoint(from.b, to.b), from.radius + half};
    for (int j = 0; j < sp->num_obstacles; j++)
        if (may_touch(sp, j, &around) && sm_sweep3_hits(&from, &to, &sp->obstacles[j]))
            return 1;
    return 0;
}
