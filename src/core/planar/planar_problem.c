/* The planar arm's per-request state behind its model's setup slot: the
 * path sampled with its derivatives, the obstacles as colliders, and the
 * a6-independent masks of the obstacles each link could reach. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "arm.h"
#include "collision.h"
#include "core.h"
#include "path.h"
#include "planar.h"

/* The planar part of a problem, and the arrays it points into, grown as
 * requests need. */
typedef struct {
    sm_planar_problem pl;
    void *block; /* p, dp, ddp and the four masks, in one allocation */
    int sample_capacity, mask_capacity, obstacle_capacity;
    sm_collider *obstacles;
} planar_state;

void *sm_planar_create(void) { return calloc(1, sizeof(planar_state)); }

void sm_planar_destroy(void *state)
{
    planar_state *ps = state;
    if (!ps)
        return;
    free(ps->block);
    free(ps->obstacles);
    free(ps);
}

/* The masks' words per sample: one bit per obstacle, at least one word. */
static int mask_words(int obstacles) { return obstacles > 64 ? (obstacles + 63) / 64 : 1; }

static int reserve(planar_state *ps, int samples, int obstacles)
{
    size_t words = (size_t)mask_words(obstacles);
    if (samples > ps->sample_capacity || (int)words > ps->mask_capacity) {
        /* set-up refills every array, so nothing needs carrying over; all
         * the element types are 8-byte aligned */
        size_t n = (size_t)(samples > ps->sample_capacity ? samples : ps->sample_capacity);
        size_t w = words > (size_t)ps->mask_capacity ? words : (size_t)ps->mask_capacity;
        char *block = malloc(n * (3 * sizeof *ps->pl.p + 4 * w * sizeof *ps->pl.near_link2));
        if (!block)
            return 0;
        free(ps->block);
        ps->block = block;
        ps->sample_capacity = (int)n;
        ps->mask_capacity = (int)w;
    }
    if (obstacles > ps->obstacle_capacity) {
        sm_collider *c = realloc(ps->obstacles, sizeof *c * (size_t)obstacles);
        if (!c)
            return 0;
        ps->obstacles = c;
        ps->obstacle_capacity = obstacles;
    }
    sm_planar_problem *pb = &ps->pl;
    size_t n = (size_t)ps->sample_capacity, w = (size_t)ps->mask_capacity;
    pb->p = (sm_vec2 *)ps->block;
    pb->dp = pb->p + n;
    pb->ddp = pb->dp + n;
    pb->near_link2 = (uint64_t *)(pb->ddp + n);
    pb->near_link3 = pb->near_link2 + n * w;
    pb->sweep_link2 = pb->near_link3 + n * w;
    pb->sweep_link3 = pb->sweep_link2 + n * w;
    pb->obstacles = ps->obstacles;
    return 1;
}

static int within_reach(sm_vec2 from, const sm_collider *c, double reach)
{
    double dx = c->bound_center.x - from.x, dy = c->bound_center.y - from.y;
    reach += c->bound_radius;
    return dx * dx + dy * dy <= reach * reach;
}

/* The obstacles within reach of the box about the path's samples: the
 * only ones any sample's mask can hold, so that obstacles far from the
 * path cost the masks nothing per sample. */
static int near_path(const sm_planar_problem *pb, int num_samples, double reach, int *near)
{
    double lo_x = INFINITY, lo_y = INFINITY, hi_x = -INFINITY, hi_y = -INFINITY;
    for (int i = 0; i < num_samples; i++) {
        lo_x = fmin(lo_x, pb->p[i].x), hi_x = fmax(hi_x, pb->p[i].x);
        lo_y = fmin(lo_y, pb->p[i].y), hi_y = fmax(hi_y, pb->p[i].y);
    }
    int count = 0;
    for (int j = 0; j < pb->num_obstacles; j++) {
        const sm_collider *c = &pb->obstacles[j];
        double dx = fmax(0.0, fmax(lo_x - c->bound_center.x, c->bound_center.x - hi_x));
        double dy = fmax(0.0, fmax(lo_y - c->bound_center.y, c->bound_center.y - hi_y));
        double d = reach + c->bound_radius;
        if (dx * dx + dy * dy <= d * d)
            near[count++] = j;
    }
    return count;
}

/* Sets in mask the obstacles of the list within reach of from. */
static void mask_within(const sm_planar_problem *pb, const int *list, int count, sm_vec2 from, double reach,
                        uint64_t *mask)
{
    for (int k = 0; k < count; k++) {
        int j = list[k];
        mask[j / 64] |= (uint64_t)within_reach(from, &pb->obstacles[j], reach) << (j % 64);
    }
}

/* The a6-independent culling masks of sm_problem; a slack of 1e-9 of the
 * arm's reach keeps them conservative through rounding. */
