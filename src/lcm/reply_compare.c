/* Replies decoded and compared field by field (selfmotion-plan
 * --lcm-log-check): joint_trajectory_t and arm_trajectory_t alike, each
 * described by a table of its fields. */
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "selfmotion_arm_trajectory_t.h"
#include "selfmotion_joint_trajectory_t.h"

#include "lcm_internal.h"
#include "wire.h"

struct sm_lcm_reply {
    sm_lcm_family family;
    selfmotion_joint_trajectory_t m;
    selfmotion_arm_trajectory_t arm;
};

/* Through sm_lcm_reply_decode, so that bytes from the bus have their
 * counts checked before the generated decoder allocates for them. */
int sm_lcm_reply_peek(const void *buf, int size, sm_lcm_reply_info *info)
{
    sm_lcm_reply *reply = sm_lcm_reply_decode(buf, size, info);
    int decoded = reply != NULL;
    sm_lcm_reply_free(reply);
    return decoded;
}

static int is_arm_reply(const void *buf, int size)
{
    wire w = {buf, size, 0};
    int64_t hash;
    return wire_int64(&w, &hash) && hash == __selfmotion_arm_trajectory_t_get_hash();
}

#define INFO_OF(m, family)                                                                                  \
    (sm_lcm_reply_info) { (m).request_id, (m).status, (m).solve_seconds, (m).obstacles_utime, (m).deadline_reached != 0, family }

sm_lcm_reply *sm_lcm_reply_decode(const void *buf, int size, sm_lcm_reply_info *info)
{
    int arm = is_arm_reply(buf, size);
    if (arm ? !sm_lcm_arm_reply_fits(buf, size) : !sm_lcm_planar_reply_fits(buf, size))
        return NULL;
    sm_lcm_reply *r = calloc(1, sizeof *r); /* zeros: a failed decode is safe to clean up */
    if (!r)
        return NULL;
    r->family = arm ? SM_LCM_ARM : SM_LCM_PLANAR;
    int bad = arm ? selfmotion_arm_trajectory_t_decode(buf, 0, size, &r->arm) < 0
                  : selfmotion_joint_trajectory_t_decode(buf, 0, size, &r->m) < 0;
    if (bad) {
        sm_lcm_reply_free(r);
        return NULL;
    }
    if (info)
        *info = arm ? INFO_OF(r->arm, SM_LCM_ARM) : INFO_OF(r->m, SM_LCM_PLANAR);
    return r;
}

void sm_lcm_reply_free(sm_lcm_reply *reply)
{
    if (reply) {
        if (reply->family == SM_LCM_ARM)
            selfmotion_arm_trajectory_t_decode_cleanup(&reply->arm);
        else
            selfmotion_joint_trajectory_t_decode_cleanup(&reply->m);
        free(reply);
    }
}

/* The fields compared, in the .lcm files' order, so that nothing is left
 * out unnoticed: a field added to a type belongs in its table (test_lcm_glue
 * flips every byte of a reply and expects each flip to show). */
typedef enum { F_INT64, F_INT32, F_INT8, F_DOUBLE, F_STRING, F_ELEMENTS, F_DOUBLES } field_kind;

typedef struct field field;

/* A struct's fields, and its size (as an element of an array). */
typedef struct {
    const field *fields;
    size_t n, size;
} table;

struct field {
    const char *name;
    size_t offset;
    field_kind kind;
    int n;                 /* a fixed array's length, 1 for a scalar */
    size_t count;          /* F_ELEMENTS, F_DOUBLES: the offset of their int32_t count */
    const table *elements; /* F_ELEMENTS: what each element holds */
};

#define TABLE(type, fields) {fields, sizeof fields / sizeof *fields, sizeof(type)}
#define FIELD(type, f, kind, n) {#f, offsetof(type, f), kind, n, 0, NULL}
#define ARRAY(type, f, count, elements) {#f, offsetof(type, f), F_ELEMENTS, 1, offsetof(type, count), elements}
#define DOUBLES(type, f, count) {#f, offsetof(type, f), F_DOUBLES, 1, offsetof(type, count), NULL}

#define INTERVAL(f) FIELD(selfmotion_a6_interval_t, f, F_DOUBLE, 1)
static const field interval_fields[] = {INTERVAL(lo), INTERVAL(hi)};
static const table intervals = TABLE(selfmotion_a6_interval_t, interval_fields);

