/* Weighted rendezvous (highest random weight) hashing: a member's score for
 * a request is -weight / ln(u), u uniform in (0, 1) from a hash of the pair,
 * and the highest score wins.  Each member then wins in proportion to its
 * weight, and removing one changes the owner of its requests only. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "fleet.h"

void sm_fleet_init(sm_fleet *f, const char *self, int weight)
{
    memset(f, 0, sizeof *f);
    snprintf(f->self.name, sizeof f->self.name, "%s", self);
    f->self.weight = weight > 0 ? weight : 1;
}

static int live(const sm_fleet_member *m, double now)
{
    return !m->stopping && now - m->heard <= SM_FLEET_SILENCE;
}

int sm_fleet_heard(sm_fleet *f, const char *name, int weight, int stopping, double now)
{
    if (strcmp(name, f->self.name) == 0)
        return 1;
    sm_fleet_member *slot = NULL;
    for (int i = 0; i < f->count && !slot; i++)
        if (strcmp(f->others[i].name, name) == 0)
            slot = &f->others[i];
    int new = !slot || now - slot->heard > SM_FLEET_SILENCE || (slot->stopping && !stopping);
    for (int i = 0; i < f->count && !slot; i++)
        if (now - f->others[i].heard > SM_FLEET_SILENCE) /* a silent one's place */
            slot = &f->others[i];
    if (!slot && f->count < SM_FLEET_MAX)
        slot = &f->others[f->count++];
    if (!slot)
        return 0;
    snprintf(slot->name, sizeof slot->name, "%s", name);
    slot->weight = weight > 0 ? weight : 1;
    slot->heard = now;
    slot->stopping = stopping;
    return new ? 2 : 1;
}

int sm_fleet_size(const sm_fleet *f, double now)
{
    int n = 1;
    for (int i = 0; i < f->count; i++)
        n += live(&f->others[i], now);
    return n;
}

static uint64_t mix(uint64_t z)
{
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull; /* splitmix64's finaliser */
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
}

static double score(const sm_fleet_member *m, int64_t request_id)
{
    uint64_t h = 0xcbf29ce484222325ull; /* FNV-1a of the name */
    for (const char *c = m->name; *c; c++)
        h = (h ^ (unsigned char)*c) * 0x100000001b3ull;
    h = mix(h ^ mix((uint64_t)request_id));
    double u = ((double)(h >> 11) + 0.5) * 0x1p-53; /* in (0, 1) */
    return -(double)m->weight / log(u);
}

const sm_fleet_member *sm_fleet_owner(const sm_fleet *f, int64_t request_id, double now)
{
    const sm_fleet_member *best = &f->self;
    double best_score = score(best, request_id);
    for (int i = 0; i < f->count; i++) {
        const sm_fleet_member *m = &f->others[i];
        if (!live(m, now))
            continue;
        double s = score(m, request_id);
        if (s > best_score || (s == best_score && strcmp(m->name, best->name) < 0)) {
            best = m;
            best_score = s;
        }
    }
    return best;
}

int sm_fleet_owns(const sm_fleet *f, int64_t request_id, double now)
{
    return sm_fleet_owner(f, request_id, now) == &f->self;
}
