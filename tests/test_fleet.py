#!/usr/bin/env python3
"""Several selfmotiond on one bus, over real LCM, with no coordinator:
three daemons share 600 requests, each answered once and each daemon
answering at least a fifth; with one SIGKILLed a third of the way through,
the client's resends of what is unanswered reach the others, and every
reply is the plan a single daemon gives.

CTest runs it; the build's programs come from sm_build."""
import os
import signal
import subprocess
import time
import unittest

import selfmotion_lcm as sml
from selfmotion import daemon_status_t
from sm_build import DAEMON

BASE_PORT = 3500 + os.getpid() % 100 * 3  # three ports of its own (CONTRIBUTING.md: the ranges)
REQUESTS = 600
NAMES = ("fleet-a", "fleet-b", "fleet-c")
# paper-I's path, few samples and a short GA whose seed is the request's own,
# so that every request has a plan of its own.
CASE = {"control_points": [[40, -10], [70, 50], [20, 50], [20, -10], [38, 54], [60, -10]],
        "q_initial": [-1.6551, 2.3765, -0.717367], "q_final": [-1.06, 1.6252, -0.56002],
        "num_samples": 21, "solver": "ga", "ga": {"population": 10, "generations": 20}}


def url(k):
    return "udpm://239.255.76.67:%d?ttl=0&recv_buf_size=4194304" % (BASE_PORT + k)


def request(i):
    case = dict(CASE, ga=dict(CASE["ga"], seed=1000 + i))
    return sml.request_from_case(case, i + 1)


class Bus:
    """Daemons on one URL and a client that hears every heartbeat."""

    def __init__(self, k, names):
        self.procs = {n: subprocess.Popen([DAEMON, "--lcm-url", url(k), "--instance", n, "--queue", "1000",
                                           "--log-level", "warn"]) for n in names}
        self.client = sml.Client(url(k))
        self.heartbeats = {}
        self.client.lc.subscribe(sml.STATUS, self.on_status)
        end = time.monotonic() + 15
        while not self.fleet_formed(len(names)):
            assert time.monotonic() < end, "the fleet did not form: %s" % {
                n: m.fleet_size for n, m in self.heartbeats.items()}
            self.client.lc.handle_timeout(50)

    def on_status(self, channel, data):
        m = daemon_status_t.decode(data)
        self.heartbeats[m.instance] = m

    def fleet_formed(self, n):
        return len(self.heartbeats) == n and all(m.fleet_size == n for m in self.heartbeats.values())

    def send(self, ids):
        for i in ids:
            self.client.lc.publish(sml.PATH, request(i).encode())
            if i % 50 == 0:
                self.client.lc.handle_timeout(1)

    def answered(self):
        return sum(1 for i in range(REQUESTS) if i + 1 in self.client.replies)

    def close(self):
        for p in self.procs.values():
            if p.poll() is None:
                p.terminate()
        return {n: p.wait(timeout=30) for n, p in self.procs.items()}


def comparable(m):
    """A reply without what differs from run to run (times) and daemon to
    daemon (queue time): the plan."""
    m.utime, m.solve_seconds, m.queue_seconds = 0, 0.0, 0.0
    return m.encode()


