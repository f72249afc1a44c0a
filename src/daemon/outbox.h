/* The daemon's outbox: encoded messages the workers hand to the LCM thread,
 * in the order they were handed over.  Not synchronised; the daemon holds
 * its lock around every call.
 *
 * Progress is a latest-value stream, so a report still waiting is replaced,
 * in place, by a newer one for the same request_id on the same channel.  When the LCM thread
 * falls behind (a loaded host, valgrind) it then publishes at most one
 * report per request instead of a burst, which would overflow its
 * subscribers' queues: lcm-logger keeps LCM's default of 30 messages and
 * drops whatever arrives while they are full, other clients' requests
 * too. */
#ifndef SM_OUTBOX_H
#define SM_OUTBOX_H

#include <stdint.h>

#include <selfmotion/lcm.h>

typedef enum {
    SM_OUT_REPLY,
    SM_OUT_PROGRESS,      /* may be replaced by a newer report */
    SM_OUT_PROGRESS_DONE  /* a request's closing report: never replaced */
} sm_out_kind;

typedef struct sm_out_item {
    struct sm_out_item *next;
    const char *channel; /* not owned */
    sm_lcm_bytes bytes;
    sm_out_kind kind;
    int64_t request_id;
} sm_out_item;

typedef struct {
    sm_out_item *head, *tail;
} sm_outbox;

/* Both take ownership of bytes and free them if they fail (0: out of
 * memory).  A reply is always appended; a progress report takes the place
 * of the one still waiting for the same request_id on the same channel,
 * unless that one closed its request (done). */
int sm_outbox_push_reply(sm_outbox *o, const char *channel, sm_lcm_bytes bytes, int64_t request_id);
int sm_outbox_push_progress(sm_outbox *o, const char *channel, sm_lcm_bytes bytes, int64_t request_id,
                            int done);
int sm_outbox_empty(const sm_outbox *o);

/* Detaches the whole list, oldest first; the caller frees each item with
 * sm_out_item_free. */
sm_out_item *sm_outbox_take(sm_outbox *o);
void sm_out_item_free(sm_out_item *it);

#endif
