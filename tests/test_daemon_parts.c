/* The daemon's parts on their own, with neither the bus nor a fork: the
 * reply cache and its join rule (when a retry is joined to the reply in
 * flight, answered again from the cache, or planned anew, and what the
 * cache keeps), the queue, the outbox, which keeps the order of what it
 * is handed but only the newest progress report of each request, and the
 * fleet: who owns a request when several daemons share a bus, and the
 * network checks behind the daemon's start-up diagnostics. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#include <cmocka.h>

#include <string.h>

#include "cache.h"
#include "fleet.h"
#include "netcheck.h"
#include "outbox.h"
#include "queue.h"
#include "selfmotion_plan_progress_t.h"

#define AGAIN_AFTER 0.5

/* A reply of n bytes, each `fill`. */
static sm_lcm_bytes bytes_of(int n, unsigned char fill)
{
    sm_lcm_bytes b = {malloc((size_t)n), n};
    assert_non_null(b.data);
    memset(b.data, fill, (size_t)n);
    return b;
}

static void assert_bytes(const sm_lcm_bytes *b, int n, unsigned char fill)
{
    assert_int_equal(b->size, n);
    for (int i = 0; i < n; i++)
        assert_int_equal(((const unsigned char *)b->data)[i], fill);
}

/* Planned and answered at time t: what the daemon does for a new request. */
static sm_cache_entry *plan(sm_reply_cache *c, int64_t id, uint64_t digest, unsigned long set, double t,
                            unsigned char fill, int size)
{
    assert_null(sm_cache_find(c, id, digest, set));
    sm_cache_entry *e = sm_cache_claim(c, id, digest, set);
    assert_int_equal(e->state, SM_ENTRY_IN_FLIGHT);
    sm_cache_done(c, e, bytes_of(size, fill), t);
    return e;
}

/* What a retry of (id, digest) under set at time t gets: -1 planned anew
 * (not in the cache), else the sm_retry, with the bytes checked. */
static int retry(sm_reply_cache *c, int64_t id, uint64_t digest, unsigned long set, double t,
                 unsigned char fill, int size)
{
    sm_cache_entry *e = sm_cache_find(c, id, digest, set);
    if (!e)
        return -1;
    sm_lcm_bytes again = {NULL, 0};
    sm_retry r = sm_cache_retry(c, e, t, &again);
    if (r == SM_RETRY_AGAIN) {
        assert_bytes(&again, size, fill);
        sm_lcm_bytes_free(&again);
    } else {
        assert_null(again.data);
    }
    return (int)r;
}

static void test_retries_join_then_get_the_reply_again(void **state)
{
    (void)state;
    sm_reply_cache c;
    assert_true(sm_cache_init(&c, 4, 2, 1 << 20, AGAIN_AFTER));
    sm_cache_entry *e = sm_cache_claim(&c, 7, 70, 0);
    assert_int_equal(retry(&c, 7, 70, 0, 0.0, 0, 0), SM_RETRY_JOINED); /* still planning */
    sm_cache_done(&c, e, bytes_of(100, 0xa7), 1.0);
    assert_int_equal(retry(&c, 7, 70, 0, 1.0 + 0.49, 0, 0), SM_RETRY_JOINED); /* it crossed the reply */
    assert_int_equal(retry(&c, 7, 70, 0, 1.0 + 0.51, 0xa7, 100), SM_RETRY_AGAIN);
    /* the reply went out again at 1.51: the same rule from there */
    assert_int_equal(retry(&c, 7, 70, 0, 1.51 + 0.2, 0, 0), SM_RETRY_JOINED);
    assert_int_equal(retry(&c, 7, 70, 0, 1.51 + 0.6, 0xa7, 100), SM_RETRY_AGAIN);
    sm_cache_destroy(&c);
}

