/* The daemon's queue: a ring of jobs (queue.h). */
#include <stdlib.h>

#include "queue.h"

int sm_queue_init(sm_job_queue *q, int capacity)
{
    *q = (sm_job_queue){.capacity = capacity};
    q->jobs = calloc((size_t)capacity, sizeof *q->jobs);
    return q->jobs != NULL;
}

void sm_queue_destroy(sm_job_queue *q)
{
    free(q->jobs);
    q->jobs = NULL;
}

int sm_queue_full(const sm_job_queue *q) { return q->len == q->capacity; }

sm_job *sm_queue_push(sm_job_queue *q)
{
    if (sm_queue_full(q))
        return NULL;
    return &q->jobs[(q->head + q->len++) % q->capacity];
}

int sm_queue_pop(sm_job_queue *q, sm_job *out)
{
    if (q->len == 0)
        return 0;
    *out = q->jobs[q->head];
    q->head = (q->head + 1) % q->capacity;
    q->len--;
    return 1;
}
