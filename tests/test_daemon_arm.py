#!/usr/bin/env python3
"""selfmotiond's paths other than the plain plan, for the seven-joint arms'
requests (arm_path_request_t from cases/iiwa14), over real LCM: a full
queue answers the overflow STATUS_BUSY; a retry while its original is
queued or planning is joined to its one reply, a later one answered from
the reply cache with the same bytes (and planned again after a new
obstacle set); another version's packet is refused STATUS_INVALID naming
its fingerprint; a stop answers the queued requests and the plan cut at
--drain-seconds STATUS_UNAVAILABLE and exits 0; the request's deadline
and --max-plan-seconds cut a plan short (deadline_reached, the plan the
one its a6 gives) or end it STATUS_TIMEOUT; two daemons on one URL share
the requests, and the session recorded with lcm-logger passes
--lcm-log-check.  Every request is answered exactly once, on
SELFMOTION_ARM_TRAJECTORY, and the heartbeat's counters say which path
it took.

CTest runs it; the build's programs come from sm_build."""
import json
import math
import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import time
import unittest

import lcm_logger
import selfmotion_lcm as sml
from plans import plan_json, same
from selfmotion import arm_path_request_t, arm_trajectory_t, daemon_status_t
from sm_build import DAEMON, PLAN, SRS_CASES, VERSION

BASE_PORT = 6000 + os.getpid() % 100 * 10  # ten ports of its own (CONTRIBUTING.md: the ranges)
FIRST_ID = (os.getpid() << 20) + 6000
SET_UTIME = 1766000000000000 + os.getpid()
T = arm_trajectory_t
SUMMARY = re.compile(r"^log check: (\d+) compared, (\d+) equal, (\d+) differ, (\d+) with no recorded reply, "
                     r"(\d+) recorded only BUSY or UNAVAILABLE, (\d+) cut short by a deadline$", re.M)


def url(k):
    return "udpm://239.255.76.67:%d?ttl=0&recv_buf_size=4194304" % (BASE_PORT + k)


def srs_case(name):
    with open(os.path.join(SRS_CASES, name + ".json")) as f:
        return json.load(f)


# Every request is planned against this set (the family's current one).
OBSTACLES = srs_case("srs-elbow-obstacle")["obstacles"]


def slow_case(name="srs-elbow-obstacle", deadline_ms=0, generations=1000, seed=5):
    """A seven-joint case kept off the planner's map (rate limits that bind
    nowhere) at 401 samples: about 0.8 ms an evaluation, some ten seconds
    for 1000 generations, a minute or more for 5000 (50000 is refused as
    too much work).  With seeds 4 and 5 the first candidate of
    srs-elbow-obstacle is feasible, so a deadline on a loaded machine still
    finds a plan; srs-joint-limit has none at any a6."""
    case = dict(srs_case(name), name="%s-slow" % name, obstacles=OBSTACLES, num_samples=401, solver="ga",
                velocity_limits=[100.0] * 7, ga={"population": 20, "generations": generations, "seed": seed})
    if deadline_ms:
        case["deadline_ms"] = deadline_ms
    return case


def fast_case(seed=3, **extra):
    """srs-elbow-obstacle at 21 samples with a short GA: a plan of its own
    for each seed, in milliseconds."""
    return dict(srs_case("srs-elbow-obstacle"), name="srs-elbow-obstacle-fast-%d" % seed, num_samples=21,
                solver="ga", ga={"population": 10, "generations": 10, "seed": seed}, **extra)


