/* Offline replay of an LCM log through the daemon's code path: obstacle sets
 * and path requests in log order, replies written to another log. */
#include <stdio.h>
#include <string.h>

#include "replay_internal.h"

void sm_replay_channels_init(sm_replay_channels *ch, const char *prefix)
{
    snprintf(ch->path, sizeof ch->path, "%s%s", prefix, SM_LCM_CHANNEL_PATH);
    snprintf(ch->obstacles, sizeof ch->obstacles, "%s%s", prefix, SM_LCM_CHANNEL_OBSTACLES);
    snprintf(ch->trajectory, sizeof ch->trajectory, "%s%s", prefix, SM_LCM_CHANNEL_TRAJECTORY);
}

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

static void handle_event(const lcm_eventlog_event_t *ev, const sm_replay_channels *ch, sm_planner *planner,
                         sm_lcm_obstacles **current, lcm_eventlog_t *out, sm_replay_stats *st)
{
    static sm_lcm_path path;
    if (strcmp(ev->channel, ch->obstacles) == 0) {
        sm_lcm_obstacles *set = sm_lcm_obstacles_decode(ev->data, ev->datalen);
        if (!set) {
            st->decode_errors++;
            return;
        }
        sm_lcm_obstacles_release(*current);
        *current = set;
        return;
    }
    if (strcmp(ev->channel, ch->path) != 0)
        return;
    if (!sm_lcm_path_decode(ev->data, ev->datalen, &path)) {
        st->decode_errors++;
        return;
    }
    st->requests++;
    sm_lcm_bytes reply;
    /* The reply's utime is the request's log time, so a replay repeats. */
    sm_lcm_answer(planner, &path, *current, ev->timestamp, 0.0, &reply, NULL);
    if (reply.data) {
        sm_replay_write_reply(out, ch->trajectory, ev->timestamp, &reply);
        st->replies++;
    }
    sm_lcm_bytes_free(&reply);
}

int sm_replay_log(const char *in_path, const char *out_path, const char *prefix,
                  sm_replay_stats *stats, char *msg, size_t len)
{
    sm_replay_channels ch;
    sm_replay_channels_init(&ch, prefix);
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
    sm_lcm_obstacles *current = NULL;
    for (lcm_eventlog_event_t *ev; planner && (ev = lcm_eventlog_read_next_event(in));) {
        handle_event(ev, &ch, planner, &current, out, stats);
        lcm_eventlog_free_event(ev);
    }
    sm_lcm_obstacles_release(current);
    sm_planner_destroy(planner);
    lcm_eventlog_destroy(out);
    lcm_eventlog_destroy(in);
    if (!planner)
        return snprintf(msg, len, "out of memory"), 0;
    return 1;
}
