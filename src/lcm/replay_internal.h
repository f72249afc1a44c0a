/* What the log replay (replay.c) and the log check (log_check.c) share. */
#ifndef SM_REPLAY_INTERNAL_H
#define SM_REPLAY_INTERNAL_H

#include <stdint.h>

#include <lcm/eventlog.h>

#include <selfmotion/lcm.h>

#include "lcm_family.h"

/* The channels a log is read and written on, behind a prefix. */
typedef sm_lcm_channels sm_replay_channels;

/* A reply written to a log at timestamp on channel. */
void sm_replay_write_reply(lcm_eventlog_t *out, const char *channel, int64_t timestamp, const sm_lcm_bytes *b);

#endif /* SM_REPLAY_INTERNAL_H */