static void test_other_content_or_a_newer_set_is_planned_anew(void **state)
{
    (void)state;
    sm_reply_cache c;
    assert_true(sm_cache_init(&c, 4, 2, 1 << 20, AGAIN_AFTER));
    plan(&c, 7, 70, 0, 1.0, 0xa7, 10);
    assert_int_equal(retry(&c, 7, 71, 0, 5.0, 0, 0), -1); /* the same request_id, other content */
    assert_int_equal(retry(&c, 7, 70, 1, 5.0, 0, 0), -1); /* a new obstacle set */
    assert_int_equal(retry(&c, 8, 70, 0, 5.0, 0, 0), -1);
    assert_int_equal(retry(&c, 7, 70, 0, 5.0, 0xa7, 10), SM_RETRY_AGAIN);
    /* Planned anew, under the new set, the old reply stays for the old set. */
    plan(&c, 7, 70, 1, 6.0, 0xb7, 12);
    assert_int_equal(retry(&c, 7, 70, 1, 7.0, 0xb7, 12), SM_RETRY_AGAIN);
    assert_int_equal(retry(&c, 7, 70, 0, 7.0, 0xa7, 10), SM_RETRY_AGAIN);
    sm_cache_destroy(&c);
}

/* --cache 1 --cache-mb 0: A, then B; A's retry 0.6 s later is planned anew
 * (B, the newest, is kept over the budget), while B's retry comes from the
 * cache. */
static void test_one_reply_and_no_bytes_keep_the_newest(void **state)
{
    (void)state;
    sm_reply_cache c;
    assert_true(sm_cache_init(&c, 1, 2, 0, AGAIN_AFTER));
    plan(&c, 1, 10, 0, 0.0, 0x01, 50);
    plan(&c, 2, 20, 0, 0.1, 0x02, 60);
    assert_int_equal(c.bytes, 60);
    assert_int_equal(retry(&c, 1, 10, 0, 0.7, 0, 0), -1);
    assert_int_equal(retry(&c, 2, 20, 0, 0.7, 0x02, 60), SM_RETRY_AGAIN);
    plan(&c, 1, 10, 0, 0.8, 0x01, 50);
    assert_int_equal(retry(&c, 2, 20, 0, 1.5, 0, 0), -1);
    sm_cache_destroy(&c);
}

/* Within the byte budget the count limit applies, least recently used
 * first: a retry counts as a use. */
static void test_least_recently_used_goes_first(void **state)
{
    (void)state;
    sm_reply_cache c;
    assert_true(sm_cache_init(&c, 2, 1, 1 << 20, AGAIN_AFTER));
    plan(&c, 1, 10, 0, 0.0, 0x01, 5);
    plan(&c, 2, 20, 0, 0.1, 0x02, 5);
    assert_int_equal(retry(&c, 1, 10, 0, 1.0, 0x01, 5), SM_RETRY_AGAIN); /* 1 is now the newer use */
    plan(&c, 3, 30, 0, 1.1, 0x03, 5); /* the in-flight slot: nothing evicted yet */
    plan(&c, 4, 40, 0, 1.2, 0x04, 5); /* evicts 2, the least recently used */
    assert_int_equal(retry(&c, 2, 20, 0, 2.0, 0, 0), -1);
    assert_int_equal(retry(&c, 1, 10, 0, 2.0, 0x01, 5), SM_RETRY_AGAIN);
    assert_int_equal(retry(&c, 4, 40, 0, 2.0, 0x04, 5), SM_RETRY_AGAIN);
    assert_int_equal(c.bytes, 15);
    sm_cache_destroy(&c);
}

/* An entry in flight is never evicted, however many replies come after. */
static void test_a_request_in_flight_keeps_its_entry(void **state)
{
    (void)state;
    sm_reply_cache c;
    assert_true(sm_cache_init(&c, 1, 1, 0, AGAIN_AFTER));
    sm_cache_entry *slow = sm_cache_claim(&c, 9, 90, 0);
    for (int id = 1; id <= 5; id++)
        plan(&c, id, (uint64_t)id, 0, id, (unsigned char)id, 8);
    assert_ptr_equal(sm_cache_find(&c, 9, 90, 0), slow);
    assert_int_equal(slow->state, SM_ENTRY_IN_FLIGHT);
    sm_cache_done(&c, slow, bytes_of(3, 0x99), 10.0);
    assert_int_equal(retry(&c, 9, 90, 0, 11.0, 0x99, 3), SM_RETRY_AGAIN);
    assert_int_equal(retry(&c, 5, 5, 0, 11.0, 0, 0), -1);
    sm_cache_destroy(&c);
}

