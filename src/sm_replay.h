/* selfmotion-plan's LCM log replay. */
#ifndef SM_REPLAY_H
#define SM_REPLAY_H

#include <stddef.h>

#include "sm_lcm.h"

typedef struct {
    long requests, replies, decode_errors;
} sm_replay_stats;

/* Answers every path request of the log at in_path (with the obstacle set
 * current at that point of the log) and writes the replies to out_path.
 * Returns 0 with a message when a log cannot be opened. */
int sm_replay_log(const char *in_path, const char *out_path, const char *prefix,
                  sm_replay_stats *stats, char *msg, size_t len);

#endif
