/* LCM glue: the only place that encodes and decodes selfmotion's LCM types.
 * The daemon and the log replay of selfmotion-plan both answer requests
 * through sm_lcm_answer, so a reply is the same whichever way it came. */
#ifndef SM_LCM_H
#define SM_LCM_H

#include <stdint.h>
#include <stdio.h>

#include <selfmotion/selfmotion.h>

#ifdef __cplusplus
extern "C" {
#endif

#define SM_LCM_CHANNEL_PATH "SELFMOTION_PATH"
#define SM_LCM_CHANNEL_OBSTACLES "SELFMOTION_OBSTACLES"
#define SM_LCM_CHANNEL_TRAJECTORY "SELFMOTION_TRAJECTORY"
#define SM_LCM_CHANNEL_PROGRESS "SELFMOTION_PROGRESS"
#define SM_LCM_CHANNEL_STATUS "SELFMOTION_STATUS"
/* The seven-joint arms' requests, obstacles, replies and progress (a
 * channel of its own, so that a client of one family never reads the other
 * family's reports for a request_id both use). */
#define SM_LCM_CHANNEL_ARM_PATH "SELFMOTION_ARM_PATH"
#define SM_LCM_CHANNEL_ARM_OBSTACLES "SELFMOTION_ARM_OBSTACLES"
#define SM_LCM_CHANNEL_ARM_TRAJECTORY "SELFMOTION_ARM_TRAJECTORY"
#define SM_LCM_CHANNEL_ARM_PROGRESS "SELFMOTION_ARM_PROGRESS"

/* Which types a request came in and is answered in: path_request_t,
 * obstacle_set_t and joint_trajectory_t (the planar arm), or
 * arm_path_request_t, obstacle3_set_t and arm_trajectory_t (the seven-joint
 * arms). */
typedef enum { SM_LCM_PLANAR = 0, SM_LCM_ARM = 1 } sm_lcm_family;

/* Each family's request, obstacle, reply and progress channel behind a
 * prefix (indexed by sm_lcm_family). */
typedef struct {
    char path[2][256], obstacles[2][256], trajectory[2][256], progress[2][256];
} sm_lcm_channels;

void sm_lcm_channels_init(sm_lcm_channels *ch, const char *prefix);
/* The family whose channel in names (ch->path, ch->obstacles or
 * ch->trajectory) is channel, or -1. */
int sm_lcm_channel_family(const char (*names)[256], const char *channel);

/* joint_trajectory_t.status */
enum {
    SM_LCM_OK = 0,
    SM_LCM_INFEASIBLE = 1,
    SM_LCM_INVALID = 2,
    SM_LCM_BUSY = 3,
    SM_LCM_INTERNAL = 4,
    SM_LCM_UNAVAILABLE = 5, /* the daemon is stopping: resend elsewhere */
    SM_LCM_TIMEOUT = 6      /* the deadline came first; the best plan is infeasible */
};

/* Computes the types' fingerprints once: the generated code caches them in
 * unsynchronised statics, so a threaded program calls this before it starts
 * its threads. */
void sm_lcm_prepare(void);

/* An obstacle set as received: shared, reference counted, immutable. */
typedef struct sm_lcm_obstacles sm_lcm_obstacles;

/* NULL when the bytes are not an obstacle_set_t (or out of memory).  A set
 * that decodes but is not valid is returned with its reason. */
sm_lcm_obstacles *sm_lcm_obstacles_decode(const void *buf, int size);
/* The same for an obstacle3_set_t. */
sm_lcm_obstacles *sm_lcm_arm_obstacles_decode(const void *buf, int size);
sm_lcm_family sm_lcm_obstacles_family(const sm_lcm_obstacles *set);
const char *sm_lcm_obstacles_error(const sm_lcm_obstacles *set); /* NULL if valid */
int64_t sm_lcm_obstacles_utime(const sm_lcm_obstacles *set);
int sm_lcm_obstacles_count(const sm_lcm_obstacles *set);
sm_lcm_obstacles *sm_lcm_obstacles_retain(sm_lcm_obstacles *set);
void sm_lcm_obstacles_release(sm_lcm_obstacles *set);

/* A decoded path request. */
typedef struct {
    sm_lcm_family family;
    int64_t request_id, utime;
    uint64_t digest; /* of the content, utime left out: spots a client's retry */
    char name[128];
    sm_request req; /* zeros replaced by defaults; obstacles not yet attached */
    char error[SM_MESSAGE_LEN]; /* non-empty: invalid before planning */
} sm_lcm_path;

/* 0 when the bytes are not a path_request_t. */
int sm_lcm_path_decode(const void *buf, int size, sm_lcm_path *out);
/* 1 when the bytes are another version's path_request_t: long enough for
 * utime and request_id (first in every version), which out then gets, with
 * an error naming the type and version this one reads, and a fingerprint
 * that is none of this version's types.  Bytes that neither call takes are
 * garbage. */
int sm_lcm_path_other_version(const void *buf, int size, sm_lcm_path *out);
/* The same two for arm_path_request_t. */
int sm_lcm_arm_path_decode(const void *buf, int size, sm_lcm_path *out);
int sm_lcm_arm_path_other_version(const void *buf, int size, sm_lcm_path *out);

/* An encoded message, malloc'd. */
typedef struct {
    void *data;
    int size;
} sm_lcm_bytes;

void sm_lcm_bytes_free(sm_lcm_bytes *b);
/* A copy of b (no bytes: out of memory). */
sm_lcm_bytes sm_lcm_bytes_copy(const sm_lcm_bytes *b);

/* Plans path against obstacles (NULL for none; a set of path's family) and
 * encodes the reply of its family, which says the request waited
 * queue_seconds first.  Returns the
 * joint_trajectory_t status; out->data is NULL only when out of memory.
 * final, if not NULL, gets the finished plan's figures for a last progress
 * message. */
int sm_lcm_answer(sm_planner *planner, const sm_lcm_path *path, const sm_lcm_obstacles *obstacles,
                  int64_t utime, double queue_seconds, sm_lcm_bytes *out, sm_progress *final);

/* A plan's reply: what sm_lcm_answer sends for res.  Returns its status. */
int sm_lcm_encode_result(int64_t request_id, int64_t obstacles_utime, int64_t utime, const sm_result *res,
                         sm_lcm_bytes *out);

/* A reply without a plan (STATUS_BUSY, STATUS_INTERNAL): a
 * joint_trajectory_t, or with sm_lcm_encode_refusal the type of path's
 * family. */
int sm_lcm_encode_bare_reply(int64_t request_id, int64_t obstacles_utime, int64_t utime, int status,
                             const char *message, sm_lcm_bytes *out);
int sm_lcm_encode_refusal(const sm_lcm_path *path, int64_t obstacles_utime, int64_t utime, int status,
                          const char *message, sm_lcm_bytes *out);

int sm_lcm_encode_progress(int64_t request_id, int64_t utime, const sm_progress *progress, int done,
                           sm_lcm_bytes *out);

/* The client's side, for tools: a request and an obstacle set encoded, and a
 * reply's request_id, status, plan time and obstacle set read back (0 when
 * it does not decode). */
int sm_lcm_encode_request(int64_t request_id, int64_t utime, const char *name, const sm_request *req,
                          sm_lcm_bytes *out);
int sm_lcm_encode_obstacles(int64_t utime, const sm_obstacle *obstacles, int count, sm_lcm_bytes *out);
/* A seven-joint arm's request (req->robot not SM_ROBOT_PLANAR3R) as an
 * arm_path_request_t, and its obstacles as an obstacle3_set_t. */
int sm_lcm_encode_arm_request(int64_t request_id, int64_t utime, const char *name, const sm_request *req,
                              sm_lcm_bytes *out);
int sm_lcm_encode_arm_obstacles(int64_t utime, const sm_obstacle3 *obstacles, int count, sm_lcm_bytes *out);
typedef struct {
    int64_t request_id;
    int status;
    double solve_seconds;
    int64_t obstacles_utime;
    int deadline_reached;
    sm_lcm_family family; /* a joint_trajectory_t or an arm_trajectory_t */
} sm_lcm_reply_info;

int sm_lcm_reply_peek(const void *buf, int size, sm_lcm_reply_info *info);

/* ---- replies compared (selfmotion-plan --lcm-log-check) ---- */

/* A decoded joint_trajectory_t. */
typedef struct sm_lcm_reply sm_lcm_reply;

/* NULL when the bytes are neither a joint_trajectory_t nor an
 * arm_trajectory_t (their counts checked against the bytes first, as a
 * request's are) or out of memory.  info, if not NULL, gets what
 * sm_lcm_reply_peek reads.  Replies of two families differ in "type". */
sm_lcm_reply *sm_lcm_reply_decode(const void *buf, int size, sm_lcm_reply_info *info);
void sm_lcm_reply_free(sm_lcm_reply *reply);

/* One field in which two replies differ: its name as the .lcm file spells
 * it ("samples[12].q[1]", "feasible_intervals[0].lo") and the two values as
 * text (doubles to 17 digits, so that they read back to the same bits). */
typedef struct {
    char field[64];
    char a[128], b[128];
} sm_lcm_difference;

/* Compares every field of a and b but utime and solve_seconds, the nested
 * samples and intervals element by element (as far as both have them; the
 * counts are fields too).  Doubles: with tolerance 0 bit for bit (-0 is not
 * 0), else within |a - b| <= tolerance * max(|a|, |b|); two NaNs are equal
 * either way.  Integers and the message are equal or not.  Returns how many
 * values differ; the first max of them go to diffs. */
long sm_lcm_reply_compare(const sm_lcm_reply *a, const sm_lcm_reply *b, double tolerance,
                          sm_lcm_difference *diffs, int max);

typedef struct {
    const char *version, *instance;
    int stopping;
    int32_t fleet_size;
    double uptime_seconds;
    int64_t requests_received, replies_sent, decode_errors, other_version_requests, invalid_requests,
        busy_replies, unavailable_replies, timeouts, deadlines_reached, requests_for_others,
        duplicate_requests, joined_retries, obstacle_sets, invalid_obstacle_sets;
    int32_t queue_depth, queue_capacity, workers, in_flight;
    double mean_plan_ms, max_plan_ms;
} sm_lcm_counters;

int sm_lcm_encode_status(int64_t utime, const sm_lcm_counters *c, sm_lcm_bytes *out);

/* A heartbeat's sender, as the fleet reads it (its instance, cut to 127
 * bytes, workers and stopping) and how many it shares the requests with;
 * 0 when the bytes are not a daemon_status_t. */
typedef struct {
    char instance[128];
    int32_t workers, fleet_size;
    int stopping;
} sm_lcm_sender;

int sm_lcm_status_sender(const void *buf, int size, sm_lcm_sender *out);

/* Another version's heartbeat: 1 when the bytes carry a fingerprint none of
 * this version's types has, then the first two fields every version of
 * daemon_status_t keeps (utime, and version: a string of at most 63
 * printable characters), which is copied into version (cap bytes); 0 for
 * anything else, this version's types and junk included. */
int sm_lcm_status_other_version(const void *buf, int size, char *version, size_t cap);

/* ---- the LCM log replay (selfmotion-plan --lcm-log-in) ---- */

typedef struct {
    long requests, replies, decode_errors;
} sm_replay_stats;

/* Answers every path request of the log at in_path (with the obstacle set
 * current at that point of the log) and writes the replies to out_path.
 * Returns 0 with a message when a log cannot be opened. */
int sm_replay_log(const char *in_path, const char *out_path, const char *prefix,
                  sm_replay_stats *stats, char *msg, size_t len);

/* ---- the log checked against itself (selfmotion-plan --lcm-log-check) ---- */

/* Differences printed per request; the rest are counted. */
#define SM_REPLAY_CHECK_LINES 10

typedef struct {
    long requests;      /* request_ids whose request is in the log */
    long compared, equal, differ;
    long no_reply;      /* no recorded reply answers the request, or none with its set */
    long only_busy;     /* every recorded reply is STATUS_BUSY or STATUS_UNAVAILABLE: none planned */
    long cut_short;     /* the recorded plan was cut short by a deadline: a replay may differ */
    long decode_errors; /* messages on the three channels that did not decode */
    long reply_decode_errors; /* of them, recorded replies: a damaged log, or other types */
} sm_replay_check_stats;

/* Reads the whole log at in_path (requests, obstacle sets, replies), then
 * plans each request_id again as sm_replay_log would, as it was last
 * logged, and compares the reply with the recorded one
 * (sm_lcm_reply_compare with tolerance).  The recorded one is the first
 * not STATUS_BUSY against the obstacle set current when the request was
 * logged, else the first against a set the log holds or against none; the
 * request is planned against the set that reply names (obstacles_utime),
 * so that the replay has the daemon's inputs (the first choice is
 * tools/selfmotion_lcm.py read_log's too).  Differences (recorded !=
 * replayed) and the requests it could not compare go to report, a line
 * each; the replies it planned to out_path unless it is NULL.  SM_OK when it ran (stats say what it found), else SM_INVALID (a
 * log cannot be read or written) or SM_INTERNAL (out of memory) with a
 * message. */
sm_status sm_replay_check(const char *in_path, const char *out_path, const char *prefix, double tolerance,
                          FILE *report, sm_replay_check_stats *stats, char *msg, size_t len);

#ifdef __cplusplus
}
#endif

#endif /* SM_LCM_H */