class Bus:
    """Daemons (by --instance) on one URL, and a client that keeps every
    heartbeat of each, with when it came."""

    def __init__(self, k, names, *args):
        self.url = url(k)
        self.procs = {}
        for n in names:
            self.procs[n] = subprocess.Popen([DAEMON, "--lcm-url", self.url, "--instance", n, "--log-level", "warn",
                                              *args], stderr=subprocess.PIPE, text=True)
        try:
            self.client = sml.Client(self.url)
            self.heartbeats = {}  # instance -> [(monotonic time, daemon_status_t)]
            self.client.lc.subscribe(sml.STATUS, self.on_status)
            end = time.monotonic() + 15
            while not (len(self.heartbeats) == len(names) and
                       all(self.last(n).fleet_size == len(names) for n in names)):
                assert time.monotonic() < end, "the daemons did not start or the fleet did not form: %s" % {
                    n: self.last(n).fleet_size for n in self.heartbeats}
                for n, p in self.procs.items():
                    assert p.poll() is None, "selfmotiond %s exited %d" % (n, p.returncode)
                self.client.lc.handle_timeout(50)
        except BaseException:
            self.close()
            raise
        self.set_utime = SET_UTIME + k
        self.client.publish(sml.ARM_OBSTACLES, sml.arm_obstacles_from_case({"obstacles": OBSTACLES}, self.set_utime))
        self.client.pump(0.1)

    def on_status(self, channel, data):
        m = daemon_status_t.decode(data)
        self.heartbeats.setdefault(m.instance, []).append((time.monotonic(), m))

    def last(self, name):
        return self.heartbeats[name][-1][1]

    def send(self, case, request_id):
        """A fresh encoding each time (a retry has a utime of its own)."""
        msg = sml.arm_request_from_case(case, request_id)
        self.client.publish(sml.ARM_PATH, msg)
        return msg

    def replies(self, request_id):
        return self.client.replies.get(request_id, [])

    def wait(self, ids, timeout=60.0, count=1):
        end = time.monotonic() + timeout
        while not all(len(self.replies(i)) >= count for i in ids):
            assert time.monotonic() < end, "no reply to %s within %g s" % (
                [i for i in ids if len(self.replies(i)) < count], timeout)
            self.client.lc.handle_timeout(20)
        return [self.replies(i)[count - 1] for i in ids]

    def wait_planning(self, request_id, timeout=20.0):
        """Its progress came: a worker has taken it."""
        end = time.monotonic() + timeout
        while not self.client.progress.get(request_id):
            assert not self.replies(request_id), "request %d answered, not planning: %s" % (
                request_id, self.replies(request_id)[0].message)
            assert time.monotonic() < end, "request %d is not planning" % request_id
            self.client.lc.handle_timeout(20)

    def wait_status(self, name, cond, what, timeout=20.0):
        """The first heartbeat of the instance for which cond holds."""
        end = time.monotonic() + timeout
        while True:
            for _, m in self.heartbeats.get(name, []):
                if cond(m):
                    return m
            if time.monotonic() >= end:
                last = self.heartbeats[name][-1][1] if name in self.heartbeats else None
                raise AssertionError("%s: no heartbeat with %s; the last: %s" % (
                    name, what, last and {f: getattr(last, f) for f in last.__slots__}))
            self.client.lc.handle_timeout(50)

    def wait_idle(self, name, received, other_version=0, timeout=60.0):
        """A heartbeat that counts every request sent and has none queued or
        planning: every reply went out before it (docs/daemon.md).  A little
        more time lets a late copy of any reply in."""
        m = self.wait_status(name, lambda m: (m.requests_received == received and m.queue_depth == 0 and
                                              m.in_flight == 0 and m.other_version_requests == other_version),
                             "%d requests received, none queued or planning" % received, timeout)
        self.client.pump(0.3)
        return m

    def done_reports(self, request_id):
        """How many plans of the request ended (each plan's progress ends once with done)."""
        return sum(1 for p in self.client.progress.get(request_id, []) if p.done)

    def close(self):
        for p in self.procs.values():
            if p.poll() is None:
                p.terminate()
        out = {}
        for n, p in self.procs.items():
            err = p.communicate(timeout=60)[1]
            out[n] = (p.returncode, err)
        return out


