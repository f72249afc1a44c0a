/* selfmotion-plan --lcm-log-check: a log's requests planned again, each
 * reply compared with the one the log recorded.  The whole log is read
 * first: which recorded reply answers a request depends on the obstacle set
 * current when the request was logged, and a retry logs it again. */
#include <stdlib.h>
#include <string.h>

#include "replay_internal.h"

/* The first reply recorded for a request against one obstacle set that is
 * a plan (not STATUS_BUSY or STATUS_UNAVAILABLE): later ones are copies for
 * retries. */
typedef struct {
    int64_t obstacles_utime;
    sm_lcm_reply *reply;
    int deadline_reached; /* cut short: where a search stops depends on the machine */
} recorded_reply;

/* One request_id of the log, of one family (the planar arm's types or the
 * seven-joint arms'). */
typedef struct {
    sm_lcm_family family;
    int64_t request_id;
    int logged; /* its request is in the log, not only replies to it */
    char name[128];
    sm_lcm_bytes request;    /* as last logged (a retry replaces the original) */
    int64_t timestamp;       /* of that logging */
    sm_lcm_obstacles *set;   /* current then; NULL for none */
    recorded_reply *replies; /* in log order, one per obstacle set */
    int num_replies;
    int busy, unavailable; /* a STATUS_BUSY, a STATUS_UNAVAILABLE reply was recorded */
} entry;

typedef struct {
    entry *items;
    long count, capacity;
    sm_lcm_obstacles *current[2]; /* each family's */
    sm_lcm_obstacles **sets; /* every set of the log, one per family and utime: the newest */
    long num_sets, sets_capacity;
    sm_lcm_path *path; /* room to decode a request in: an sm_lcm_path is large */
    long decode_errors, reply_decode_errors;
    int out_of_memory;
} contents;

/* Replies follow their requests closely: the search starts at the newest. */
static entry *find_entry(contents *c, sm_lcm_family family, int64_t id)
{
    for (long i = c->count - 1; i >= 0; i--)
        if (c->items[i].request_id == id && c->items[i].family == family)
            return &c->items[i];
    return NULL;
}

static entry *entry_for(contents *c, sm_lcm_family family, int64_t id)
{
    entry *e = find_entry(c, family, id);
    if (e)
        return e;
    if (c->count == c->capacity) {
        long capacity = c->capacity ? 2 * c->capacity : 64;
        entry *items = realloc(c->items, sizeof *items * (size_t)capacity);
        if (!items)
            return NULL;
        c->items = items;
        c->capacity = capacity;
    }
    e = &c->items[c->count++];
    memset(e, 0, sizeof *e);
    e->family = family;
    e->request_id = id;
    return e;
}

static sm_lcm_obstacles **find_set(const contents *c, sm_lcm_family family, int64_t utime)
{
    for (long i = c->num_sets - 1; i >= 0; i--)
        if (sm_lcm_obstacles_utime(c->sets[i]) == utime && sm_lcm_obstacles_family(c->sets[i]) == family)
            return &c->sets[i];
    return NULL;
}

/* Kept by utime, the name a reply gives the set it was planned against. */
static int keep_set(contents *c, sm_lcm_obstacles *set)
{
    sm_lcm_obstacles **slot = find_set(c, sm_lcm_obstacles_family(set), sm_lcm_obstacles_utime(set));
    if (!slot && c->num_sets == c->sets_capacity) {
        long capacity = c->sets_capacity ? 2 * c->sets_capacity : 16;
        sm_lcm_obstacles **sets = realloc(c->sets, sizeof *sets * (size_t)capacity);
        if (!sets)
            return 0;
        c->sets = sets;
        c->sets_capacity = capacity;
    }
    if (slot)
        sm_lcm_obstacles_release(*slot);
    else
        slot = &c->sets[c->num_sets++];
    *slot = sm_lcm_obstacles_retain(set);
    return 1;
}

static void read_obstacles(contents *c, sm_lcm_family family, const lcm_eventlog_event_t *ev)
{
    sm_lcm_obstacles *set = sm_lcm_family_of(family)->decode_obstacles(ev->data, ev->datalen);
    if (!set) {
        c->decode_errors++;
        return;
    }
    sm_lcm_obstacles_release(c->current[family]);
    c->current[family] = set;
    c->out_of_memory |= !keep_set(c, set);
}

