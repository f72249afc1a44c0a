/* A reply type's fields as sm_lcm_reply_compare (reply_compare.c) walks
 * them: each family's file describes its reply type in a table of these
 * (lcm_family.h, reply_fields), in the .lcm file's order, so that nothing
 * is left out unnoticed: a field added to a type belongs in its table
 * (test_lcm_glue flips every byte of a reply and expects each flip to
 * show). */
#ifndef SM_REPLY_FIELDS_H
#define SM_REPLY_FIELDS_H

#include <stddef.h>

typedef enum {
    SM_LCM_F_INT64,
    SM_LCM_F_INT32,
    SM_LCM_F_INT8,
    SM_LCM_F_DOUBLE,
    SM_LCM_F_STRING,
    SM_LCM_F_ELEMENTS,
    SM_LCM_F_DOUBLES
} sm_lcm_field_kind;

typedef struct sm_lcm_field sm_lcm_field;

/* A struct's fields, and its size (as an element of an array). */
typedef struct sm_lcm_fields {
    const sm_lcm_field *fields;
    size_t n, size;
} sm_lcm_fields;

struct sm_lcm_field {
    const char *name;
    size_t offset;
    sm_lcm_field_kind kind;
    int n;                         /* a fixed array's length, 1 for a scalar */
    size_t count;                  /* ELEMENTS, DOUBLES: the offset of their int32_t count */
    const sm_lcm_fields *elements; /* ELEMENTS: what each element holds */
};

#define SM_LCM_FIELDS(type, fields) {fields, sizeof fields / sizeof *fields, sizeof(type)}
#define SM_LCM_FIELD(type, f, kind, n) {#f, offsetof(type, f), SM_LCM_F_##kind, n, 0, NULL}
#define SM_LCM_ARRAY(type, f, count, elements) \
    {#f, offsetof(type, f), SM_LCM_F_ELEMENTS, 1, offsetof(type, count), elements}
#define SM_LCM_DOUBLES(type, f, count) {#f, offsetof(type, f), SM_LCM_F_DOUBLES, 1, offsetof(type, count), NULL}

/* a6_interval_t's, which both reply types hold (lcm_shared.c). */
extern const sm_lcm_fields sm_lcm_interval_fields;

/* What sm_lcm_reply_info reads of a decoded reply m of family. */
#define SM_LCM_REPLY_INFO(m, family)                                                                   \
    ((sm_lcm_reply_info){(m).request_id, (m).status, (m).solve_seconds, (m).obstacles_utime,            \
                         (m).deadline_reached != 0, (family)})

#endif /* SM_REPLY_FIELDS_H */
