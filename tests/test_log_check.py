#!/usr/bin/env python3
"""selfmotion-plan --lcm-log-check over a session recorded with lcm-logger.

A live selfmotiond on a private URL gets three obstacle sets and four
requests (obstacles, the feasible band, a repair with self-motions), and
lcm-logger records the traffic.  The check passes on that log as recorded;
altered here with PyPI's lcm and the generated Python types (one ulp of one
sample, an interval's end, a grown obstacle, an extra request that was never
answered or only answered STATUS_BUSY), it names exactly the requests and
fields that changed, judged against the recorded replies and, for the grown
obstacle, against selfmotion-plan's JSON for the altered request.  A log
begun after a set was sent, or with a set sent after the request the
daemon planned against it, is replayed against the set each reply names; a
reply cut short fails the check; no request name breaks its report.

CTest runs it; the build's programs come from sm_build."""
import copy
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
from lcm_logger import read_events, write_events
from plans import load, plan_json, same
from selfmotion import joint_trajectory_t, obstacle_set_t, path_request_t
from sm_build import DAEMON, PLAN

URL = "udpm://239.255.76.67:%d?ttl=0&recv_buf_size=4194304" % (31000 + os.getpid() % 1000)  # CONTRIBUTING.md: the ranges
# request_ids and set utimes of this run's own, should another run's daemon share the port
FIRST_ID = (os.getpid() << 24) + 1000
SMALL_GA = {"population": 10, "generations": 8, "seed": 3}
SUMMARY = re.compile(r"^log check: (\d+) compared, (\d+) equal, (\d+) differ, (\d+) with no recorded reply, "
                     r"(\d+) recorded only BUSY or UNAVAILABLE, (\d+) cut short by a deadline$")
LINE = re.compile(r"^request (-?\d+)(?: \(([^)]*)\))?: (.*)$")


def groups():
    """Requests in groups, each planned against its first case's obstacles
    (one obstacle set per group): obstacles with the default solver; the
    feasible band (feasible_intervals) with exact; a repair with pre- and
    post-samples; two feasible intervals."""
    obstacles = load("paper-I-obstacles")
    return [[dict(obstacles, ga=SMALL_GA),
             dict(load("paper-I"), name="paper-I-band", obstacles=obstacles["obstacles"], solver="exact",
                  feasible_intervals=True)],
            [dict(load("repair-self-motion"), ga={"population": 10, "generations": 20})],
            [dict(load("two-intervals"), ga=SMALL_GA, feasible_intervals=True)]]


class Check:
    """One run of the check: exit code, the lines about each request, the summary."""

    def __init__(self, log, *args):
        p = subprocess.run([PLAN, "--lcm-log-in", log, "--lcm-log-check", *args], capture_output=True, text=True,
                           timeout=120)
        self.rc, self.stdout, self.stderr = p.returncode, p.stdout, p.stderr
        self.lines, self.summary = {}, None
        for line in p.stdout.splitlines():
            m, s = LINE.match(line), SUMMARY.match(line)
            if m:
                self.lines.setdefault(int(m.group(1)), []).append((m.group(2), m.group(3)))
            elif s:
                self.summary = tuple(int(v) for v in s.groups())
            else:
                raise AssertionError("a line of another form: %r" % line)

    def differences(self, request_id):
        """(field, recorded, replayed) of the request's difference lines."""
        out = []
        for _, text in self.lines.get(request_id, []):
            field, _, values = text.partition(": ")
            recorded, sep, replayed = values.partition(" != ")
            if sep:
                out.append((field, recorded, replayed))
        return out