static void read_request(contents *c, sm_lcm_family family, const lcm_eventlog_event_t *ev)
{
    if (!sm_lcm_family_of(family)->decode_path(ev->data, ev->datalen, c->path)) {
        c->decode_errors++;
        return;
    }
    sm_lcm_bytes bytes = {ev->data, ev->datalen};
    entry *e = entry_for(c, family, c->path->request_id);
    sm_lcm_bytes copy = sm_lcm_bytes_copy(&bytes);
    if (!e || !copy.data) {
        sm_lcm_bytes_free(&copy);
        c->out_of_memory = 1;
        return;
    }
    sm_lcm_bytes_free(&e->request);
    sm_lcm_obstacles_release(e->set);
    e->logged = 1;
    snprintf(e->name, sizeof e->name, "%s", c->path->name);
    e->request = copy;
    e->timestamp = ev->timestamp;
    e->set = sm_lcm_obstacles_retain(c->current[family]);
}

static int has_reply_for(const entry *e, int64_t obstacles_utime)
{
    for (int i = 0; i < e->num_replies; i++)
        if (e->replies[i].obstacles_utime == obstacles_utime)
            return 1;
    return 0;
}

static void read_reply(contents *c, sm_lcm_family family, const lcm_eventlog_event_t *ev)
{
    sm_lcm_reply_info info;
    sm_lcm_reply *reply = sm_lcm_reply_decode(ev->data, ev->datalen, &info);
    /* the other family's type on this channel is not a reply either */
    if (reply && info.family != family) {
        sm_lcm_reply_free(reply);
        reply = NULL;
    }
    if (!reply) {
        c->decode_errors++;
        c->reply_decode_errors++;
        return;
    }
    entry *e = entry_for(c, family, info.request_id);
    recorded_reply *more = NULL;
    int planned = info.status != SM_LCM_BUSY && info.status != SM_LCM_UNAVAILABLE;
    int keep = e && planned && !has_reply_for(e, info.obstacles_utime);
    if (e) {
        e->busy |= info.status == SM_LCM_BUSY;
        e->unavailable |= info.status == SM_LCM_UNAVAILABLE;
    }
    if (keep && (more = realloc(e->replies, sizeof *more * (size_t)(e->num_replies + 1)))) {
        e->replies = more;
        e->replies[e->num_replies++] = (recorded_reply){info.obstacles_utime, reply, info.deadline_reached};
        return;
    }
    c->out_of_memory |= !e || (keep && !more);
    sm_lcm_reply_free(reply);
}

static void read_event(contents *c, const sm_replay_channels *ch, const lcm_eventlog_event_t *ev)
{
    int f;
    if ((f = sm_lcm_channel_family(ch->obstacles, ev->channel)) >= 0)
        read_obstacles(c, (sm_lcm_family)f, ev);
    else if ((f = sm_lcm_channel_family(ch->path, ev->channel)) >= 0)
        read_request(c, (sm_lcm_family)f, ev);
    else if ((f = sm_lcm_channel_family(ch->trajectory, ev->channel)) >= 0)
        read_reply(c, (sm_lcm_family)f, ev);
}

static int file_is_empty(const char *path)
{
    FILE *f = fopen(path, "rb");
    int empty = f && fgetc(f) == EOF;
    if (f)
        fclose(f);
    return empty;
}

static sm_status read_log(const char *in_path, const sm_replay_channels *ch, contents *c, char *msg,
                          size_t len)
{
    lcm_eventlog_t *in = lcm_eventlog_create(in_path, "r");
    if (!in)
        return snprintf(msg, len, "--lcm-log-in: cannot read %s", in_path), SM_INVALID;
    long events = 0;
    for (lcm_eventlog_event_t *ev; !c->out_of_memory && (ev = lcm_eventlog_read_next_event(in)); events++) {
        read_event(c, ch, ev);
        lcm_eventlog_free_event(ev);
    }
    lcm_eventlog_destroy(in);
    if (c->out_of_memory)
        return snprintf(msg, len, "out of memory"), SM_INTERNAL;
    /* the reader skips what is not an event: a file of anything else reads as empty */
    if (events == 0 && !file_is_empty(in_path))
        return snprintf(msg, len, "--lcm-log-in: %s is not an LCM log", in_path), SM_INVALID;
    return SM_OK;
}

