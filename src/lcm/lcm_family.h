/* A family of LCM types (the planar arm's: path_request_t, obstacle_set_t,
 * joint_trajectory_t; the seven-joint arms': arm_path_request_t,
 * obstacle3_set_t, arm_trajectory_t) as one const table of operations, after
 * LCM's provider vtable (lcm_internal.h of the lcm repository).  Each
 * family's file (lcm_planar.c, lcm_arm.c) fills one with designated
 * initialisers and exports it; lcm_glue.c alone gathers them.  Everything
 * above the families (sm_lcm_answer, the replay, the log check, the reply
 * comparison, the daemon) calls through a table and never asks which family
 * it holds: a third family is a third table. */
#ifndef SM_LCM_FAMILY_H
#define SM_LCM_FAMILY_H

#include <stddef.h>
#include <stdint.h>

#include <selfmotion/lcm.h>

/* A JSON name a core message may start a field's name with, and the LCM
 * type's name for it. */
typedef struct {
    const char *json, *lcm;
} sm_lcm_field_name;

/* A reply type's fields, compared (reply_fields.h). */
typedef struct sm_lcm_fields sm_lcm_fields;

/* The reply of a plan (status: joint_trajectory_t's value) or of a refusal
 * (res holding its message alone), which says the request waited
 * queue_seconds; returns status, out->data NULL only when out of memory. */
typedef int (*sm_lcm_encode_reply_fn)(int64_t request_id, int64_t obstacles_utime, int64_t utime, int status,
                                      const sm_result *res, double queue_seconds, sm_lcm_bytes *out);

typedef struct {
    sm_lcm_family family;
    /* The types' names, as messages and logs give them, and a request's in
     * the log check's report ("request 12 (name): ..."). */
    const char *request_type, *obstacles_type;
    const char *request_label;

    /* Measures where the counts sit and computes the fingerprints (the
     * generated code caches them in unsynchronised statics). */
    void (*prepare)(void);
    /* Whether hash is one of the family's types', and the request type's. */
    int (*own_fingerprint)(int64_t hash);
    int64_t (*request_fingerprint)(void);

    /* 0 when the bytes are not the family's request (sm_lcm_path_decode). */
    int (*decode_path)(const void *buf, int size, sm_lcm_path *out);
    /* NULL when the bytes are not the family's obstacle set. */
    sm_lcm_obstacles *(*decode_obstacles)(const void *buf, int size);
    /* set's obstacles (NULL: none; a set of the family) into req. */
    void (*attach_obstacles)(const sm_lcm_obstacles *set, sm_request *req);

    sm_lcm_encode_reply_fn encode_reply;
    /* Where the core's JSON names of fields differ from the request type's. */
    const sm_lcm_field_name *field_names;
    size_t num_field_names;

    /* A reply read back (the log check): the type's name and fingerprint;
     * the message decoded from bytes whose counts are checked first, as a
     * request's are (create: NULL when they are not one, or out of
     * memory), and freed (destroy); what sm_lcm_reply_info reads of it, and
     * its fields as sm_lcm_reply_compare compares them. */
    const char *reply_type;
    int64_t (*reply_fingerprint)(void);
    void *(*reply_create)(const void *buf, int size);
    void (*reply_destroy)(void *reply);
    void (*reply_info)(const void *reply, sm_lcm_reply_info *info);
    const sm_lcm_fields *reply_fields;
} sm_lcm_family_ops;

/* The table of family (NULL for none). */
const sm_lcm_family_ops *sm_lcm_family_of(sm_lcm_family family);
/* The family whose reply type the bytes' fingerprint is; NULL for none. */
const sm_lcm_family_ops *sm_lcm_reply_family(const void *buf, int size);

/* 1 when the bytes are another version's request of f (see
 * sm_lcm_path_other_version): a fingerprint none of this version's types
 * has, of any family. */
int sm_lcm_other_version(const sm_lcm_family_ops *f, const void *buf, int size, sm_lcm_path *out);

/* The families' own tables: named by lcm_glue.c alone. */
extern const sm_lcm_family_ops sm_lcm_planar_family;
extern const sm_lcm_family_ops sm_lcm_arm_family;

#endif /* SM_LCM_FAMILY_H */