class LogCheck(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="log-check-")
        cls.log = os.path.join(cls.tmp, "session.lcmlog")
        cls.daemon = subprocess.Popen([DAEMON, "--lcm-url", URL, "--log-level", "warn"])
        cls.logger = None
        try:
            cls.client = sml.Client(URL)
            cls.wait_for_heartbeat()
            cls.logger = lcm_logger.start(URL, cls.log)
            lcm_logger.wait_until_logged(cls.client.lc, cls.log, b"up")
            cls.record()
            lcm_logger.wait_until_logged(cls.client.lc, cls.log, b"done")
        except BaseException:
            cls.tearDownClass()
            raise

    @classmethod
    def tearDownClass(cls):
        if cls.logger:
            cls.logger.send_signal(signal.SIGINT)
            cls.logger.wait(timeout=30)
            cls.logger = None
        if cls.daemon:
            cls.daemon.terminate()
            rc = cls.daemon.wait(timeout=30)
            cls.daemon = None
            assert rc == 0, "the daemon exited with %d" % rc
        shutil.rmtree(cls.tmp, ignore_errors=True)

    @classmethod
    def wait_for_heartbeat(cls):
        end = time.monotonic() + 20
        while cls.client.status is None:
            assert time.monotonic() < end, "the daemon did not start"
            cls.client.lc.handle_timeout(50)

    @classmethod
    def record(cls):
        """Each group's obstacle set, its requests, and their replies awaited."""
        cls.cases, cls.set_utimes, cls.set_of = {}, [], {}
        request_id = FIRST_ID
        for g, group in enumerate(groups()):
            utime = FIRST_ID + 100 + g
            cls.set_utimes.append(utime)
            cls.client.publish(sml.OBSTACLES, sml.obstacles_from_case(group[0], utime))
            cls.client.pump(0.05)
            for case in group:
                request_id += 1
                cls.cases[request_id], cls.set_of[request_id] = case, g
                cls.client.publish(sml.PATH, sml.request_from_case(case, request_id))
            end = time.monotonic() + 60
            while not all(i in cls.client.replies for i in cls.cases):
                assert time.monotonic() < end, "no reply within 60 s"
                cls.client.lc.handle_timeout(20)
        cls.ids = sorted(cls.cases)

    # ---- the recorded log, and copies of it altered ----

    def events(self):
        return read_events(self.log)

    def reply_at(self, events, request_id):
        found = [k for k, (_, ch, data) in enumerate(events)
                 if ch == sml.TRAJECTORY and joint_trajectory_t.decode(data).request_id == request_id]
        self.assertEqual(len(found), 1, request_id)
        return found[0]

    def recorded(self, request_id):
        events = self.events()
        return joint_trajectory_t.decode(events[self.reply_at(events, request_id)][2])

    def copy_with(self, name, events):
        path = os.path.join(self.tmp, name + ".lcmlog")
        write_events(path, events)
        return path

    def with_reply_changed(self, name, request_id, change):
        """The log with one recorded reply decoded, changed and encoded again."""
        events = self.events()
        k = self.reply_at(events, request_id)
        m = joint_trajectory_t.decode(events[k][2])
        change(m)
        events[k] = (events[k][0], events[k][1], m.encode())
        return self.copy_with(name, events)

    def test_log_holds_the_session(self):
        """What the test published, in order, and one reply to each request
        against its group's set: else lcm-logger dropped something and the
        other tests would judge a log they did not mean."""
        inputs, replies = [], {}
        for _, ch, data in self.events():
            if ch == sml.OBSTACLES:
                inputs.append(("O", obstacle_set_t.decode(data).utime))
            elif ch == sml.PATH:
                inputs.append(("P", path_request_t.decode(data).request_id))
            elif ch == sml.TRAJECTORY:
                m = joint_trajectory_t.decode(data)
                replies.setdefault(m.request_id, []).append(m)
        want = []
        for g, utime in enumerate(self.set_utimes):
            want += [("O", utime)] + [("P", i) for i in self.ids if self.set_of[i] == g]
        self.assertEqual(inputs, want)
        self.assertEqual(sorted(replies), self.ids)
        for i in self.ids:
            self.assertEqual([m.obstacles_utime for m in replies[i]], [self.set_utimes[self.set_of[i]]])
        # between them the replies hold what the check must compare
        r1, r2, r3, r4 = (replies[i][0] for i in self.ids)
        self.assertEqual((r1.status, r1.num_samples), (joint_trajectory_t.STATUS_OK, 201))
        self.assertTrue(r2.num_intervals > 0 and r4.num_intervals > 1)
        self.assertEqual(r3.repair, joint_trajectory_t.REPAIR_SELF_MOTION)
        self.assertTrue(r3.num_pre_samples > 0 and r3.num_post_samples > 0)

    def test_recorded_session_passes(self):
        out = os.path.join(self.tmp, "replayed.lcmlog")
        c = Check(self.log, "--lcm-log-out", out)
        self.assertEqual(c.rc, 0, c.stdout + c.stderr)
        self.assertEqual(c.lines, {})
        self.assertEqual(c.summary, (4, 4, 0, 0, 0, 0))
        # The replies it planned are the recorded ones but for utime,
        # solve_seconds and queue_seconds, as decoded here.
        replayed = {}
        for _, ch, data in read_events(out):
            m = joint_trajectory_t.decode(data)
            replayed[m.request_id] = m
        self.assertEqual(sorted(replayed), self.ids)
        for i in self.ids:
            want = self.recorded(i)
            want.utime, want.solve_seconds = replayed[i].utime, replayed[i].solve_seconds
            want.queue_seconds = replayed[i].queue_seconds
            self.assertEqual(want.encode(), replayed[i].encode(), i)

    def test_one_ulp_is_named(self):
        """One ulp in a sample of each kind, or in an interval's end: that
        request alone differs, in that field, the values as recorded and as
        replayed."""
        r1, r2, r3, r4 = self.ids

        def sample_change(part, index, key, joint):
            def change(m):
                s = getattr(m, part)[index]
                values = list(getattr(s, key))
                values[joint] = math.nextafter(values[joint], math.inf)
                setattr(s, key, values)
                return values[joint]
            return change

        def interval_change(m):
            m.feasible_intervals[1].hi = math.nextafter(m.feasible_intervals[1].hi, -math.inf)
            return m.feasible_intervals[1].hi

        cases = [(r1, "samples[12].q[1]", sample_change("samples", 12, "q", 1),
                  lambda m: m.samples[12].q[1]),
                 (r3, "pre_samples[5].qd[2]", sample_change("pre_samples", 5, "qd", 2),
                  lambda m: m.pre_samples[5].qd[2]),
                 (r3, "post_samples[40].q[0]", sample_change("post_samples", 40, "q", 0),
                  lambda m: m.post_samples[40].q[0]),
                 (r4, "feasible_intervals[1].hi", interval_change, lambda m: m.feasible_intervals[1].hi)]
        for request_id, field, change, value in cases:
            with self.subTest(field=field):
                original = value(self.recorded(request_id))
                altered = []
                log = self.with_reply_changed("ulp", request_id, lambda m: altered.append(change(m)))
                self.assertNotEqual(altered[0], original)
                c = Check(log)
                self.assertEqual(c.rc, 1, c.stderr)
                self.assertEqual(list(c.lines), [request_id])
                self.assertEqual(c.lines[request_id][0][0], self.cases[request_id]["name"])
                self.assertEqual(len(c.differences(request_id)), 1)
                got_field, recorded, replayed = c.differences(request_id)[0]
                self.assertEqual(got_field, field)
                self.assertEqual((float(recorded), float(replayed)), (altered[0], original))
                self.assertEqual(c.summary, (4, 3, 1, 0, 0, 0))

    def test_tolerance(self):
        """--tolerance lets a change of 1e-12 through, not one of 1e-3, nor
        an integer one off; --tolerance 0 and no tolerance compare bits."""
        r1 = self.ids[0]

        def scale(factor):
            def change(m):
                q = list(m.samples[12].q)
                q[1] *= factor
                m.samples[12].q = q
            return change

        tiny = self.with_reply_changed("tiny", r1, scale(1 + 1e-12))
        self.assertEqual(Check(tiny, "--tolerance", "1e-9").rc, 0)
        for args in ([], ["--tolerance", "0"], ["--tolerance", "1e-14"]):
            c = Check(tiny, *args)
            self.assertEqual((c.rc, [d[0] for d in c.differences(r1)]), (1, ["samples[12].q[1]"]), args)
        big = self.with_reply_changed("big", r1, scale(1 + 1e-3))
        c = Check(big, "--tolerance", "1e-9")
        self.assertEqual((c.rc, [d[0] for d in c.differences(r1)]), (1, ["samples[12].q[1]"]))

        def more_evaluations(m):
            m.evaluations += 1
        c = Check(self.with_reply_changed("count", r1, more_evaluations), "--tolerance", "0.5")
        self.assertEqual((c.rc, [d[0] for d in c.differences(r1)]), (1, ["evaluations"]))

    def test_grown_obstacles_name_the_plans_they_change(self):
        """The first group's circles grown by 40% in the logged set: the
        requests planned against it differ, as selfmotion-plan's JSON for
        them with those circles differs from their recorded replies; the
        other groups' do not."""
        events, grown = self.events(), None
        for k, (t, ch, data) in enumerate(events):
            if ch == sml.OBSTACLES and obstacle_set_t.decode(data).utime == self.set_utimes[0]:
                m = obstacle_set_t.decode(data)
                for o in m.obstacles:
                    o.radius *= 1.4
                events[k] = (t, ch, m.encode())
                grown = copy.deepcopy(self.cases[self.ids[0]]["obstacles"])
                for o in grown:
                    if o["kind"] == "circle":
                        o["radius"] *= 1.4
        self.assertIsNotNone(grown)
        log = self.copy_with("grown", events)
        changed = set()
        for i in self.ids:
            case = dict(self.cases[i], obstacles=grown) if self.set_of[i] == 0 else self.cases[i]
            recorded = sml.result_from_reply(self.recorded(i), case["name"])
            recorded.pop("solve_seconds")
            if not same(plan_json(case), recorded):
                changed.add(i)
        self.assertEqual(changed, {i for i in self.ids if self.set_of[i] == 0})
        c = Check(log)
        self.assertEqual(c.rc, 1)
        self.assertEqual(set(c.lines), changed)
        for i in changed:
            self.assertTrue(all(name == self.cases[i]["name"] for name, _ in c.lines[i]))
            self.assertTrue(c.differences(i), c.lines[i])
        self.assertEqual(c.summary, (4, 4 - len(changed), len(changed), 0, 0, 0))

    def test_unanswered_and_busy_are_listed_apart(self):
        """A request never answered, one answered STATUS_BUSY only and one
        answered only against another obstacle set are listed apart and
        fail nothing.  Around the first request's reply, a
        STATUS_BUSY reply, one against another obstacle set and a retry's
        copy after it, each altered, are not the one compared: the same
        reply tools/selfmotion_lcm.py read_log keeps."""
        r1 = self.ids[0]
        events = self.events()
        k = self.reply_at(events, r1)
        t, ch, data = events[k]

        def variant(status, obstacles_utime):
            m = joint_trajectory_t.decode(data)
            m.status, m.obstacles_utime = status, obstacles_utime
            m.a6 += 1.0
            return (t, ch, m.encode())

        set_a = self.set_utimes[0]
        events[k + 1:k + 1] = [variant(joint_trajectory_t.STATUS_OK, set_a)]  # a retry's copy
        events[k:k] = [variant(joint_trajectory_t.STATUS_BUSY, set_a),
                       variant(joint_trajectory_t.STATUS_OK, set_a + 1000)]
        request = next(d for _, c, d in events if c == sml.PATH and path_request_t.decode(d).request_id == r1)
        last = events[-1][0]
        extra = {}
        for n, name in ((1, "never-answered"), (2, "busy-only"), (3, "other-set"), (4, "unavailable-only"),
                        (5, "cut-short")):
            m = path_request_t.decode(request)
            m.request_id, m.name = FIRST_ID + 900 + n, name
            extra[m.request_id] = name
            events.append((last + n, sml.PATH, m.encode()))
        busy = joint_trajectory_t()
        busy.request_id, busy.status, busy.message = FIRST_ID + 902, joint_trajectory_t.STATUS_BUSY, "queue full"
        set_c = self.set_utimes[-1]
        busy.obstacles_utime = set_c
        events.append((last + 4, sml.TRAJECTORY, busy.encode()))
        elsewhere = joint_trajectory_t.decode(data)
        elsewhere.request_id, elsewhere.obstacles_utime = FIRST_ID + 903, set_c + 1000
        events.append((last + 5, sml.TRAJECTORY, elsewhere.encode()))
        unavailable = joint_trajectory_t()
        unavailable.request_id, unavailable.status = FIRST_ID + 904, joint_trajectory_t.STATUS_UNAVAILABLE
        unavailable.obstacles_utime, unavailable.message = set_c, "unavailable: daemon stopping: not planned"
        events.append((last + 6, sml.TRAJECTORY, unavailable.encode()))
        cut = joint_trajectory_t.decode(data)
        cut.request_id, cut.obstacles_utime, cut.deadline_reached = FIRST_ID + 905, set_c, True
        events.append((last + 7, sml.TRAJECTORY, cut.encode()))
        log = self.copy_with("apart", events)

        c = Check(log)
        self.assertEqual(c.rc, 0, c.stdout)
        self.assertEqual(c.summary, (4, 4, 0, 2, 2, 1))
        self.assertEqual(c.lines, {FIRST_ID + 901: [("never-answered", "not compared, no recorded reply")],
                                   FIRST_ID + 902: [("busy-only", "not compared, only STATUS_BUSY recorded")],
                                   FIRST_ID + 904: [("unavailable-only",
                                                     "not compared, only STATUS_UNAVAILABLE recorded")],
                                   FIRST_ID + 905: [("cut-short", "not compared, its recorded plan was cut short "
                                                     "by a deadline (deadline_reached): where a search stops "
                                                     "depends on the machine")],
                                   FIRST_ID + 903: [("other-set", "not compared, planned against obstacle set "
                                                     "%d, which the log does not hold" % (set_c + 1000))]})
        kept = [result for result, _ in sml.read_log([log]) if result["request_id"] == r1]
        self.assertEqual(len(kept), 1)
        self.assertEqual(kept[0]["a6"], self.recorded(r1).a6)
        kept_ids = [result["request_id"] for result, _ in sml.read_log([log])]
        self.assertNotIn(FIRST_ID + 902, kept_ids)
        self.assertNotIn(FIRST_ID + 903, kept_ids)

    def test_replayed_against_the_set_the_reply_names(self):
        """A log that begins after a group's set was sent (its requests'
        replies name a set the log does not hold: listed apart, not
        replayed without obstacles and called different), and a log in
        which the daemon took a set sent after the request (compared
        against that set: equal)."""
        events = self.events()
        first_set = next(k for k, (_, ch, _) in enumerate(events) if ch == sml.OBSTACLES)
        late = self.copy_with("late", events[:first_set] + events[first_set + 1:])
        c = Check(late)
        group_a = [i for i in self.ids if self.set_of[i] == 0]
        self.assertEqual((c.rc, c.summary), (0, (4 - len(group_a), 4 - len(group_a), 0, len(group_a), 0, 0)),
                         c.stdout)
        for i in group_a:
            self.assertEqual([text for _, text in c.lines[i]],
                             ["not compared, planned against obstacle set %d, which the log does not hold"
                              % self.set_utimes[0]])

        # The second group's set moved after its request, before its reply.
        events = self.events()
        r = next(i for i in self.ids if self.set_of[i] == 1)
        k_set = next(k for k, (_, ch, d) in enumerate(events)
                     if ch == sml.OBSTACLES and obstacle_set_t.decode(d).utime == self.set_utimes[1])
        moved = events[k_set]
        del events[k_set]
        k_reply = self.reply_at(events, r)
        events.insert(k_reply, (events[k_reply][0], moved[1], moved[2]))
        c = Check(self.copy_with("set-after-request", events))
        self.assertEqual((c.rc, c.summary, c.lines), (0, (4, 4, 0, 0, 0, 0), {}), c.stdout)

    def test_undecodable_reply_fails(self):
        """A recorded reply cut short: the log is damaged, and the check
        says so and fails though every other reply is equal."""
        events = self.events()
        k = self.reply_at(events, self.ids[1])
        events[k] = (events[k][0], events[k][1], events[k][2][:-7])
        c = Check(self.copy_with("cut", events))
        self.assertEqual(c.rc, 1)
        self.assertIn("1 recorded replies do not decode", c.stderr)
        self.assertEqual(c.summary, (3, 3, 0, 1, 0, 0))

    def test_names_cannot_break_the_report(self):
        """A request's name is free text; a ')' or a newline in it is
        printed as '?', so that each report line stays one line of its form."""
        weird = "a) b\nc"
        events = self.events()
        r = self.ids[0]
        k = next(k for k, (_, ch, d) in enumerate(events)
                 if ch == sml.PATH and path_request_t.decode(d).request_id == r)
        m = path_request_t.decode(events[k][2])
        m.name = weird
        events[k] = (events[k][0], events[k][1], m.encode())
        log = self.copy_with("weird-name", events)
        c = Check(self.with_reply_changed_in(log, r, lambda reply: setattr(reply, "a6", reply.a6 + 1.0)))
        self.assertEqual(c.rc, 1)
        self.assertEqual({name for name, _ in c.lines[r]}, {"a? b?c"})

    def with_reply_changed_in(self, log, request_id, change):
        events = read_events(log)
        k = self.reply_at(events, request_id)
        m = joint_trajectory_t.decode(events[k][2])
        change(m)
        events[k] = (events[k][0], events[k][1], m.encode())
        return self.copy_with(os.path.basename(log)[:-7] + "-changed", events)

    def test_nothing_compared_fails(self):
        no_replies = self.copy_with("no-replies", [e for e in self.events() if e[1] != sml.TRAJECTORY])
        c = Check(no_replies)
        self.assertEqual((c.rc, c.summary), (1, (0, 0, 0, 4, 0, 0)))
        self.assertIn("no recorded reply to compare with", c.stderr)
        self.assertEqual(sorted(c.lines), self.ids)
        empty = self.copy_with("empty", [])
        c = Check(empty)
        self.assertEqual((c.rc, c.summary), (1, (0, 0, 0, 0, 0, 0)))

    def test_channel_prefix(self):
        prefixed = self.copy_with("prefixed", [(t, "TEST_" + ch if ch.startswith("SELFMOTION_") else ch, d)
                                               for t, ch, d in self.events()])
        c = Check(prefixed, "--channel-prefix", "TEST_")
        self.assertEqual((c.rc, c.summary), (0, (4, 4, 0, 0, 0, 0)))
        self.assertEqual(Check(prefixed).rc, 1)

    def test_bad_command_lines(self):
        not_a_log = os.path.join(self.tmp, "not-a-log.lcmlog")
        with open(not_a_log, "w") as f:
            f.write("not an LCM log\n")
        for args, named in (
                (["--lcm-log-in", self.log, "--lcm-log-check", "--tolerance", "abc"], "--tolerance"),
                (["--lcm-log-in", self.log, "--lcm-log-check", "--tolerance", "-1e-9"], "--tolerance"),
                (["--lcm-log-in", self.log, "--lcm-log-check", "--tolerance", "nan"], "--tolerance"),
                (["--lcm-log-in", self.log, "--lcm-log-check", "--tolerance"], "--tolerance: needs a value"),
                (["--lcm-log-in", self.log, "--lcm-log-out", os.path.join(self.tmp, "x.lcmlog"),
                  "--tolerance", "1e-9"], "--tolerance: only with --lcm-log-check"),
                (["--lcm-log-check"], "--lcm-log-check: needs --lcm-log-in"),
                (["--lcm-log-check", "--tolerance", "1e-9", self.log], "--lcm-log-check: needs --lcm-log-in"),
                (["--lcm-log-in", self.log, "--lcm-log-check", "--seed", "3"], "usage"),
                (["--lcm-log-in", os.path.join(self.tmp, "none.lcmlog"), "--lcm-log-check"], "cannot read"),
                (["--lcm-log-in", not_a_log, "--lcm-log-check"], "not an LCM log")):
            with self.subTest(args=args):
                p = subprocess.run([PLAN, *args], capture_output=True, text=True, timeout=60)
                self.assertEqual(p.returncode, 2, p.stderr)
                self.assertIn(named, p.stderr)
                self.assertEqual(p.stdout, "")


if __name__ == "__main__":
    unittest.main(argv=[sys.argv[0], "-v"])
