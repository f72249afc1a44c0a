#!/usr/bin/env python3
"""selfmotiond under a supervisor, over real LCM: deadlines (the request's
and the daemon's cap) answer a long plan with the best found by then; the
reply says how long it waited in the queue; a stop answers every request
taken, the queued ones at once and a running one at --drain-seconds, all
STATUS_UNAVAILABLE, and exits 0 in time; start-up says why LCM cannot open
and when the receive buffer asked for is capped.

CTest runs it; the build's programs come from sm_build."""
import json
import os
import signal
import subprocess
import time
import unittest

import require
import selfmotion_lcm as sml
from sm_build import CASES, DAEMON

BASE_PORT = 3000 + os.getpid() % 100 * 5  # five ports of its own (CONTRIBUTING.md: the ranges)
T = sml.joint_trajectory_t


def url(k):
    return "udpm://239.255.76.67:%d?ttl=0&recv_buf_size=4194304" % (BASE_PORT + k)


def slow_case(deadline_ms=0, generations=1000):
    """paper-I-obstacles kept off the planner's map (wide joint limits bind
    nowhere) at 2001 samples and 1000 generations: some seconds of work
    (5 to 16 here, by build); 5000 generations for one that must not end
    by itself within a test."""
    with open(os.path.join(CASES, "paper-I-obstacles.json")) as f:
        case = json.load(f)
    case.update(num_samples=2001, solver="ga", joint_limits={"min": [-100] * 3, "max": [100] * 3},
                deadline_ms=deadline_ms)
    # seed 11: its first candidate is feasible, so a deadline on a loaded
    # machine still finds a plan
    case.setdefault("ga", {}).update(generations=generations, seed=11)
    return case


class Session:
    """A daemon on its own URL and a client of it."""

    def __init__(self, k, *args):
        self.proc = subprocess.Popen([DAEMON, "--lcm-url", url(k), "--log-level", "warn", *args],
                                     stderr=subprocess.PIPE, text=True)
        self.client = sml.Client(url(k))
        end = time.monotonic() + 10
        while self.client.status is None and time.monotonic() < end:
            self.client.lc.handle_timeout(50)
        assert self.client.status is not None, "the daemon did not start"
        self.client.publish(sml.OBSTACLES, sml.obstacles_from_case(slow_case(), 1))
        self.client.pump(0.1)

    def send(self, case, request_id):
        self.client.publish(sml.PATH, sml.request_from_case(case, request_id))

    def wait(self, ids, timeout=30.0):
        end = time.monotonic() + timeout
        while not all(i in self.client.replies for i in ids):
            assert time.monotonic() < end, "no reply to %s" % [i for i in ids if i not in self.client.replies]
            self.client.lc.handle_timeout(20)
        return [self.client.replies[i][0] for i in ids]

    def wait_planning(self, request_id, timeout=10.0):
        end = time.monotonic() + timeout
        while not self.client.progress.get(request_id):
            assert time.monotonic() < end, "request %d is not planning" % request_id
            self.client.lc.handle_timeout(20)

    def stop(self):
        if self.proc.poll() is None:
            self.proc.terminate()
        err = self.proc.communicate(timeout=30)[1]
        return self.proc.returncode, err


class Deadlines(unittest.TestCase):
    def setUp(self):
        require.receive_buffer(self, url(0))  # 2001 samples: some 250 KB a reply

    def test_deadline_and_cap_and_queue_time(self):
        """A request's 300 ms deadline and the daemon's 0.2 s cap each end a
        long plan with a feasible one (every sample clear); the request
        queued behind the first says it waited about that long."""
        s = Session(0, "--max-plan-seconds", "0.2")
        try:
            s.send(slow_case(deadline_ms=300), 1)  # the cap is sooner: 0.2 s
            s.send(slow_case(), 2)  # no deadline of its own: the cap
            s.send(slow_case(deadline_ms=50), 3)
            first, second, third = s.wait([1, 2, 3])
            for m in (first, second, third):
                self.assertEqual(m.status, T.STATUS_OK, m.message)
                self.assertTrue(m.deadline_reached, m.message)
                self.assertIn("deadline reached after %d evaluations" % m.evaluations, m.message)
                self.assertLess(m.evaluations, 20 * 1000)
                self.assertEqual(m.num_samples, 2001)
                self.assertTrue(all(x.flags == 0 for x in m.samples))
            self.assertGreaterEqual(first.solve_seconds, 0.2)
            self.assertGreaterEqual(second.solve_seconds, 0.2)
            self.assertLess(third.solve_seconds, 0.2)
            # 2 waited for 1 (at least its 0.2 s), 3 for 1 and 2
            self.assertGreaterEqual(second.queue_seconds, 0.15)
            self.assertGreaterEqual(third.queue_seconds, second.queue_seconds + 0.15)
            s.client.pump(1.2)
            self.assertEqual(s.client.status.deadlines_reached, 3)
            self.assertEqual(s.client.status.timeouts, 0)
        finally:
            rc, err = s.stop()
        self.assertEqual(rc, 0, err)

    def test_no_feasible_plan_by_the_deadline_is_a_timeout(self):
        with open(os.path.join(CASES, "paper-II-bad1.json")) as f:
            case = dict(json.load(f), num_samples=2001, deadline_ms=20)
        case.setdefault("ga", {})["generations"] = 1000
        s = Session(1)
        try:
            s.send(case, 5)
            (m,) = s.wait([5])
            self.assertEqual(m.status, T.STATUS_TIMEOUT, m.message)
            self.assertTrue(m.deadline_reached and m.violations > 0 and m.num_samples == 2001)
            self.assertTrue(m.message.startswith("deadline: reached after"))
            s.client.pump(1.2)
            self.assertEqual(s.client.status.timeouts, 1)
        finally:
            rc, err = s.stop()
        self.assertEqual(rc, 0, err)


