/* What the log replay (replay.c) and the log check (log_check.c) share. */
#ifndef SM_REPLAY_INTERNAL_H
#define SM_REPLAY_INTERNAL_H

#include <stdint.h>

#include <lcm/eventlog.h>

#include <selfmotion/lcm.h>

/* The channels a log is read and written on, behind a prefix: each
 * family's (sm_lcm_family) three. */
typedef struct {
    char path[2][256], obstacles[2][256], trajectory[2][256];
} sm_replay_channels;

void sm_replay_channels_init(sm_replay_channels *ch, const char *prefix);

/* The family whose channel of kind (ch->path, ch->obstacles or
 * ch->trajectory) is channel, or -1. */
int sm_replay_family(const char (*kind)[256], const char *channel);

/* A request of family decoded (sm_lcm_path_decode or sm_lcm_arm_path_decode). */
int sm_replay_decode_request(sm_lcm_family family, const void *buf, int size, sm_lcm_path *out);
/* An obstacle set of family decoded. */
sm_lcm_obstacles *sm_replay_decode_obstacles(sm_lcm_family family, const void *buf, int size);

/* A reply written to a log at timestamp on channel. */
void sm_replay_write_reply(lcm_eventlog_t *out, const char *channel, int64_t timestamp, const sm_lcm_bytes *b);

#endif /* SM_REPLAY_INTERNAL_H */