#define SAMPLE(f, kind, n) FIELD(selfmotion_trajectory_sample_t, f, kind, n)
static const field sample_fields[] = {
    SAMPLE(t, F_DOUBLE, 1),        SAMPLE(r, F_DOUBLE, 1),  SAMPLE(position.x, F_DOUBLE, 1),
    SAMPLE(position.y, F_DOUBLE, 1), SAMPLE(theta_g, F_DOUBLE, 1), SAMPLE(q, F_DOUBLE, 3),
    SAMPLE(qd, F_DOUBLE, 3),       SAMPLE(qdd, F_DOUBLE, 3), SAMPLE(position_error, F_DOUBLE, 1),
    SAMPLE(flags, F_INT32, 1),
};
static const table samples = TABLE(selfmotion_trajectory_sample_t, sample_fields);

/* utime, solve_seconds and queue_seconds are left out: they differ from one
 * run to the next. */
#define REPLY(f, kind, n) FIELD(selfmotion_joint_trajectory_t, f, kind, n)
#define REPLY_ARRAY(f, count, elements) ARRAY(selfmotion_joint_trajectory_t, f, count, elements)
static const field reply_fields[] = {
    REPLY(request_id, F_INT64, 1),
    REPLY(obstacles_utime, F_INT64, 1),
    REPLY(status, F_INT32, 1),
    REPLY(message, F_STRING, 1),
    REPLY(flags, F_INT32, 1),
    REPLY(violations, F_INT32, 1),
    REPLY(checks, F_INT32, 1),
    REPLY(goal, F_INT8, 1),
    REPLY(a6, F_DOUBLE, 1),
    REPLY(objective, F_DOUBLE, 1),
    REPLY(theta_g_initial, F_DOUBLE, 1),
    REPLY(theta_g_final, F_DOUBLE, 1),
    REPLY(q_initial, F_DOUBLE, 3),
    REPLY(q_final, F_DOUBLE, 3),
    REPLY(evaluations, F_INT64, 1),
    REPLY(deadline_reached, F_INT8, 1),
    REPLY(solver, F_INT8, 1),
    REPLY(duration, F_DOUBLE, 1),
    REPLY(timing, F_INT8, 1),
    REPLY(duration_joint, F_INT8, 1),
    REPLY(duration_limit, F_INT32, 1),
    REPLY(num_samples, F_INT32, 1),
    REPLY_ARRAY(samples, num_samples, &samples),
    REPLY(repaired, F_INT8, 1),
    REPLY(repair, F_INT8, 1),
    REPLY(num_pre_samples, F_INT32, 1),
    REPLY_ARRAY(pre_samples, num_pre_samples, &samples),
    REPLY(num_post_samples, F_INT32, 1),
    REPLY_ARRAY(post_samples, num_post_samples, &samples),
    REPLY(interval_resolution, F_DOUBLE, 1),
    REPLY(intervals_truncated, F_INT8, 1),
    REPLY(num_intervals, F_INT32, 1),
    REPLY_ARRAY(feasible_intervals, num_intervals, &intervals),
};
static const table planar_reply = TABLE(selfmotion_joint_trajectory_t, reply_fields);

#define ARM_SAMPLE(f, kind, n) FIELD(selfmotion_arm_sample_t, f, kind, n)
#define ARM_SAMPLE_JOINTS(f) DOUBLES(selfmotion_arm_sample_t, f, num_joints)
static const field arm_sample_fields[] = {
    ARM_SAMPLE(t, F_DOUBLE, 1),          ARM_SAMPLE(r, F_DOUBLE, 1),
    ARM_SAMPLE(position.x, F_DOUBLE, 1), ARM_SAMPLE(position.y, F_DOUBLE, 1),
    ARM_SAMPLE(position.z, F_DOUBLE, 1), ARM_SAMPLE(orientation, F_DOUBLE, 4),
    ARM_SAMPLE(psi, F_DOUBLE, 1),        ARM_SAMPLE(position_error, F_DOUBLE, 1),
    ARM_SAMPLE(flags, F_INT32, 1),       ARM_SAMPLE(num_joints, F_INT32, 1),
    ARM_SAMPLE_JOINTS(q),                ARM_SAMPLE_JOINTS(qd),
    ARM_SAMPLE_JOINTS(qdd),
};
static const table arm_samples = TABLE(selfmotion_arm_sample_t, arm_sample_fields);