class ArmDaemon(unittest.TestCase):
    next_id = FIRST_ID

    def ids(self, n):
        first = type(self).next_id
        type(self).next_id += n
        return list(range(first, first + n))

    def start(self, k, name, *args):
        bus = Bus(k, [name], *args)
        self.addCleanup(self.stop, bus)
        return bus

    def stop(self, bus):
        for n, (rc, err) in bus.close().items():
            self.assertEqual(rc, 0, "selfmotiond %s: %s" % (n, err))

    def assert_once_each(self, bus, ids):
        """Every request answered, exactly once, as an arm reply with its id."""
        self.assertEqual({i: len(bus.replies(i)) for i in ids}, dict.fromkeys(ids, 1))
        for i in ids:
            m = bus.replies(i)[0]
            self.assertIsInstance(m, arm_trajectory_t)
            self.assertEqual(m.request_id, i)

    def assert_plan_of_its_a6(self, reply, case):
        """A plan cut short is still a plan evaluated in full: selfmotion-plan
        with solver fixed at the reply's a6 (no deadline) gives the very
        samples, flags and shape of motion, to the bit."""
        fixed = dict(case, solver="fixed", a6=reply.a6)
        fixed.pop("deadline_ms", None)
        want = plan_json(fixed)
        got = sml.result_from_reply(reply, case["name"])
        for key in ("flags", "checks", "violations", "a6", "objective", "psi_initial", "psi_final", "q_initial",
                    "q_final", "goal", "duration", "pre_samples", "samples", "post_samples"):
            self.assertTrue(same(got[key], want[key]), (case["name"], key))
        self.assertEqual(want["status"], "ok" if reply.status == T.STATUS_OK else "infeasible")

    # ---- 1. a full queue ----

    def test_full_queue_answers_busy(self):
        """One worker planning, a queue of two: of five more requests the
        first two wait and are planned, the other three get STATUS_BUSY at
        once; every one answered once."""
        bus = self.start(0, "arm-busy", "--workers", "1", "--queue", "2", "--max-plan-seconds", "2")
        ids = self.ids(6)
        bus.send(slow_case(), ids[0])
        bus.wait_planning(ids[0])
        for i in ids[1:]:
            bus.send(slow_case(), i)
        replies = dict(zip(ids, bus.wait(ids)))
        status = bus.wait_idle("arm-busy", 6)
        self.assert_once_each(bus, ids)
        busy = [i for i in ids if replies[i].status == T.STATUS_BUSY]
        self.assertEqual(busy, ids[3:], {i: (m.status, m.message) for i, m in replies.items()})
        for i in busy:
            m = replies[i]
            self.assertEqual(m.message, "busy: 2 requests already queued; retry later")
            self.assertEqual((m.num_samples, m.obstacles_utime), (0, bus.set_utime))
        for i in ids[:3]:
            m = replies[i]
            self.assertEqual((m.status, m.num_samples, m.num_joints), (T.STATUS_OK, 401, 7), m.message)
            self.assertEqual(m.obstacles_utime, bus.set_utime)
            self.assertEqual(bus.done_reports(i), 1)
        for i in busy:
            self.assertEqual(bus.done_reports(i), 0)  # never planned
        self.assertEqual((status.queue_capacity, status.busy_replies, status.replies_sent), (2, 3, 6))
        self.assertEqual(status.duplicate_requests, 0)

    # ---- 2. a retry joined to its original ----

    def test_retries_while_queued_or_planning_are_joined(self):
        """A retry (the same request_id and content, a utime of its own)
        while its original plans, and another while its original waits in
        the queue: one plan and one reply each."""
        bus = self.start(1, "arm-join", "--workers", "1", "--max-plan-seconds", "2")
        a, b = self.ids(2)
        bus.send(slow_case(), a)
        bus.wait_planning(a)
        bus.send(slow_case(), a)  # while it plans
        bus.send(slow_case(seed=4), b)  # queued behind a
        bus.send(slow_case(seed=4), b)  # while it is queued
        bus.wait([a, b])
        status = bus.wait_idle("arm-join", 4)
        self.assert_once_each(bus, [a, b])
        for i in (a, b):
            m = bus.replies(i)[0]
            self.assertEqual((m.status, m.num_samples), (T.STATUS_OK, 401), m.message)
            self.assertEqual(bus.done_reports(i), 1)  # planned once
        self.assertEqual((status.joined_retries, status.duplicate_requests), (2, 2))
        self.assertEqual((status.requests_received, status.replies_sent, status.busy_replies), (4, 2, 0))

    # ---- 3. the reply cache ----

    def test_later_retry_is_answered_from_the_cache(self):
        """A retry well after the reply went out gets the same reply again,
        byte for byte, without a plan; after a new obstacle set (the same
        obstacles published again) it is planned again, against that set,
        to the same plan.  The reply is selfmotion-plan's JSON."""
        bus = self.start(2, "arm-cache")
        (r,) = self.ids(1)
        case = fast_case()
        bus.send(case, r)
        (first,) = bus.wait([r])
        bus.wait_idle("arm-cache", 1)
        bus.client.pump(0.8)  # past the 0.5 s in which a retry crossed the reply
        bus.send(case, r)
        (again,) = bus.wait([r], count=2)
        status = bus.wait_idle("arm-cache", 2)
        self.assertEqual(len(bus.replies(r)), 2)
        self.assertIsInstance(again, arm_trajectory_t)
        self.assertEqual(again.encode(), first.encode())
        self.assertEqual(bus.done_reports(r), 1)
        self.assertEqual((status.duplicate_requests, status.joined_retries, status.replies_sent), (1, 0, 2))
        want = plan_json(dict(case, obstacles=OBSTACLES))
        got = sml.result_from_reply(first, case["name"])
        got.pop("solve_seconds")
        self.assertTrue(same(got, want), (got, want))

        new_set = bus.set_utime + 1000
        bus.client.publish(sml.ARM_OBSTACLES, sml.arm_obstacles_from_case({"obstacles": OBSTACLES}, new_set))
        bus.client.pump(0.1)
        bus.send(case, r)
        (third,) = bus.wait([r], count=3)
        status = bus.wait_idle("arm-cache", 3)
        self.assertEqual(len(bus.replies(r)), 3)
        self.assertEqual(bus.done_reports(r), 2)
        self.assertEqual((status.duplicate_requests, status.replies_sent, status.obstacle_sets), (1, 3, 2))
        self.assertEqual((first.obstacles_utime, third.obstacles_utime), (bus.set_utime, new_set))
        for m in (first, third):
            m.utime, m.solve_seconds, m.queue_seconds, m.obstacles_utime = 0, 0.0, 0.0, 0
        self.assertEqual(third.encode(), first.encode())

    # ---- 4. another version of the type ----

    def test_another_version_is_refused_by_name(self):
        """An arm_path_request_t whose fingerprint is no type of this
        version: STATUS_INVALID on the arm's channel naming that
        fingerprint, the type and this version's; not a request, not a
        decode error; the same request_id in this version is then planned."""
        bus = self.start(3, "arm-version")
        (r,) = self.ids(1)
        data = bytearray(sml.arm_request_from_case(fast_case(), r).encode())
        other = bytes.fromhex("0123456789abcdef")
        self.assertNotEqual(bytes(data[:8]), other)
        data[:8] = other
        bus.client.lc.publish(sml.ARM_PATH, bytes(data))
        (m,) = bus.wait([r], timeout=20)
        status = bus.wait_idle("arm-version", 0, other_version=1)
        self.assert_once_each(bus, [r])
        self.assertEqual((m.status, m.num_samples, m.num_joints), (T.STATUS_INVALID, 0, 0))
        ours = arm_path_request_t._get_packed_fingerprint().hex()
        self.assertIn("arm_path_request_t: fingerprint 0123456789abcdef is another version", m.message)
        self.assertIn("selfmotion.arm_path_request_t of selfmotion %s (fingerprint %s)" % (VERSION, ours), m.message)
        self.assertNotIn("path_request_t of", m.message.replace("arm_path_request_t of", ""))
        self.assertEqual((status.other_version_requests, status.decode_errors, status.invalid_requests,
                          status.replies_sent), (1, 0, 0, 1))
        bus.send(fast_case(), r)
        (planned,) = bus.wait([r], count=2)
        status = bus.wait_idle("arm-version", 1, other_version=1)
        self.assertEqual((planned.status, planned.num_samples), (T.STATUS_OK, 21), planned.message)
        self.assertEqual((status.duplicate_requests, status.replies_sent), (0, 2))

    # ---- 5. a stop ----

    def test_a_stop_answers_every_request_taken(self):
        """Two workers: one plan far longer than the drain, one that ends by
        its own deadline within it, three queued (as the heartbeat shows).
        SIGTERM: the queued answered STATUS_UNAVAILABLE unplanned, the long
        plan stopped at --drain-seconds and answered STATUS_UNAVAILABLE, the
        other its plan; each once, and the daemon exits 0."""
        bus = Bus(4, ["arm-drain"], "--workers", "2", "--drain-seconds", "6", "--max-plan-seconds", "0")
        self.addCleanup(lambda: [p.kill() for p in bus.procs.values() if p.poll() is None])
        proc = bus.procs["arm-drain"]
        long_id, own_id, *queued = ids = self.ids(5)
        bus.send(slow_case(generations=20000), long_id)  # some minutes, no deadline
        # its deadline comes within the drain, and well after the queue is seen full
        bus.send(slow_case(deadline_ms=4000, generations=20000, seed=4), own_id)
        bus.wait_planning(long_id)
        bus.wait_planning(own_id)
        for i in queued:
            bus.send(slow_case(), i)
        bus.wait_status("arm-drain", lambda m: m.requests_received == 5 and m.queue_depth == 3,
                        "the three requests queued")
        proc.send_signal(signal.SIGTERM)
        unplanned = bus.wait(queued, timeout=20)
        (own,) = bus.wait([own_id], timeout=20)
        (cut,) = bus.wait([long_id], timeout=30)
        rc = proc.wait(timeout=30)
        bus.client.pump(0.3)
        err = proc.stderr.read()
        self.assertEqual(rc, 0, err)
        self.assert_once_each(bus, ids)
        for m in unplanned:
            self.assertEqual((m.status, m.num_samples), (T.STATUS_UNAVAILABLE, 0))
            self.assertIn("daemon stopping: not planned", m.message)
            self.assertEqual(m.obstacles_utime, bus.set_utime)
        self.assertEqual((own.status, own.num_samples), (T.STATUS_OK, 401), own.message)
        self.assertTrue(own.deadline_reached)
        self.assertEqual((cut.status, cut.num_samples), (T.STATUS_UNAVAILABLE, 0), cut.message)
        self.assertIn("stopped at --drain-seconds", cut.message)
        for i in queued:
            self.assertEqual(bus.done_reports(i), 0)
        last = bus.last("arm-drain")
        self.assertTrue(last.stopping)
        self.assertEqual((last.unavailable_replies, last.replies_sent, last.requests_received), (4, 5, 5))
        self.assertEqual((last.queue_depth, last.in_flight), (0, 0))

    # ---- 6. deadlines ----

    def test_deadlines_cut_plans_short(self):
        """The request's deadline_ms and the daemon's --max-plan-seconds each
        end a long plan with the best feasible one found (deadline_reached,
        every sample clear, the plan its a6 gives); no feasible a6 by the
        deadline is STATUS_TIMEOUT, describing the best candidate; a deadline
        that does not come leaves deadline_reached unset and the plan
        selfmotion-plan's."""
        bus = self.start(5, "arm-deadline", "--workers", "2", "--max-plan-seconds", "0.5")
        own, capped, timeout, loose = ids = self.ids(4)
        cases = {own: slow_case(deadline_ms=300, generations=5000),
                 capped: slow_case(generations=5000, seed=4),  # no deadline of its own: the cap
                 timeout: slow_case("srs-joint-limit", deadline_ms=200, generations=5000),
                 loose: fast_case(deadline_ms=600000)}
        for i in ids:
            bus.send(cases[i], i)
        replies = dict(zip(ids, bus.wait(ids)))
        status = bus.wait_idle("arm-deadline", 4)
        self.assert_once_each(bus, ids)
        for i in (own, capped):
            m = replies[i]
            self.assertEqual((m.status, m.num_samples), (T.STATUS_OK, 401), m.message)
            self.assertTrue(m.deadline_reached)
            self.assertIn("deadline reached after %d evaluations" % m.evaluations, m.message)
            self.assertEqual((m.flags, m.violations), (0, 0))
            self.assertTrue(all(s.flags == 0 for s in m.samples))
            self.assert_plan_of_its_a6(m, cases[i])
        m = replies[timeout]
        self.assertEqual((m.status, m.num_samples), (T.STATUS_TIMEOUT, 401), m.message)
        self.assertTrue(m.deadline_reached)
        self.assertTrue(m.message.startswith("deadline: reached after"), m.message)
        self.assertGreater(m.violations, 0)
        self.assert_plan_of_its_a6(m, cases[timeout])
        m = replies[loose]
        self.assertEqual(m.status, T.STATUS_OK, m.message)
        self.assertFalse(m.deadline_reached)
        got = sml.result_from_reply(m, cases[loose]["name"])
        got.pop("solve_seconds")
        self.assertTrue(same(got, plan_json(dict(cases[loose], obstacles=OBSTACLES))))
        self.assertEqual((status.deadlines_reached, status.timeouts), (3, 1))

    # ---- 7 and 8. a fleet, recorded and checked ----

    def test_fleet_shares_arm_requests_and_its_log_checks(self):
        """Two daemons on one URL: forty arm requests, each answered once,
        each daemon planning some and leaving the rest to the other; the
        session as lcm-logger recorded it passes --lcm-log-check, which
        compares every arm reply (and names one an ulp off)."""
        names = ("arm-fleet-a", "arm-fleet-b")
        bus = Bus(6, names, "--queue", "1000")
        self.addCleanup(self.stop, bus)
        tmp = tempfile.mkdtemp(prefix="daemon-arm-")
        self.addCleanup(shutil.rmtree, tmp, ignore_errors=True)
        log = os.path.join(tmp, "fleet.lcmlog")
        logger = lcm_logger.start(bus.url, log)
        self.addCleanup(lambda: logger.poll() is None and logger.kill())
        lcm_logger.wait_until_logged(bus.client.lc, log, b"up")
        # the set again, now that the logger hears it: the log holds the set its replies name
        bus.set_utime += 1000
        bus.client.publish(sml.ARM_OBSTACLES, sml.arm_obstacles_from_case({"obstacles": OBSTACLES}, bus.set_utime))
        bus.client.pump(0.1)
        ids = self.ids(40)
        cases = {i: fast_case(seed=100 + k) for k, i in enumerate(ids)}
        for batch in range(0, len(ids), 8):  # a few at a time: lcm-logger's queue is LCM's 30 messages
            for i in ids[batch:batch + 8]:
                bus.send(cases[i], i)
            bus.wait(ids[batch:batch + 8])
        lcm_logger.wait_until_logged(bus.client.lc, log, b"done")
        status = {}
        for n in names:
            status[n] = bus.wait_status(n, lambda m: m.requests_received == len(ids) and m.queue_depth == 0 and
                                        m.in_flight == 0, "every request received, none queued or planning")
        bus.client.pump(0.3)
        logger.send_signal(signal.SIGINT)
        logger.wait(timeout=30)

        self.assert_once_each(bus, ids)
        for i in ids:
            m = bus.replies(i)[0]
            self.assertIn(m.status, (T.STATUS_OK, T.STATUS_INFEASIBLE), m.message)
            self.assertEqual((m.num_samples, m.obstacles_utime), (21, bus.set_utime))
        sent = {n: status[n].replies_sent for n in names}
        self.assertEqual(sum(sent.values()), len(ids), sent)
        for n in names:
            self.assertEqual(status[n].fleet_size, 2)
            self.assertGreater(status[n].requests_for_others, 0, n)
            self.assertEqual(status[n].requests_for_others, len(ids) - sent[n], n)

        events = lcm_logger.read_events(log)
        logged = [arm_trajectory_t.decode(d).request_id for _, ch, d in events if ch == sml.ARM_TRAJECTORY]
        self.assertEqual(sorted(logged), ids, "lcm-logger did not record one reply to each request")
        self.assertEqual(sum(1 for _, ch, _ in events if ch == sml.ARM_PATH), len(ids))
        self.assertFalse(any(ch == sml.TRAJECTORY for _, ch, _ in events))
        p = subprocess.run([PLAN, "--lcm-log-in", log, "--lcm-log-check"], capture_output=True, text=True,
                           timeout=300)
        self.assertEqual(p.returncode, 0, p.stdout + p.stderr)
        summary = SUMMARY.search(p.stdout)
        self.assertIsNotNone(summary, p.stdout)
        self.assertEqual(tuple(int(v) for v in summary.groups()), (len(ids), len(ids), 0, 0, 0, 0))
        self.assertEqual(p.stdout.strip().splitlines(), [summary.group(0)])

        # the check did compare the arm replies: one psi an ulp off is named
        k = next(k for k, (_, ch, d) in enumerate(events)
                 if ch == sml.ARM_TRAJECTORY and arm_trajectory_t.decode(d).request_id == ids[7])
        m = arm_trajectory_t.decode(events[k][2])
        m.samples[3].psi = math.nextafter(m.samples[3].psi, math.inf)
        events[k] = (events[k][0], events[k][1], m.encode())
        altered = os.path.join(tmp, "altered.lcmlog")
        lcm_logger.write_events(altered, events)
        p = subprocess.run([PLAN, "--lcm-log-in", altered, "--lcm-log-check"], capture_output=True, text=True,
                           timeout=300)
        self.assertEqual(p.returncode, 1, p.stdout + p.stderr)
        self.assertIn("arm request %d (%s): samples[3].psi: " % (ids[7], cases[ids[7]]["name"]), p.stdout)
        summary = SUMMARY.search(p.stdout)
        self.assertEqual(tuple(int(v) for v in summary.groups()), (len(ids), len(ids) - 1, 1, 0, 0, 0))


if __name__ == "__main__":
    unittest.main(argv=[sys.argv[0], "-v"])