static void test_queue_is_first_in_first_out_and_bounded(void **state)
{
    (void)state;
    sm_job_queue q;
    sm_job out;
    assert_true(sm_queue_init(&q, 3));
    assert_false(sm_queue_pop(&q, &out));
    for (int round = 0; round < 4; round++) { /* around the ring */
        for (int k = 0; k < 3; k++)
            sm_queue_push(&q)->path.request_id = 10 * round + k;
        assert_true(sm_queue_full(&q));
        assert_null(sm_queue_push(&q));
        assert_true(sm_queue_pop(&q, &out));
        assert_int_equal(out.path.request_id, 10 * round);
        sm_queue_push(&q)->path.request_id = 10 * round + 3;
        for (int k = 1; k <= 3; k++) {
            assert_true(sm_queue_pop(&q, &out));
            assert_int_equal(out.path.request_id, 10 * round + k);
        }
        assert_false(sm_queue_pop(&q, &out));
    }
    sm_queue_destroy(&q);
}

static sm_lcm_bytes progress_bytes(int64_t request_id, int generation, int done)
{
    sm_progress p = {.generation = generation, .generations = 100, .best_objective = 3.0 + generation,
                     .best_violations = 0, .evaluations = 40L * generation};
    sm_lcm_bytes b;
    assert_true(sm_lcm_encode_progress(request_id, 1000 + generation, &p, done, &b));
    return b;
}

static sm_lcm_bytes reply_bytes(int64_t request_id)
{
    sm_lcm_bytes b;
    sm_lcm_encode_bare_reply(request_id, 0, 1, SM_LCM_OK, "ok", &b); /* returns the status */
    assert_non_null(b.data);
    return b;
}

/* The item is a progress report for request_id at generation, decoded from
 * its bytes. */
static void assert_progress(const sm_out_item *it, int64_t request_id, int generation, int done)
{
    assert_non_null(it);
    assert_string_equal(it->channel, SM_LCM_CHANNEL_PROGRESS);
    selfmotion_plan_progress_t m;
    assert_true(selfmotion_plan_progress_t_decode(it->bytes.data, 0, it->bytes.size, &m) == it->bytes.size);
    assert_int_equal(m.request_id, request_id);
    assert_int_equal(m.generation, generation);
    assert_int_equal(m.evaluations, 40L * generation);
    assert_int_equal(m.done, done);
    assert_int_equal(it->kind, done ? SM_OUT_PROGRESS_DONE : SM_OUT_PROGRESS);
    selfmotion_plan_progress_t_decode_cleanup(&m);
}

static void assert_reply(const sm_out_item *it, int64_t request_id)
{
    assert_non_null(it);
    assert_string_equal(it->channel, SM_LCM_CHANNEL_TRAJECTORY);
    assert_int_equal(it->kind, SM_OUT_REPLY);
    sm_lcm_reply_info info;
    assert_true(sm_lcm_reply_peek(it->bytes.data, it->bytes.size, &info));
    assert_int_equal(info.request_id, request_id);
    assert_int_equal(info.status, SM_LCM_OK);
}

/* Two requests report 100 and 50 times while the LCM thread is away: it then
 * finds one report for each, the newest, where the first one was, and
 * replies and closing reports in the order they were handed over. */