#define ARM(f, kind, n) FIELD(selfmotion_arm_trajectory_t, f, kind, n)
#define ARM_ARRAY(f, count, elements) ARRAY(selfmotion_arm_trajectory_t, f, count, elements)
static const field arm_reply_fields[] = {
    ARM(request_id, F_INT64, 1),
    ARM(obstacles_utime, F_INT64, 1),
    ARM(status, F_INT32, 1),
    ARM(message, F_STRING, 1),
    ARM(robot, F_INT8, 1),
    ARM(flags, F_INT32, 1),
    ARM(violations, F_INT32, 1),
    ARM(checks, F_INT32, 1),
    ARM(goal, F_INT8, 1),
    ARM(a6, F_DOUBLE, 1),
    ARM(objective, F_DOUBLE, 1),
    ARM(psi_initial, F_DOUBLE, 1),
    ARM(psi_final, F_DOUBLE, 1),
    ARM(evaluations, F_INT64, 1),
    ARM(deadline_reached, F_INT8, 1),
    ARM(solver, F_INT8, 1),
    ARM(duration, F_DOUBLE, 1),
    ARM(timing, F_INT8, 1),
    ARM(duration_joint, F_INT8, 1),
    ARM(duration_limit, F_INT32, 1),
    ARM(interval_resolution, F_DOUBLE, 1),
    ARM(intervals_truncated, F_INT8, 1),
    ARM(repaired, F_INT8, 1),
    ARM(repair, F_INT8, 1),
    ARM(num_joints, F_INT32, 1),
    DOUBLES(selfmotion_arm_trajectory_t, q_initial, num_joints),
    DOUBLES(selfmotion_arm_trajectory_t, q_final, num_joints),
    ARM(num_samples, F_INT32, 1),
    ARM_ARRAY(samples, num_samples, &arm_samples),
    ARM(num_pre_samples, F_INT32, 1),
    ARM_ARRAY(pre_samples, num_pre_samples, &arm_samples),
    ARM(num_post_samples, F_INT32, 1),
    ARM_ARRAY(post_samples, num_post_samples, &arm_samples),
    ARM(num_intervals, F_INT32, 1),
    ARM_ARRAY(feasible_intervals, num_intervals, &intervals),
};
static const table arm_reply = TABLE(selfmotion_arm_trajectory_t, arm_reply_fields);

typedef struct {
    double tolerance;
    sm_lcm_difference *diffs;
    int max;
    long count;
} comparison;

static int same_double(double a, double b, double tolerance)
{
    if (isnan(a) || isnan(b))
        return isnan(a) && isnan(b); /* whatever their payloads */
    if (tolerance == 0.0) {
        uint64_t x, y;
        memcpy(&x, &a, sizeof x);
        memcpy(&y, &b, sizeof y);
        return x == y;
    }
    if (a == b) /* infinities, and -0 and 0 */
        return 1;
    return isfinite(a) && isfinite(b) && fabs(a - b) <= tolerance * fmax(fabs(a), fabs(b));
}

static int64_t read_int(const unsigned char *p, field_kind kind)
{
    int64_t v64;
    int32_t v32;
    int8_t v8;
    if (kind == F_INT64)
        return memcpy(&v64, p, sizeof v64), v64;
    if (kind == F_INT32)
        return memcpy(&v32, p, sizeof v32), v32;
    return memcpy(&v8, p, sizeof v8), v8;
}

/* A string as a value: quoted, cut at 100 characters. */
static void quote(char *out, size_t len, const char *s)
{
    snprintf(out, len, "\"%.100s\"%s", s, strlen(s) > 100 ? "..." : "");
}

/* index < 0: a scalar */
static void note_difference(comparison *c, const char *prefix, const char *name, int index, const char *a,
                            const char *b)
{
    if (c->count < c->max) {
        sm_lcm_difference *d = &c->diffs[c->count];
        char at[16] = "";
        if (index >= 0)
            snprintf(at, sizeof at, "[%d]", index);
        snprintf(d->field, sizeof d->field, "%s%s%s", prefix, name, at);
        snprintf(d->a, sizeof d->a, "%s", a);
        snprintf(d->b, sizeof d->b, "%s", b);
    }
    c->count++;
}

static void compare_fields(comparison *c, const char *prefix, const unsigned char *a, const unsigned char *b,
                           const table *t);

