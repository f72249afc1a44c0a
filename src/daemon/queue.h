/* The daemon's queue: requests taken and waiting for a worker, first in,
 * first out, at most `capacity` of them (beyond, the daemon answers BUSY).
 * Not synchronised; the daemon holds its lock around every call. */
#ifndef SM_DAEMON_QUEUE_H
#define SM_DAEMON_QUEUE_H

#include <selfmotion/lcm.h>

#include "cache.h"

typedef struct {
    sm_lcm_path path;
    sm_lcm_obstacles *obstacles; /* a reference held for the job */
    sm_cache_entry *entry;       /* where its reply goes */
    double queued_at;            /* monotonic seconds */
} sm_job;

typedef struct {
    sm_job *jobs;
    int capacity, head, len;
} sm_job_queue;

/* 0 when out of memory. */
int sm_queue_init(sm_job_queue *q, int capacity);
void sm_queue_destroy(sm_job_queue *q);
int sm_queue_full(const sm_job_queue *q);
/* The slot of a new job at the back, for the caller to fill; NULL when full. */
sm_job *sm_queue_push(sm_job_queue *q);
/* Takes the job at the front into *out; 0 when empty. */
int sm_queue_pop(sm_job_queue *q, sm_job *out);

#endif