static void cull_obstacles(sm_planar_problem *pb, const sm_problem *prob)
{
    const sm_arm *a = &pb->arm;
    double slack = 1e-9 * (a->l1 + a->l2 + a->l3), r = pb->capsule_radius + slack;
    size_t w = (size_t)pb->mask_words, n = (size_t)prob->num_samples;
    /* a span's mask is its two ends' masks widened by the travel, here
     * that of the longest span */
    double span = 0.0;
    for (size_t i = 0; i + 1 < n; i++)
        span = fmax(span, prob->r[i + 1] - prob->r[i]);
    double travel = 0.5 * pb->dp_bound * span;
    sm_vec2 base = {0.0, 0.0};
    int all[SM_MAX_OBSTACLES], near[SM_MAX_OBSTACLES];
    for (int j = 0; j < pb->num_obstacles; j++)
        all[j] = j;
    int count = near_path(pb, prob->num_samples, a->l2 + a->l3 + r + travel, near);
    memset(pb->near_base, 0, sizeof pb->near_base);
    uint64_t *masks[4] = {pb->near_link2, pb->near_link3, pb->sweep_link2, pb->sweep_link3};
    for (int k = 0; k < 4; k++)
        memset(masks[k], 0, n * w * sizeof *masks[k]);
    mask_within(pb, all, pb->num_obstacles, base, a->l1 + r, pb->near_base);
    for (size_t i = 0; i < n; i++) {
        mask_within(pb, near, count, pb->p[i], a->l2 + a->l3 + r, pb->near_link2 + i * w);
        mask_within(pb, near, count, pb->p[i], a->l3 + r, pb->near_link3 + i * w);
        mask_within(pb, near, count, pb->p[i], a->l2 + a->l3 + r + travel, pb->sweep_link2 + i * w);
        mask_within(pb, near, count, pb->p[i], a->l3 + r + travel, pb->sweep_link3 + i * w);
    }
    /* one travel for every span, so each end's is computed once */
    for (size_t i = 0; i + 1 < n; i++)
        for (size_t k = 0; k < w; k++) {
            pb->sweep_link2[i * w + k] |= pb->sweep_link2[(i + 1) * w + k];
            pb->sweep_link3[i * w + k] |= pb->sweep_link3[(i + 1) * w + k];
        }
}

/* The wrist's |W|^2 where |s2| = SM_SINGULAR_S2 on either side. */
static void reach_band(sm_planar_problem *pb)
{
    double l1 = pb->arm.l1, l2 = pb->arm.l2, c2 = sqrt(1.0 - SM_SINGULAR_S2 * SM_SINGULAR_S2);
    pb->reach_g_lo = l1 * l1 + l2 * l2 - 2.0 * l1 * l2 * c2;
    pb->reach_g_hi = l1 * l1 + l2 * l2 + 2.0 * l1 * l2 * c2;
    double eps = 1e-12 * (l1 + l2) * (l1 + l2);
    pb->ball_g_lo = pb->reach_g_lo * SM_BALL_SLACK + eps;
    pb->ball_g_hi = pb->reach_g_hi / SM_BALL_SLACK - eps;
}

int sm_planar_setup(sm_problem *prob, void *state, const sm_request *req)
{
    planar_state *ps = state;
    sm_planar_problem *pb = &ps->pl;
    prob->arm_state = pb; /* first: a failed set-up leaves no other arm's state */
    if (!reserve(ps, req->num_samples, req->num_obstacles))
        return 0;
    pb->arm.l1 = req->link_length[0];
    pb->arm.l2 = req->link_length[1];
    pb->arm.l3 = req->link_length[2];
    pb->sigma = sm_elbow_branch(req->q_initial);
    prob->theta_i = req->q_initial[0] + req->q_initial[1] + req->q_initial[2];
    prob->theta_f = req->q_final[0] + req->q_final[1] + req->q_final[2];
    memcpy(prob->q_initial, req->q_initial, sizeof req->q_initial);
    pb->capsule_radius = req->link_radius + req->clearance;
    memcpy(pb->joint_min, req->joint_min, sizeof pb->joint_min);
    memcpy(pb->joint_max, req->joint_max, sizeof pb->joint_max);
    memcpy(pb->velocity_max, req->velocity_max, sizeof pb->velocity_max);
    memcpy(pb->acceleration_max, req->acceleration_max, sizeof pb->acceleration_max);
    sm_path_init(&pb->path, req);
    sm_path_bounds(&pb->path, &pb->dp_bound, &pb->dddp_bound, &pb->d4p_bound);
    reach_band(pb);
    for (int i = 0; i < req->num_samples; i++)
        sm_path_eval(&pb->path, prob->r[i], &pb->p[i], &pb->dp[i], &pb->ddp[i]);
    pb->num_obstacles = req->num_obstacles;
    pb->mask_words = mask_words(req->num_obstacles);
    for (int j = 0; j < req->num_obstacles; j++)
        sm_planar_collider_init(&pb->obstacles[j], &req->obstacles[j]);
    cull_obstacles(pb, prob);
    return 1;
}

sm_goal_match sm_planar_goal_of(int sigma, const double q_end[3], const double q_final[3], int turns[3])
{
    for (int j = 0; j < 3; j++) /* |q| <= 1e3 after validation, so this fits */
        turns[j] = (int)nearbyint((q_end[j] - q_final[j]) / SM_TWO_PI);
    if (sm_elbow_branch(q_final) != sigma)
        return SM_GOAL_OTHER_BRANCH;
    return (turns[0] || turns[1] || turns[2]) ? SM_GOAL_WRAPPED : SM_GOAL_REACHED;
}

sm_goal_match sm_planar_goal(const sm_problem *pb, const sm_request *req, const double *q_end, int *turns)
{
    return sm_planar_goal_of(sm_planar(pb)->sigma, q_end, req->q_final, turns);
}

void sm_planar_forward(const sm_problem *pb, const double *q, double position[3], double orientation[4],
                       double *redundancy)
{
    sm_vec2 pts[4];
    sm_fk_points(&sm_planar(pb)->arm, q, pts);
    position[0] = pts[3].x, position[1] = pts[3].y, position[2] = 0.0;
    orientation[0] = 1.0, orientation[1] = orientation[2] = orientation[3] = 0.0;
    *redundancy = q[0] + q[1] + q[2];
}

void sm_planar_goal_missed(const sm_result *res, char *buf, size_t len)
{
    snprintf(buf, len,
             "q_final: on the other elbow branch (sign of sin q2) from q_initial; the path keeps "
             "the start's branch and ends at q = (%.6g, %.6g, %.6g)",
             res->q_final[0], res->q_final[1], res->q_final[2]);
}
