/* The daemon's outbox (see sm_outbox.h). */
#include <stdlib.h>
#include <string.h>

#include "outbox.h"

static int append(sm_outbox *o, const char *channel, sm_lcm_bytes bytes, sm_out_kind kind,
                  int64_t request_id)
{
    sm_out_item *it = malloc(sizeof *it);
    if (!it) {
        sm_lcm_bytes_free(&bytes);
        return 0;
    }
    *it = (sm_out_item){NULL, channel, bytes, kind, request_id};
    if (o->tail)
        o->tail->next = it;
    else
        o->head = it;
    o->tail = it;
    return 1;
}

int sm_outbox_push_reply(sm_outbox *o, const char *channel, sm_lcm_bytes bytes, int64_t request_id)
{
    return append(o, channel, bytes, SM_OUT_REPLY, request_id);
}

int sm_outbox_push_progress(sm_outbox *o, const char *channel, sm_lcm_bytes bytes, int64_t request_id,
                            int done)
{
    sm_out_kind kind = done ? SM_OUT_PROGRESS_DONE : SM_OUT_PROGRESS;
    /* Short: besides the replies and closing reports not yet published, the
     * outbox holds at most one report per request_id. */
    for (sm_out_item *it = o->head; it; it = it->next)
        if (it->kind == SM_OUT_PROGRESS && it->request_id == request_id && strcmp(it->channel, channel) == 0) {
            sm_lcm_bytes_free(&it->bytes);
            it->bytes = bytes;
            it->channel = channel;
            it->kind = kind;
            return 1;
        }
    return append(o, channel, bytes, kind, request_id);
}

int sm_outbox_empty(const sm_outbox *o) { return o->head == NULL; }

sm_out_item *sm_outbox_take(sm_outbox *o)
{
    sm_out_item *all = o->head;
    o->head = o->tail = NULL;
    return all;
}

void sm_out_item_free(sm_out_item *it)
{
    if (!it)
        return;
    sm_lcm_bytes_free(&it->bytes);
    free(it);
}
