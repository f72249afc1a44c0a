/* Offline replay of an LCM log through the daemon's code path: obstacle sets
 * and path requests in log order, replies written to another log. */
#include <stdio.h>
#include <string.h>

#include "replay_internal.h"

void sm_replay_write_reply(lcm_eventlog_t *out, const char *channel, int64_t timestamp, const sm_lcm_bytes *b)
{
    lcm_eventlog_event_t ev;
    memset(&ev, 0, sizeof ev);
    ev.timestamp = timestamp;
    ev.channellen = (int32_t)strlen(channel);
    ev.datalen = b->size;
    ev.channel = (char *)channel;
    ev.data = b->data;
    lcm_eventlog_write_event(out, &ev);
}

/* current: each family's newest obstacle set. */
static void handle_event(const lcm_eventlog_event_t *ev, const sm_replay_channels *ch, sm_planner *planner,
                         sm_lcm_obstacles *current[2], lcm_eventlog_t *out, sm_replay_stats *st)
{
    static sm_lcm_path path;
    int f = sm_lcm_channel_family(ch->obstacles, ev->channel);
    if (f >= 0) {
        sm_lcm_obstacles *set = sm_lcm_family_of((sm_lcm_family)f)->decode_obstacles(ev->data, ev->datalen);
        if (!set) {
            st->decode_errors++;
            return;
        }
        sm_lcm_obstacles_release(current[f]);
        current[f] = set;
        return;
    }
    if ((f = sm_lcm_channel_family(ch->path, ev->channel)) < 0)
        return;
    if (!sm_lcm_family_of((sm_lcm_family)f)->decode_path(ev->data, ev->datalen, &path)) {
        st->decode_errors++;
        return;
    }
    st->requests++;
    sm_lcm_bytes reply;
    /* The reply's utime is the request's log time, so a replay repeats. */
    sm_lcm_answer(planner, &path, current[f], ev->timestamp, 0.0, &reply, NULL);
    if (reply.data) {
        sm_replay_write_reply(out, ch->trajectory[f], ev->timestamp, &reply);
        st->replies++;
    }
    sm_lcm_bytes_free(&reply);
}

int sm_replay_log(const char *in_path, const char *out_path, const char *prefix,
                  sm_replay_stats *stats, char *msg, size_t len)
{
    sm_replay_channels ch;
    sm_lcm_channels_init(&ch, prefix);
    memset(stats, 0, sizeof *stats);
    lcm_eventlog_t *in = lcm_eventlog_create(in_path, "r");
    if (!in)
        return snprintf(msg, len, "--lcm-log-in: cannot read %s", in_path), 0;
    lcm_eventlog_t *out = lcm_eventlog_create(out_path, "w");
    if (!out) {
        lcm_eventlog_destroy(in);
        return snprintf(msg, len, "--lcm-log-out: cannot write %s", out_path), 0;
    }
    sm_planner *planner = sm_planner_create();
    sm_lcm_obstacles *current[2] = {NULL, NULL};
    for (lcm_eventlog_event_t *ev; planner && (ev = lcm_eventlog_read_next_event(in));) {
        handle_event(ev, &ch, planner, current, out, stats);
        lcm_eventlog_free_event(ev);
    }
    sm_lcm_obstacles_release(current[0]);
    sm_lcm_obstacles_release(current[1]);
    sm_planner_destroy(planner);
    lcm_eventlog_destroy(out);
    lcm_eventlog_destroy(in);
    if (!planner)
        return snprintf(msg, len, "out of memory"), 0;
    return 1;
}
