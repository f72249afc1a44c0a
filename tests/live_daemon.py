"""A live selfmotiond for a test class, and requests asked of it: what the
LCM contract tests (the planar types' and the seven-joint arms') share."""
import math
import os
import subprocess
import time
import unittest

import lcm

import selfmotion_lcm as sml
from plans import plan_json, same
from sm_build import DAEMON, PLAN


def nonzero(value):
    """Whether a message field (a number, a list, a nested struct) is away
    from its zero."""
    if isinstance(value, (list, tuple)):
        return any(nonzero(v) for v in value)
    if hasattr(value, "__slots__"):
        return any(nonzero(getattr(value, f)) for f in value.__slots__)
    return bool(value)


def bezier(control, r):
    """The Bezier curve of control points (of any dimension) at r."""
    n = len(control) - 1
    return [sum(math.comb(n, k) * (1 - r) ** (n - k) * r ** k * p[i] for k, p in enumerate(control))
            for i in range(len(control[0]))]


def drop(*keys):
    """The case as it reads with keys (paths "ga.seed") absent: their defaults."""
    def change(case):
        for key in keys:
            owner, _, leaf = key.rpartition(".")
            (case[owner] if owner else case).pop(leaf, None)
    return change


def zero(key, value):
    """The case as it reads with key (a path "ga.a6_min") set to value."""
    def change(case):
        owner, _, leaf = key.rpartition(".")
        if owner and owner in case:
            case[owner][leaf] = value
        elif not owner:
            case[leaf] = value
    return change


class LiveDaemonCase(unittest.TestCase):
    """Plans cls.cases as JSON (cls.want), starts a daemon on URL for the
    class and asks it; a subclass sets URL, FIRST_ID, SET_UTIME and a
    requests() that gives the cases."""
    URL = FIRST_ID = SET_UTIME = None

    @classmethod
    def requests(cls):
        raise NotImplementedError

    @classmethod
    def setUpClass(cls):
        cls.cases = cls.requests()
        cls.want = [plan_json(c) for c in cls.cases]
        cls.proc = subprocess.Popen([DAEMON, "--lcm-url", cls.URL, "--log-level", "error"])
        cls.addClassCleanup(cls.stop_daemon)
        cls.client = sml.Client(cls.URL)
        cls.last_set, cls.set_utime, cls.next_id = None, 0, cls.FIRST_ID
        end = time.monotonic() + 10
        while cls.client.status is None and time.monotonic() < end and cls.proc.poll() is None:
            cls.client.lc.handle_timeout(50)
        assert cls.client.status is not None, "the daemon did not start"

    @classmethod
    def stop_daemon(cls):
        if cls.proc.poll() is None:
            cls.proc.terminate()
        assert cls.proc.wait(timeout=30) == 0, "selfmotiond exited %s" % cls.proc.returncode

    def wait_reply(self, request_id, what):
        end = time.monotonic() + 60
        while request_id not in self.client.replies:
            self.assertIsNone(self.proc.poll(), "selfmotiond exited")
            self.assertLess(time.monotonic(), end, "no reply to %s" % what)
            self.client.lc.handle_timeout(20)
        return self.client.replies[request_id][0]

    def ask(self, case, request=None, obstacles=None):
        """The daemon's reply to the case, or to messages made from it, on
        the channels of its arm: its obstacle set is published first when
        it differs from the last."""
        cls = type(self)
        cls.next_id += 1
        path, msg, obstacles_channel, case_set = sml.messages_for(case, 0, 0)
        obstacles = obstacles or case_set
        obstacles.utime = 0
        if obstacles.encode() != cls.last_set:
            cls.last_set = obstacles.encode()
            obstacles.utime = cls.set_utime = cls.SET_UTIME + cls.next_id
            self.client.publish(obstacles_channel, obstacles)
        msg = request or msg
        msg.request_id = cls.next_id
        self.client.publish(path, msg)
        reply = self.wait_reply(msg.request_id, case.get("name"))
        self.assertEqual(reply.obstacles_utime, cls.set_utime)
        return reply

    def replay_cases(self, tmp, set_utime, first_id):
        """The cases' sets and requests (each case's on its arm's channels,
        a millisecond apart) in a log under tmp, answered by selfmotion-plan
        --lcm-log-in: the request log's path and the reply events."""
        log_in, log_out = os.path.join(tmp, "in.lcmlog"), os.path.join(tmp, "out.lcmlog")
        log = lcm.EventLog(log_in, "w", overwrite=True)
        for k, case in enumerate(self.cases):
            path, request, obstacles, obstacle_set = sml.messages_for(case, first_id + k, set_utime + k)
            log.write_event(1000 * (k + 1), obstacles, obstacle_set.encode())
            log.write_event(1000 * (k + 1) + 1, path, request.encode())
        log.close()
        p = subprocess.run([PLAN, "--lcm-log-in", log_in, "--lcm-log-out", log_out], capture_output=True, text=True,
                           timeout=300)
        self.assertEqual(p.returncode, 0, p.stderr)
        return log_in, list(lcm.EventLog(log_out, "r"))

    def assert_same(self, reply, case, want):
        """The reply is selfmotion-plan's JSON for the case, to the bit."""
        got = sml.result_from_reply(reply, case["name"])
        got.pop("solve_seconds", None)
        self.assertEqual(list(got.keys()), list(want.keys()), case["name"])
        for key in want:
            self.assertTrue(same(got[key], want[key]), (case["name"], key, got[key], want[key]))