static void test_outbox_keeps_the_newest_progress(void **state)
{
    (void)state;
    const char *progress = SM_LCM_CHANNEL_PROGRESS, *trajectory = SM_LCM_CHANNEL_TRAJECTORY;
    sm_outbox o = {NULL, NULL};
    for (int g = 1; g <= 100; g++) {
        assert_true(sm_outbox_push_progress(&o, progress, progress_bytes(7, g, 0), 7, 0));
        if (g <= 50)
            assert_true(sm_outbox_push_progress(&o, progress, progress_bytes(8, g, 0), 8, 0));
    }
    assert_true(sm_outbox_push_progress(&o, progress, progress_bytes(7, 100, 1), 7, 1));
    assert_true(sm_outbox_push_reply(&o, trajectory, reply_bytes(7), 7));
    /* The same id again, a new request: its closing report stays. */
    assert_true(sm_outbox_push_progress(&o, progress, progress_bytes(7, 1, 0), 7, 0));
    assert_true(sm_outbox_push_reply(&o, trajectory, reply_bytes(8), 8));

    sm_out_item *all = sm_outbox_take(&o);
    assert_true(sm_outbox_empty(&o) && o.tail == NULL);
    sm_out_item *it = all;
    assert_progress(it, 7, 100, 1);
    assert_progress(it = it->next, 8, 50, 0);
    assert_reply(it = it->next, 7);
    assert_progress(it = it->next, 7, 1, 0);
    assert_reply(it = it->next, 8);
    assert_null(it->next);
    while (all) {
        sm_out_item *next = all->next;
        sm_out_item_free(all);
        all = next;
    }
    /* Taken, it starts again empty. */
    assert_true(sm_outbox_push_progress(&o, progress, progress_bytes(7, 2, 0), 7, 0));
    assert_true(o.head == o.tail && o.head);
    sm_out_item_free(sm_outbox_take(&o));
}

/* One request_id on both families' progress channels: neither report
 * takes the other's place. */
static void test_outbox_keeps_each_channels_progress(void **state)
{
    (void)state;
    sm_outbox o = {NULL, NULL};
    assert_true(sm_outbox_push_progress(&o, SM_LCM_CHANNEL_PROGRESS, progress_bytes(7, 1, 0), 7, 0));
    assert_true(sm_outbox_push_progress(&o, SM_LCM_CHANNEL_ARM_PROGRESS, progress_bytes(7, 2, 0), 7, 0));
    assert_true(sm_outbox_push_progress(&o, SM_LCM_CHANNEL_ARM_PROGRESS, progress_bytes(7, 3, 0), 7, 0));
    sm_out_item *all = sm_outbox_take(&o);
    assert_string_equal(all->channel, SM_LCM_CHANNEL_PROGRESS);
    assert_string_equal(all->next->channel, SM_LCM_CHANNEL_ARM_PROGRESS);
    assert_null(all->next->next);
    sm_out_item_free(all->next);
    sm_out_item_free(all);
}

/* ---- the fleet ---- */

#define IDS 30000

/* Three daemons' own views of one another, all heard at t = 0. */
static void three_fleets(sm_fleet f[3], const int weight[3])
{
    static const char *names[3] = {"arm-a:101", "arm-b:202", "planner-host:303"};
    for (int i = 0; i < 3; i++) {
        sm_fleet_init(&f[i], names[i], weight[i]);
        for (int j = 0; j < 3; j++) /* new (2), but for one's own */
            assert_int_equal(sm_fleet_heard(&f[i], names[j], weight[j], 0, 0.0), i == j ? 1 : 2);
        assert_int_equal(sm_fleet_size(&f[i], 1.0), 3);
    }
}

/* Every id has exactly one owner, the same in every view, and each owns
 * its weight's share (binomial: 30000 draws, five sigma is under 0.015). */
static void assert_shares(const int weight[3])
{
    sm_fleet f[3];
    three_fleets(f, weight);
    int won[3] = {0, 0, 0}, total = weight[0] + weight[1] + weight[2];
    for (int64_t id = 1; id <= IDS; id++) {
        int owners = 0;
        for (int i = 0; i < 3; i++)
            if (sm_fleet_owns(&f[i], id * 7919, 1.0)) {
                owners++;
                won[i]++;
            }
        assert_int_equal(owners, 1);
    }
    for (int i = 0; i < 3; i++) {
        double share = (double)won[i] / IDS, want = (double)weight[i] / total;
        assert_true(share > want - 0.015 && share < want + 0.015);
    }
}

static void test_fleet_shares_by_weight_with_one_owner_each(void **state)
{
    (void)state;
    sm_fleet alone;
    sm_fleet_init(&alone, "solo:1", 2);
    for (int64_t id = -5; id < 1000; id++)
        assert_true(sm_fleet_owns(&alone, id, 0.0));
    assert_int_equal(sm_fleet_size(&alone, 0.0), 1);
    assert_shares((const int[3]){1, 1, 1});
    assert_shares((const int[3]){1, 2, 3});
}