static void compare_double(comparison *c, const char *prefix, const char *name, int index, double x, double y)
{
    char ta[128], tb[128];
    if (same_double(x, y, c->tolerance))
        return;
    snprintf(ta, sizeof ta, "%.17g", x);
    snprintf(tb, sizeof tb, "%.17g", y);
    note_difference(c, prefix, name, index, ta, tb);
}

/* A variable array's elements as far as both have them: their counts are
 * fields too, compared before. */
static void compare_elements(comparison *c, const char *prefix, const field *f, const unsigned char *a,
                             const unsigned char *b)
{
    int32_t na, nb;
    memcpy(&na, a + f->count, sizeof na);
    memcpy(&nb, b + f->count, sizeof nb);
    const unsigned char *ea, *eb;
    memcpy(&ea, a + f->offset, sizeof ea);
    memcpy(&eb, b + f->offset, sizeof eb);
    for (int32_t i = 0; i < na && i < nb; i++) {
        if (f->kind == F_DOUBLES) {
            double x, y;
            memcpy(&x, ea + sizeof x * (size_t)i, sizeof x);
            memcpy(&y, eb + sizeof y * (size_t)i, sizeof y);
            compare_double(c, prefix, f->name, (int)i, x, y);
            continue;
        }
        char inner[48];
        snprintf(inner, sizeof inner, "%s[%d].", f->name, (int)i);
        size_t size = f->elements->size;
        compare_fields(c, inner, ea + size * (size_t)i, eb + size * (size_t)i, f->elements);
    }
}

static void compare_value(comparison *c, const char *prefix, const field *f, int k, const unsigned char *a,
                          const unsigned char *b)
{
    char ta[128], tb[128];
    int index = f->n > 1 ? k : -1;
    if (f->kind == F_DOUBLE) {
        double x, y;
        memcpy(&x, a, sizeof x);
        memcpy(&y, b, sizeof y);
        compare_double(c, prefix, f->name, index, x, y);
        return;
    }
    if (f->kind == F_STRING) {
        const char *x, *y;
        memcpy(&x, a, sizeof x);
        memcpy(&y, b, sizeof y);
        if (strcmp(x, y) == 0)
            return;
        quote(ta, sizeof ta, x);
        quote(tb, sizeof tb, y);
    } else {
        int64_t x = read_int(a, f->kind), y = read_int(b, f->kind);
        if (x == y)
            return;
        snprintf(ta, sizeof ta, "%lld", (long long)x);
        snprintf(tb, sizeof tb, "%lld", (long long)y);
    }
    note_difference(c, prefix, f->name, index, ta, tb);
}

static size_t value_size(field_kind kind)
{
    switch (kind) {
    case F_INT64: return sizeof(int64_t);
    case F_INT32: return sizeof(int32_t);
    case F_INT8: return sizeof(int8_t);
    case F_DOUBLE: return sizeof(double);
    default: return sizeof(char *);
    }
}

static void compare_fields(comparison *c, const char *prefix, const unsigned char *a, const unsigned char *b,
                           const table *t)
{
    for (size_t i = 0; i < t->n; i++) {
        const field *f = &t->fields[i];
        if (f->kind == F_ELEMENTS || f->kind == F_DOUBLES) {
            compare_elements(c, prefix, f, a, b);
            continue;
        }
        size_t size = value_size(f->kind);
        for (int k = 0; k < f->n; k++)
            compare_value(c, prefix, f, k, a + f->offset + size * (size_t)k, b + f->offset + size * (size_t)k);
    }
}

static const char *type_name(const sm_lcm_reply *r)
{
    return r->family == SM_LCM_ARM ? "arm_trajectory_t" : "joint_trajectory_t";
}

long sm_lcm_reply_compare(const sm_lcm_reply *a, const sm_lcm_reply *b, double tolerance,
                          sm_lcm_difference *diffs, int max)
{
    comparison c = {tolerance, diffs, max, 0};
    if (a->family != b->family) {
        note_difference(&c, "", "type", -1, type_name(a), type_name(b));
        return c.count;
    }
    if (a->family == SM_LCM_ARM)
        compare_fields(&c, "", (const unsigned char *)&a->arm, (const unsigned char *)&b->arm, &arm_reply);
    else
        compare_fields(&c, "", (const unsigned char *)&a->m, (const unsigned char *)&b->m, &planar_reply);
    return c.count;
}
