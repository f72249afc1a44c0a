/* The daemon's reply cache: the requests it has taken, and their replies
 * once planned, by request_id, content digest and obstacle set.  Not
 * synchronised; the daemon holds its lock around every call.
 *
 * The join rule.  A request found here is a retry:
 *   - while it is queued or planning, or within again_after of its reply
 *     going out, it is joined: that reply's one publication answers it
 *     (the bus carries it to every copy's sender);
 *   - later, the reply goes out again (its sender may have missed it).
 * The same request_id with other content, or under a newer obstacle set,
 * is not a retry: it is planned anew.
 *
 * Room: every request that can be in flight, plus `keep` done replies and
 * at most `budget` bytes of them, but always the newest reply, even when
 * it alone is over the budget; the least recently used go first. */
#ifndef SM_DAEMON_CACHE_H
#define SM_DAEMON_CACHE_H

#include <stddef.h>
#include <stdint.h>

#include <selfmotion/lcm.h>

typedef enum { SM_ENTRY_EMPTY, SM_ENTRY_IN_FLIGHT, SM_ENTRY_DONE } sm_entry_state;

typedef struct {
    sm_entry_state state;
    int64_t request_id;
    uint64_t digest;
    unsigned long obstacle_set; /* which set it was planned against */
    unsigned long last_use;
    double last_sent; /* when the reply last went out (monotonic seconds) */
    sm_lcm_bytes reply;
} sm_cache_entry;

typedef struct {
    sm_cache_entry *entries;
    int size;
    size_t bytes, budget;
    double again_after;
    unsigned long use_clock;
} sm_reply_cache;

/* What a request found in the cache gets. */
typedef enum {
    SM_RETRY_JOINED, /* nothing: the reply in flight, or just sent, answers it */
    SM_RETRY_AGAIN   /* the cached reply, published again */
} sm_retry;

/* 0 when out of memory. */
int sm_cache_init(sm_reply_cache *c, int keep, int in_flight, size_t budget, double again_after);
void sm_cache_destroy(sm_reply_cache *c);
/* The entry of this request under obstacle set `set`, if any. */
sm_cache_entry *sm_cache_find(sm_reply_cache *c, int64_t request_id, uint64_t digest, unsigned long set);
/* The join rule for a found entry at time now; SM_RETRY_AGAIN fills *again
 * with a copy of the reply (no bytes: out of memory) and counts it sent. */
sm_retry sm_cache_retry(sm_reply_cache *c, sm_cache_entry *e, double now, sm_lcm_bytes *again);
/* An entry for a request about to be queued (at most `in_flight` of them
 * may wait for their reply at once). */
sm_cache_entry *sm_cache_claim(sm_reply_cache *c, int64_t request_id, uint64_t digest, unsigned long set);
/* Its reply (owned by the cache from now), sent at time now. */
void sm_cache_done(sm_reply_cache *c, sm_cache_entry *e, sm_lcm_bytes reply, double now);

#endif