/* A member silent for more than 2.5 s, or stopping, loses its share; the
 * others' requests keep their owner. */
static void test_fleet_moves_only_the_lost_members_share(void **state)
{
    (void)state;
    for (int stopping = 0; stopping <= 1; stopping++) {
        sm_fleet f[3];
        three_fleets(f, (const int[3]){1, 1, 1});
        const char *before[IDS];
        for (int64_t id = 1; id <= IDS; id++)
            before[id - 1] = sm_fleet_owner(&f[0], id, 1.0)->name;
        double now = stopping ? 1.0 : 2.6;
        /* c goes: a and b hear a (b) again, and a "stopping" from c. */
        assert_int_equal(sm_fleet_heard(&f[0], "arm-b:202", 1, 0, now), stopping ? 1 : 2);
        if (stopping)
            assert_true(sm_fleet_heard(&f[0], "planner-host:303", 1, 1, now));
        assert_int_equal(sm_fleet_size(&f[0], now), 2);
        int moved = 0;
        for (int64_t id = 1; id <= IDS; id++) {
            const char *after = sm_fleet_owner(&f[0], id, now)->name;
            if (strcmp(before[id - 1], "planner-host:303") == 0) {
                assert_string_not_equal(after, "planner-host:303");
                moved++;
            } else {
                assert_string_equal(after, before[id - 1]);
            }
        }
        assert_true(moved > IDS / 3 - 500 && moved < IDS / 3 + 500);
    }
}

static void test_fleet_table_reuses_silent_places(void **state)
{
    (void)state;
    sm_fleet f;
    char name[32];
    sm_fleet_init(&f, "self", 1);
    for (int i = 0; i < SM_FLEET_MAX; i++) {
        snprintf(name, sizeof name, "m%d", i);
        assert_true(sm_fleet_heard(&f, name, 1, 0, 0.0));
    }
    assert_false(sm_fleet_heard(&f, "one-too-many", 1, 0, 1.0));
    assert_int_equal(sm_fleet_size(&f, 1.0), SM_FLEET_MAX + 1);
    assert_true(sm_fleet_heard(&f, "one-too-many", 1, 0, 3.0)); /* the others are silent by then */
    assert_int_equal(sm_fleet_size(&f, 3.0), 2);
    assert_true(sm_fleet_heard(&f, "self", 5, 0, 3.0)); /* its own heartbeat, ignored */
    assert_int_equal(sm_fleet_size(&f, 3.0), 2);
    /* Stopping, then back under the same name (a restart): new again. */
    assert_int_equal(sm_fleet_heard(&f, "one-too-many", 1, 1, 3.5), 1);
    assert_int_equal(sm_fleet_size(&f, 3.5), 1);
    assert_int_equal(sm_fleet_heard(&f, "one-too-many", 1, 0, 4.0), 2);
    assert_int_equal(sm_fleet_size(&f, 4.0), 2);
}

/* ---- the network checks ---- */

/* /proc/net/route as this machine has it (a default route via eth0), as a
 * host with only a LAN route has it, and with a multicast route on lo. */
static const char header[] = "Iface\tDestination\tGateway \tFlags\tRefCnt\tUse\tMetric\tMask\t\tMTU\tWindow\tIRTT\n";
static const char default_route[] = "eth0\t00000000\t010200C0\t0003\t0\t0\t0\t00000000\t0\t0\t0\n";
static const char lan_route[] = "eth0\t000200C0\t00000000\t0001\t0\t0\t0\t00FFFFFF\t0\t0\t0\n";
static const char lo_multicast[] = "lo\t000000E0\t00000000\t0001\t0\t0\t0\t000000F0\t0\t0\t0\n";
static const char lo_multicast_down[] = "lo\t000000E0\t00000000\t0000\t0\t0\t0\t000000F0\t0\t0\t0\n";

static int covers(const char *a, const char *b, const unsigned char g[4])
{
    char table[1024];
    snprintf(table, sizeof table, "%s%s%s", header, a, b);
    return sm_net_route_covers(table, g);
}

