/* The daemon's reply cache and its join rule (cache.h). */
#include <stdlib.h>

#include "cache.h"

int sm_cache_init(sm_reply_cache *c, int keep, int in_flight, size_t budget, double again_after)
{
    *c = (sm_reply_cache){.size = keep + in_flight, .budget = budget, .again_after = again_after};
    c->entries = calloc((size_t)c->size, sizeof *c->entries);
    return c->entries != NULL;
}

void sm_cache_destroy(sm_reply_cache *c)
{
    for (int i = 0; c->entries && i < c->size; i++)
        sm_lcm_bytes_free(&c->entries[i].reply);
    free(c->entries);
    c->entries = NULL;
}

sm_cache_entry *sm_cache_find(sm_reply_cache *c, int64_t id, uint64_t digest, unsigned long set)
{
    for (int i = 0; i < c->size; i++) {
        sm_cache_entry *e = &c->entries[i];
        if (e->state != SM_ENTRY_EMPTY && e->request_id == id && e->digest == digest && e->obstacle_set == set) {
            e->last_use = ++c->use_clock;
            return e;
        }
    }
    return NULL;
}

sm_retry sm_cache_retry(sm_reply_cache *c, sm_cache_entry *e, double now, sm_lcm_bytes *again)
{
    if (e->state != SM_ENTRY_DONE || now - e->last_sent < c->again_after)
        return SM_RETRY_JOINED;
    *again = sm_lcm_bytes_copy(&e->reply);
    e->last_sent = now;
    return SM_RETRY_AGAIN;
}

/* The least recently used done entry other than keep, if any. */
static sm_cache_entry *least_recent_done(sm_reply_cache *c, const sm_cache_entry *keep)
{
    sm_cache_entry *victim = NULL;
    for (int i = 0; i < c->size; i++) {
        sm_cache_entry *e = &c->entries[i];
        if (e->state == SM_ENTRY_DONE && e != keep && (!victim || e->last_use < victim->last_use))
            victim = e;
    }
    return victim;
}

static void drop(sm_reply_cache *c, sm_cache_entry *e)
{
    c->bytes -= (size_t)e->reply.size;
    sm_lcm_bytes_free(&e->reply);
    e->state = SM_ENTRY_EMPTY;
}

/* There is room for every request in flight plus `keep` done ones, so an
 * empty or a done entry always exists. */
sm_cache_entry *sm_cache_claim(sm_reply_cache *c, int64_t id, uint64_t digest, unsigned long set)
{
    sm_cache_entry *e = NULL;
    for (int i = 0; i < c->size && !e; i++)
        if (c->entries[i].state == SM_ENTRY_EMPTY)
            e = &c->entries[i];
    if (!e)
        drop(c, e = least_recent_done(c, NULL));
    *e = (sm_cache_entry){.state = SM_ENTRY_IN_FLIGHT, .request_id = id, .digest = digest, .obstacle_set = set,
                          .last_use = ++c->use_clock};
    return e;
}

void sm_cache_done(sm_reply_cache *c, sm_cache_entry *e, sm_lcm_bytes reply, double now)
{
    e->state = SM_ENTRY_DONE;
    e->last_sent = now;
    e->reply = reply;
    c->bytes += (size_t)reply.size;
    for (sm_cache_entry *victim; c->bytes > c->budget && (victim = least_recent_done(c, e));)
        drop(c, victim);
}