class Fleet(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        """The single daemon's replies, the reference."""
        bus = Bus(0, ["alone"])
        try:
            bus.send(range(REQUESTS))
            end = time.monotonic() + 120
            while bus.answered() < REQUESTS and time.monotonic() < end:
                bus.client.lc.handle_timeout(50)
            cls.reference = {rid: comparable(msgs[0]) for rid, msgs in bus.client.replies.items()}
        finally:
            assert set(bus.close().values()) == {0}
        assert len(cls.reference) == REQUESTS, "the single daemon answered %d" % len(cls.reference)
        assert len(set(cls.reference.values())) == REQUESTS, "not a plan of its own for each request"

    def test_three_daemons_share_the_work(self):
        bus = Bus(1, NAMES)
        try:
            bus.send(range(REQUESTS))
            end = time.monotonic() + 120
            while bus.answered() < REQUESTS and time.monotonic() < end:
                bus.client.lc.handle_timeout(50)
            bus.client.pump(2.2)  # every daemon's heartbeat after its last reply
        finally:
            codes = bus.close()
        replies = bus.client.replies
        self.assertEqual(sorted(replies), list(range(1, REQUESTS + 1)))
        self.assertEqual([i for i, msgs in replies.items() if len(msgs) != 1], [])
        for i, msgs in replies.items():
            self.assertEqual(comparable(msgs[0]), self.reference[i], i)
        sent = {n: bus.heartbeats[n].replies_sent for n in NAMES}
        self.assertEqual(sum(sent.values()), REQUESTS, sent)
        for n in NAMES:
            self.assertGreaterEqual(sent[n], REQUESTS // 5, sent)
            m = bus.heartbeats[n]
            self.assertEqual(m.requests_received, REQUESTS)  # each hears every request
            self.assertEqual(m.requests_for_others, REQUESTS - sent[n])
        self.assertEqual(set(codes.values()), {0})

    def test_a_daemon_killed_midway_loses_nothing(self):
        """SIGKILL one when a third are answered, as the rest arrive; the
        client resends every unanswered request once a second, as
        selfmotion-client does."""
        bus = Bus(2, NAMES)
        sent_at, resent, killed_at = {}, set(), None

        def serve_until(answered, seconds):
            end = time.monotonic() + seconds
            while bus.answered() < answered and time.monotonic() < end:
                bus.client.lc.handle_timeout(20)
                now = time.monotonic()
                again = [i for i in sent_at if i + 1 not in bus.client.replies and now - sent_at[i] >= 1.0]
                bus.send(again)
                sent_at.update(dict.fromkeys(again, now))
                if killed_at is not None:
                    resent.update(again)

        try:
            # The kill comes between the first third, all answered, and the
            # rest, sent just before it: however fast the machine plans,
            # fleet-b's share of the rest is lost with it, in its queue or
            # never read, and only resends to the survivors can answer it.
            first, rest = range(REQUESTS // 3), range(REQUESTS // 3, REQUESTS)
            bus.send(first)
            sent_at.update(dict.fromkeys(first, time.monotonic()))
            serve_until(len(first), 60)
            self.assertEqual(bus.answered(), len(first))
            bus.send(rest)
            sent_at.update(dict.fromkeys(rest, time.monotonic()))
            bus.procs["fleet-b"].send_signal(signal.SIGKILL)
            killed_at = time.monotonic()
            serve_until(REQUESTS, 120)
            done_at = time.monotonic()
            end = time.monotonic() + 10  # the survivors drop fleet-b 2.5 s after its last heartbeat
            while not all(n in bus.heartbeats and bus.heartbeats[n].fleet_size == 2 for n in ("fleet-a", "fleet-c")):
                self.assertLess(time.monotonic(), end, "fleet-b is still counted")
                bus.client.lc.handle_timeout(50)
            bus.client.pump(1.2)  # a heartbeat after the last reply
        finally:
            codes = bus.close()
        self.assertIsNotNone(killed_at)
        replies = bus.client.replies
        self.assertEqual(sorted(replies), list(range(1, REQUESTS + 1)), "unanswered after the resends")
        for i, msgs in replies.items():
            for m in msgs:  # during the change two may both plan it: the same plan
                self.assertEqual(comparable(m), self.reference[i], i)
        # fleet-b's share of the rest moved: it was resent, and only the
        # survivors could answer it (the resend loop ran, for real)
        self.assertGreaterEqual(len(resent), 5)
        print("fleet: the last of %d requests answered %.1f s after the kill, %d resent after it, %d answered "
              "twice" % (REQUESTS, done_at - killed_at, len(resent), sum(1 for msgs in replies.values() if len(msgs) > 1)))
        self.assertEqual(codes["fleet-b"], -signal.SIGKILL)
        self.assertEqual((codes["fleet-a"], codes["fleet-c"]), (0, 0))


if __name__ == "__main__":
    unittest.main(verbosity=2)
