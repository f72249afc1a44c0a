/* Several daemons on one bus, with no coordinator: each keeps the instances
 * it has heard (their heartbeats) in the last SM_FLEET_SILENCE seconds, and
 * takes a request only when its own instance wins weighted rendezvous
 * hashing of (request_id, instance) over that set.  Every daemon computes
 * the same winner from the same set, so each request has one owner; when
 * a member goes silent (or says it is stopping) only its share moves, to
 * the others in proportion to their weights.  Not synchronised; the LCM
 * thread alone uses it. */
#ifndef SM_DAEMON_FLEET_H
#define SM_DAEMON_FLEET_H

#include <stdint.h>

#define SM_FLEET_MAX 64
#define SM_FLEET_NAME 128
#define SM_FLEET_SILENCE 2.5 /* seconds: two and a half missed heartbeats */

typedef struct {
    char name[SM_FLEET_NAME];
    int weight;   /* its workers: the plans it runs at once */
    double heard; /* monotonic seconds */
    int stopping;
} sm_fleet_member;

typedef struct {
    sm_fleet_member self;
    sm_fleet_member others[SM_FLEET_MAX];
    int count;
} sm_fleet;

void sm_fleet_init(sm_fleet *f, const char *self, int weight);
/* A heartbeat from name (one's own is ignored).  0 when the table is full
 * of live members: that one is left out, and plans what it wins too.  2
 * when name is new to the table (or back after a silence, or a stop: a
 * restart under the same --instance): the daemon
 * answers with a heartbeat of its own at once, so that a newcomer, which
 * may have started too soon to hear the others' last ones, learns of it
 * now rather than a second later and does not plan its share meanwhile. */
int sm_fleet_heard(sm_fleet *f, const char *name, int weight, int stopping, double now);
/* The members that share the requests now, self included. */
int sm_fleet_size(const sm_fleet *f, double now);
/* The member that wins request_id now (self when alone). */
const sm_fleet_member *sm_fleet_owner(const sm_fleet *f, int64_t request_id, double now);
int sm_fleet_owns(const sm_fleet *f, int64_t request_id, double now);

#endif
