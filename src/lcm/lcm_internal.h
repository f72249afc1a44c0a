/* What the planar arm's glue (lcm_planar.c) and the seven-joint arms'
 * (lcm_arm.c) share, defined in lcm_shared.c: neither family's file names
 * anything of the other's. */
#ifndef SM_LCM_INTERNAL_H
#define SM_LCM_INTERNAL_H

#include <stdatomic.h>
#include <stdlib.h>

#include <selfmotion/lcm.h>

#include "lcm_family.h"

/* An obstacle set of either family: items for the planar arm's, items3 for
 * the seven-joint arms' (each family's table reads only its own), held
 * in one allocation. */
struct sm_lcm_obstacles {
    atomic_int refs;
    sm_lcm_family family;
    int64_t utime;
    int count;
    union {
        sm_obstacle *items;
        sm_obstacle3 *items3;
        void *held;
    };
    char error[SM_MESSAGE_LEN];
};

/* How a family's sets hold their obstacles: the size of one, a message's
 * obstacle i converted into set (or set's error written), and set's count
 * of them validated. */
typedef struct {
    sm_lcm_family family;
    size_t item_size;
    void (*convert)(const void *items, int i, sm_lcm_obstacles *set);
    void (*validate)(sm_lcm_obstacles *set);
} sm_lcm_obstacle_items;

/* A set of n obstacles converted from the message's items as kind holds
 * them, and validated; NULL when out of memory. */
sm_lcm_obstacles *sm_lcm_obstacles_convert(const sm_lcm_obstacle_items *kind, int64_t utime, int n,
                                           const void *items);

/* The request fields path_request_t and arm_path_request_t share, as the
 * messages hold them (the constants of both types have the same values). */
typedef struct {
    int32_t num_samples;
    double duration;
    int duration_auto;
    double pose_tolerance;
    int8_t timing, solver, swept_checks;
    double a6;
    int repair;
    int32_t deadline_ms, population, generations;
    double selection_rate, mutation_rate, a6_min, a6_max;
    int64_t seed;
    double scan_resolution;
    int feasible_intervals;
} sm_lcm_shared_fields;

/* The solver's fields (solver, a6, repair, deadline_ms), then the run's
 * (samples, duration, timing, the checks, the GA); an error goes to err
 * only when it holds none yet. */
void sm_lcm_convert_solver(const sm_lcm_shared_fields *m, sm_request *req, char *err, size_t len);
void sm_lcm_convert_run(const sm_lcm_shared_fields *m, sm_request *req, char *err, size_t len);

/* A message's shared fields (both types name them alike). */
#define SHARED_FIELDS(m)                                                                                  \
    {(m)->num_samples,     (m)->duration,        (m)->duration_auto,  (m)->pose_tolerance,               \
     (m)->timing,          (m)->solver,          (m)->swept_checks,   (m)->a6,                           \
     (m)->repair,          (m)->deadline_ms,     (m)->population,     (m)->generations,                  \
     (m)->selection_rate,  (m)->mutation_rate,   (m)->a6_min,         (m)->a6_max,                       \
     (m)->seed,            (m)->scan_resolution, (m)->feasible_intervals}

/* Renames the fields a core message names as JSON spells them (names: n
 * of them) to the LCM type's names. */
void sm_lcm_name_fields(char *msg, size_t len, const sm_lcm_field_name *names, size_t n);

/* joint_trajectory_t.status (arm_trajectory_t's alike) of a plan's status. */
int sm_lcm_status_of(sm_status st);

/* A reply without a plan, of encode's type: res holds message alone. */
int sm_lcm_encode_bare(sm_lcm_encode_reply_fn encode, int64_t request_id, int64_t obstacles_utime, int64_t utime,
                       int status, const char *message, sm_lcm_bytes *out);

/* Encodes msg of the generated type into out (no bytes when out of memory). */
#define ENCODE_INTO(type, msg, out)                                                              \
    do {                                                                                          \
        int size_ = type##_encoded_size(msg);                                                     \
        (out)->data = malloc((size_t)size_);                                                      \
        (out)->size = 0;                                                                          \
        if ((out)->data && type##_encode((out)->data, 0, size_, msg) == size_)                    \
            (out)->size = size_;                                                                  \
        else                                                                                      \
            sm_lcm_bytes_free(out);                                                               \
    } while (0)

/* A new message of the generated type decoded from size bytes at buf into
 * out; NULL when they do not decode (what the decoder allocated freed: it
 * began on zeros) or out of memory. */
#define DECODE_NEW(type, buf, size, out)                                                         \
    do {                                                                                          \
        (out) = calloc(1, sizeof *(out));                                                         \
        if ((out) && type##_decode(buf, 0, size, out) < 0) {                                      \
            type##_decode_cleanup(out);                                                           \
            free(out);                                                                            \
            (out) = NULL;                                                                         \
        }                                                                                         \
    } while (0)

#endif /* SM_LCM_INTERNAL_H */