static void test_routes_that_carry_multicast(void **state)
{
    (void)state;
    unsigned char g[4], lan[4] = {192, 0, 2, 17};
    assert_true(sm_net_udpm_group("udpm://239.255.76.67:7667?ttl=0", g));
    assert_true(g[0] == 239 && g[1] == 255 && g[2] == 76 && g[3] == 67);
    assert_false(sm_net_udpm_group("udpm://300.1.1.1:7667", g));
    assert_false(sm_net_udpm_group("tcpq://239.255.76.67:7700", g));
    assert_true(sm_net_udpm_group("udpm://239.255.76.67:7667", g));

    assert_true(covers(default_route, lan_route, g));
    assert_true(covers(lan_route, lo_multicast, g));
    assert_false(covers(lan_route, "", g)); /* the LAN's only: no way to the group */
    assert_false(covers("", "", g));        /* a network namespace's empty table */
    assert_false(covers(lan_route, lo_multicast_down, g));
    assert_true(covers(lan_route, "", lan));
    assert_false(covers(lo_multicast, "", lan));
}

static void test_open_failures_are_explained(void **state)
{
    (void)state;
    char table[512], msg[1024];
    snprintf(table, sizeof table, "%s%s", header, lan_route);
    sm_net_explain_open_failure("udpm://239.255.76.67:7667?ttl=0", table, msg, sizeof msg);
    assert_non_null(strstr(msg, "no route for the multicast group 239.255.76.67"));
    assert_non_null(strstr(msg, "sudo ip route add 224.0.0.0/4 dev lo"));
    assert_non_null(strstr(msg, "lo0"));
    snprintf(table, sizeof table, "%s%s", header, default_route);
    sm_net_explain_open_failure("udpm://239.255.76.67:7667?ttl=0", table, msg, sizeof msg);
    assert_null(strstr(msg, "no route"));
    assert_non_null(strstr(msg, "tcpq://"));
    sm_net_explain_open_failure("udpm://300.1.1.1:7667", table, msg, sizeof msg);
    assert_non_null(strstr(msg, "dotted IPv4 group"));
    sm_net_explain_open_failure("udpm://239.255.76.67:7667", NULL, msg, sizeof msg); /* not Linux */
    assert_null(strstr(msg, "no route"));
    sm_net_explain_open_failure("tcpq://nowhere:1", table, msg, sizeof msg);
    assert_non_null(strstr(msg, "check the provider"));
}

static void test_capped_receive_buffers_are_named(void **state)
{
    (void)state;
    char msg[1024];
    const char *url = "udpm://239.255.76.67:7667?ttl=0&recv_buf_size=8388608";
    assert_int_equal(sm_net_recv_buf_size(url), 8388608);
    assert_int_equal(sm_net_recv_buf_size("udpm://239.255.76.67:7667?ttl=0"), 0);
    assert_true(sm_net_recv_buf_warning(url, 4194304, msg, sizeof msg));
    assert_non_null(strstr(msg, "sudo sysctl -w net.core.rmem_max=8388608"));
    assert_non_null(strstr(msg, "caps it at 4194304"));
    assert_false(sm_net_recv_buf_warning(url, 8388608, msg, sizeof msg));
    assert_false(sm_net_recv_buf_warning("udpm://239.255.76.67:7667?ttl=0", 4096, msg, sizeof msg));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_retries_join_then_get_the_reply_again),
        cmocka_unit_test(test_other_content_or_a_newer_set_is_planned_anew),
        cmocka_unit_test(test_one_reply_and_no_bytes_keep_the_newest),
        cmocka_unit_test(test_least_recently_used_goes_first),
        cmocka_unit_test(test_a_request_in_flight_keeps_its_entry),
        cmocka_unit_test(test_queue_is_first_in_first_out_and_bounded),
        cmocka_unit_test(test_outbox_keeps_the_newest_progress),
        cmocka_unit_test(test_outbox_keeps_each_channels_progress),
        cmocka_unit_test(test_fleet_shares_by_weight_with_one_owner_each),
        cmocka_unit_test(test_fleet_moves_only_the_lost_members_share),
        cmocka_unit_test(test_fleet_table_reuses_silent_places),
        cmocka_unit_test(test_routes_that_carry_multicast),
        cmocka_unit_test(test_open_failures_are_explained),
        cmocka_unit_test(test_capped_receive_buffers_are_named),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
