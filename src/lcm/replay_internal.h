/* What the log replay (replay.c) and the log check (log_check.c) share. */
#ifndef SM_REPLAY_INTERNAL_H
#define SM_REPLAY_INTERNAL_H

#include <stdint.h>

#include <lcm/eventlog.h>

#include <selfmotion/lcm.h>

/* The channels a log is read and written on, behind a prefix. */
typedef sm_lcm_channels sm_replay_channels;

/* A request of family decoded (sm_lcm_path_decode or sm_lcm_arm_path_decode). */
int sm_replay_decode_request(sm_lcm_family family, const void *buf, int size, sm_lcm_path *out);
/* An obstacle set of family decoded. */
sm_lcm_obstacles *sm_replay_decode_obstacles(sm_lcm_family family, const void *buf, int size);

/* A reply written to a log at timestamp on channel. */
void sm_replay_write_reply(lcm_eventlog_t *out, const char *channel, int64_t timestamp, const sm_lcm_bytes *b);

#endif /* SM_REPLAY_INTERNAL_H */
