/* Replies decoded and compared field by field (selfmotion-plan
 * --lcm-log-check): either family's reply type, each described by the table
 * of its fields its family's table holds (reply_fields.h). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "lcm_internal.h"
#include "reply_fields.h"

/* A reply of family: the message its reply_create decoded. */
struct sm_lcm_reply {
    const sm_lcm_family_ops *family;
    void *m;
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

sm_lcm_reply *sm_lcm_reply_decode(const void *buf, int size, sm_lcm_reply_info *info)
{
    const sm_lcm_family_ops *f = sm_lcm_reply_family(buf, size);
    void *m = f ? f->reply_create(buf, size) : NULL;
    sm_lcm_reply *r = m ? malloc(sizeof *r) : NULL;
    if (!r) {
        if (m)
            f->reply_destroy(m);
        return NULL;
    }
    *r = (sm_lcm_reply){f, m};
    if (info)
        f->reply_info(m, info);
    return r;
}

void sm_lcm_reply_free(sm_lcm_reply *reply)
{
    if (reply) {
        reply->family->reply_destroy(reply->m);
        free(reply);
    }
}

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

static int64_t read_int(const unsigned char *p, sm_lcm_field_kind kind)
{
    int64_t v64;
    int32_t v32;
    int8_t v8;
    if (kind == SM_LCM_F_INT64)
        return memcpy(&v64, p, sizeof v64), v64;
    if (kind == SM_LCM_F_INT32)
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
                           const sm_lcm_fields *t);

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
static void compare_elements(comparison *c, const char *prefix, const sm_lcm_field *f, const unsigned char *a,
                             const unsigned char *b)
{
    int32_t na, nb;
    memcpy(&na, a + f->count, sizeof na);
    memcpy(&nb, b + f->count, sizeof nb);
    const unsigned char *ea, *eb;
    memcpy(&ea, a + f->offset, sizeof ea);
    memcpy(&eb, b + f->offset, sizeof eb);
    for (int32_t i = 0; i < na && i < nb; i++) {
        if (f->kind == SM_LCM_F_DOUBLES) {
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

static void compare_value(comparison *c, const char *prefix, const sm_lcm_field *f, int k, const unsigned char *a,
                          const unsigned char *b)
{
    char ta[128], tb[128];
    int index = f->n > 1 ? k : -1;
    if (f->kind == SM_LCM_F_DOUBLE) {
        double x, y;
        memcpy(&x, a, sizeof x);
        memcpy(&y, b, sizeof y);
        compare_double(c, prefix, f->name, index, x, y);
        return;
    }
    if (f->kind == SM_LCM_F_STRING) {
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

static size_t value_size(sm_lcm_field_kind kind)
{
    switch (kind) {
    case SM_LCM_F_INT64: return sizeof(int64_t);
    case SM_LCM_F_INT32: return sizeof(int32_t);
    case SM_LCM_F_INT8: return sizeof(int8_t);
    case SM_LCM_F_DOUBLE: return sizeof(double);
    default: return sizeof(char *);
    }
}

static void compare_fields(comparison *c, const char *prefix, const unsigned char *a, const unsigned char *b,
                           const sm_lcm_fields *t)
{
    for (size_t i = 0; i < t->n; i++) {
        const sm_lcm_field *f = &t->fields[i];
        if (f->kind == SM_LCM_F_ELEMENTS || f->kind == SM_LCM_F_DOUBLES) {
            compare_elements(c, prefix, f, a, b);
            continue;
        }
        size_t size = value_size(f->kind);
        for (int k = 0; k < f->n; k++)
            compare_value(c, prefix, f, k, a + f->offset + size * (size_t)k, b + f->offset + size * (size_t)k);
    }
}

long sm_lcm_reply_compare(const sm_lcm_reply *a, const sm_lcm_reply *b, double tolerance,
                          sm_lcm_difference *diffs, int max)
{
    comparison c = {tolerance, diffs, max, 0};
    if (a->family != b->family) {
        note_difference(&c, "", "type", -1, a->family->reply_type, b->family->reply_type);
        return c.count;
    }
    compare_fields(&c, "", a->m, b->m, a->family->reply_fields);
    return c.count;
}