static void contents_free(contents *c)
{
    for (long i = 0; i < c->count; i++) {
        entry *e = &c->items[i];
        for (int k = 0; k < e->num_replies; k++)
            sm_lcm_reply_free(e->replies[k].reply);
        free(e->replies);
        sm_lcm_bytes_free(&e->request);
        sm_lcm_obstacles_release(e->set);
    }
    free(c->items);
    for (long i = 0; i < c->num_sets; i++)
        sm_lcm_obstacles_release(c->sets[i]);
    free(c->sets);
    sm_lcm_obstacles_release(c->current[0]);
    sm_lcm_obstacles_release(c->current[1]);
    free(c->path);
}

/* The recorded reply a request is checked against, and in *set the
 * obstacle set to plan it with: the one that reply names, so that the
 * replay has the daemon's inputs.  First the reply against the set current
 * when the request was logged, the one its client waited for; else the
 * first against a set the log holds, or against none (the daemon took
 * a newer set, or the log began after the set was sent).  NULL when every
 * reply names a set the log does not hold.  The first choice is also
 * tools/selfmotion_lcm.py read_log's, which draws replies and has no
 * replay to feed: without it, it keeps none, or without a set the first. */
static const recorded_reply *recorded_for(const contents *c, const entry *e, const sm_lcm_obstacles **set)
{
    int64_t current = e->set ? sm_lcm_obstacles_utime(e->set) : 0;
    for (int i = 0; i < e->num_replies; i++)
        if (e->replies[i].obstacles_utime == current) {
            *set = e->set;
            return &e->replies[i];
        }
    for (int i = 0; i < e->num_replies; i++) {
        int64_t utime = e->replies[i].obstacles_utime;
        sm_lcm_obstacles **held = utime ? find_set(c, e->family, utime) : NULL;
        if (!utime || held) {
            *set = held ? *held : NULL;
            return &e->replies[i];
        }
    }
    return NULL;
}

typedef struct {
    sm_planner *planner;
    sm_lcm_path *path;
    lcm_eventlog_t *out; /* NULL: the replies are not written */
    const sm_replay_channels *ch;
    double tolerance;
    FILE *report;
    sm_replay_check_stats *stats;
} checker;

/* A request's name is free text: what would break a report line ("request
 * ID (NAME): ...") is printed as '?'. */
static void print_request(FILE *f, const entry *e)
{
    /* the label tells two families' requests of one request_id apart */
    fprintf(f, "%s %lld", sm_lcm_family_of(e->family)->request_label, (long long)e->request_id);
    if (!e->name[0])
        return;
    fputs(" (", f);
    for (const char *p = e->name; *p; p++)
        fputc(*p < ' ' || *p == 0x7f || *p == ')' ? '?' : *p, f);
    fputc(')', f);
}

static void report_uncompared(checker *k, const entry *e)
{
    print_request(k->report, e);
    if (e->num_replies == 0 && (e->busy || e->unavailable)) {
        fprintf(k->report, ": not compared, only %s recorded\n",
                !e->unavailable ? "STATUS_BUSY" : !e->busy ? "STATUS_UNAVAILABLE"
                                                           : "STATUS_BUSY and STATUS_UNAVAILABLE");
        k->stats->only_busy++;
        return;
    }
    if (e->num_replies == 0)
        fprintf(k->report, ": not compared, no recorded reply\n");
    else
        fprintf(k->report, ": not compared, planned against obstacle set %lld, which the log does not hold\n",
                (long long)e->replies[0].obstacles_utime);
    k->stats->no_reply++;
}

/* The request planned against set as sm_replay_log plans it, and its reply
 * decoded as the recorded one was.  NULL: out of memory. */