DRAIN = 4.0


class Stop(unittest.TestCase):
    def setUp(self):
        require.receive_buffer(self, url(0))  # 2001 samples: some 250 KB a reply

    def test_a_stop_answers_every_request_taken(self):
        """Two workers: one plan stopped at --drain-seconds, one that ends by
        its own deadline before that, three queued (as the heartbeat shows):
        all five answered, the daemon gone within the drain and a little."""
        s = Session(2, "--workers", "2", "--drain-seconds", str(DRAIN), "--max-plan-seconds", "0")
        self.addCleanup(lambda: s.proc.poll() is None and s.proc.kill())
        s.send(slow_case(generations=5000), 10)  # far more than the drain, and no deadline
        s.send(slow_case(deadline_ms=2500), 11)
        s.wait_planning(10)
        s.wait_planning(11)
        for i in (12, 13, 14):
            s.send(slow_case(), i)
        end = time.monotonic() + 2
        while not (s.client.status.requests_received == 5 and s.client.status.queue_depth == 3):
            self.assertLess(time.monotonic(), end, "the three requests are not queued")
            s.client.lc.handle_timeout(50)
        stopped = time.monotonic()
        s.proc.send_signal(signal.SIGTERM)
        queued = s.wait([12, 13, 14], timeout=5)
        at_once = time.monotonic() - stopped
        (own_deadline,) = s.wait([11], timeout=5)
        (cut,) = s.wait([10], timeout=DRAIN + 5)
        cut_at = time.monotonic() - stopped
        rc = s.proc.wait(timeout=10)
        gone = time.monotonic() - stopped
        s.client.pump(0.2)
        for m in queued:
            self.assertEqual(m.status, T.STATUS_UNAVAILABLE)
            self.assertIn("daemon stopping: not planned", m.message)
            self.assertEqual(m.num_samples, 0)
        self.assertLess(at_once, 1.0)  # before the drain time, not after it
        self.assertEqual(own_deadline.status, T.STATUS_OK, own_deadline.message)
        self.assertTrue(own_deadline.deadline_reached)
        self.assertEqual(cut.status, T.STATUS_UNAVAILABLE)
        self.assertIn("stopped at --drain-seconds", cut.message)
        self.assertGreaterEqual(cut_at, DRAIN - 0.1)
        self.assertEqual(rc, 0)
        self.assertLess(gone, DRAIN + 2.0)  # the daemon's 5 s default in a supervisor's 7 s, with room
        last = s.client.status
        self.assertTrue(last.stopping)
        self.assertEqual(last.unavailable_replies, 4)
        self.assertEqual(last.replies_sent, 5)
        s.stop()


class StartUp(unittest.TestCase):
    def test_no_multicast_route(self):
        """In a network namespace of its own the host has no route at all:
        exit 2, the cause and the ip route line."""
        probe = subprocess.run(["unshare", "-rn", "true"], capture_output=True)
        if probe.returncode != 0:
            require.skip(self, "unshare -rn is not allowed here: %s" % probe.stderr.decode().strip())
        p = subprocess.run(["unshare", "-rn", DAEMON, "--lcm-url", url(3)], capture_output=True, text=True,
                           timeout=30)
        self.assertEqual(p.returncode, 2, p.stderr)
        self.assertIn("no route for the multicast group 239.255.76.67", p.stderr)
        self.assertIn("sudo ip route add 224.0.0.0/4 dev lo", p.stderr)

    def test_capped_receive_buffer(self):
        with open("/proc/sys/net/core/rmem_max") as f:
            rmem_max = int(f.read())
        asked = 2 * rmem_max
        p = subprocess.Popen([DAEMON, "--lcm-url", url(4).replace("4194304", str(asked)), "--log-level", "warn"],
                             stderr=subprocess.PIPE, text=True)
        first = p.stderr.readline()  # the warning: printed after the signal handlers are set
        p.terminate()
        err = first + p.communicate(timeout=30)[1]
        self.assertEqual(p.returncode, 0, err)
        self.assertIn("caps it at %d" % rmem_max, err)
        self.assertIn("sudo sysctl -w net.core.rmem_max=%d" % asked, err)


if __name__ == "__main__":
    unittest.main(verbosity=2)