static sm_lcm_reply *replay(checker *k, const entry *e, const sm_lcm_obstacles *set)
{
    sm_lcm_bytes bytes;
    if (!sm_lcm_family_of(e->family)->decode_path(e->request.data, e->request.size, k->path)) /* it decoded before */
        return NULL;
    sm_lcm_answer(k->planner, k->path, set, e->timestamp, 0.0, &bytes, NULL);
    if (!bytes.data)
        return NULL;
    if (k->out)
        sm_replay_write_reply(k->out, k->ch->trajectory[e->family], e->timestamp, &bytes);
    sm_lcm_reply *reply = sm_lcm_reply_decode(bytes.data, bytes.size, NULL);
    sm_lcm_bytes_free(&bytes);
    return reply;
}

static void report_differences(checker *k, const entry *e, const sm_lcm_difference *d, long n)
{
    for (long i = 0; i < n && i < SM_REPLAY_CHECK_LINES; i++) {
        print_request(k->report, e);
        fprintf(k->report, ": %s: %s != %s\n", d[i].field, d[i].a, d[i].b);
    }
    if (n > SM_REPLAY_CHECK_LINES) {
        print_request(k->report, e);
        fprintf(k->report, ": %ld more differences, %ld in all\n", n - SM_REPLAY_CHECK_LINES, n);
    }
}

/* 0: out of memory. */
static int check_entry(checker *k, const contents *c, const entry *e)
{
    const sm_lcm_obstacles *set = e->set;
    const recorded_reply *want = recorded_for(c, e, &set);
    sm_lcm_reply *got = NULL;
    if ((want || k->out) && !(got = replay(k, e, set)))
        return 0;
    if (!want) {
        report_uncompared(k, e);
    } else if (want->deadline_reached) {
        print_request(k->report, e);
        fprintf(k->report, ": not compared, its recorded plan was cut short by a deadline (deadline_reached): "
                           "where a search stops depends on the machine\n");
        k->stats->cut_short++;
    } else {
        sm_lcm_difference diffs[SM_REPLAY_CHECK_LINES];
        long n = sm_lcm_reply_compare(want->reply, got, k->tolerance, diffs, SM_REPLAY_CHECK_LINES);
        report_differences(k, e, diffs, n);
        k->stats->compared++;
        k->stats->equal += n == 0;
        k->stats->differ += n != 0;
    }
    sm_lcm_reply_free(got);
    return 1;
}

static sm_status check_all(const contents *c, checker *k, char *msg, size_t len)
{
    int ok = 1;
    for (long i = 0; ok && i < c->count; i++)
        if (c->items[i].logged) {
            k->stats->requests++;
            ok = check_entry(k, c, &c->items[i]);
        }
    if (!ok)
        return snprintf(msg, len, "out of memory"), SM_INTERNAL;
    return SM_OK;
}

static sm_status check_contents(const contents *c, const char *out_path, checker *k, char *msg, size_t len)
{
    if (out_path && !(k->out = lcm_eventlog_create(out_path, "w")))
        return snprintf(msg, len, "--lcm-log-out: cannot write %s", out_path), SM_INVALID;
    k->planner = sm_planner_create();
    sm_status st = k->planner ? check_all(c, k, msg, len) : SM_INTERNAL;
    if (!k->planner)
        snprintf(msg, len, "out of memory");
    sm_planner_destroy(k->planner);
    if (k->out)
        lcm_eventlog_destroy(k->out);
    return st;
}

sm_status sm_replay_check(const char *in_path, const char *out_path, const char *prefix, double tolerance,
                          FILE *report, sm_replay_check_stats *stats, char *msg, size_t len)
{
    sm_replay_channels ch;
    sm_lcm_channels_init(&ch, prefix);
    memset(stats, 0, sizeof *stats);
    contents c;
    memset(&c, 0, sizeof c);
    c.path = malloc(sizeof *c.path);
    sm_status st = c.path ? read_log(in_path, &ch, &c, msg, len) : SM_INTERNAL;
    if (!c.path)
        snprintf(msg, len, "out of memory");
    stats->decode_errors = c.decode_errors;
    stats->reply_decode_errors = c.reply_decode_errors;
    checker k = {NULL, c.path, NULL, &ch, tolerance, report, stats};
    if (st == SM_OK)
        st = check_contents(&c, out_path, &k, msg, len);
    contents_free(&c);
    return st;
}
