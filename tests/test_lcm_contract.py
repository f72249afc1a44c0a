#!/usr/bin/env python3
"""The LCM contract carries every field, in both directions.

Requests built from tests/cases/every-field.json hold every field of
path_request_t away from its default, and each such field is shown to
matter: the request with that one field as it would arrive if it were lost
on the way (zero, so the default) plans differently as JSON.  Then each
request, encoded here by PyPI's lcm (not by selfmotion's C), goes to a live
selfmotiond and through selfmotion-plan --lcm-log-in, and the reply, decoded
here, must equal selfmotion-plan's JSON for the same request in every field
(doubles to the bit, the sign of a zero and NaN, which the JSON writes as
null, included), and between them the replies set every field of
joint_trajectory_t but one.  Every invalid value of tests/invalid_requests.py, and a NaN
and an infinity in every double of a request and an obstacle set, is
refused over LCM with STATUS_INVALID and the field named as the message
names it.

CTest runs it; the build's programs come from sm_build."""
import copy
import math
import os
import sys
import tempfile
import unittest

import selfmotion_lcm as sml
from live_daemon import LiveDaemonCase, bezier, drop, nonzero, zero
from plans import load, plan_json
from selfmotion import joint_trajectory_t, obstacle_t, path_request_t, trajectory_sample_t

import invalid_requests  # noqa: E402

URL = "udpm://239.255.76.67:%d?ttl=0&recv_buf_size=4194304" % (10000 + os.getpid() % 5000)  # CONTRIBUTING.md: the ranges
SET_UTIME = 1765800000123456
# request_ids of this run's own, should another run's daemon share the port
FIRST_ID = (os.getpid() << 24) + 1000


def requests():
    """every-field and three variants, between them every field of
    path_request_t away from its default; and for the replies, an
    infeasible plan with flagged samples and a repair with self-motions."""
    base = load("every-field")
    exact = dict(copy.deepcopy(base), name="every-field-exact", solver="exact", scan_resolution=0.02,
                 swept_checks=True, feasible_intervals=False)
    fixed = dict(copy.deepcopy(base), name="every-field-fixed", solver="fixed", a6=-140.25)
    # Without joint limits a whole turn of q3 more at the goal is the same
    # pose: infeasible as asked, repaired by relabelling.
    repair = dict(copy.deepcopy(base), name="every-field-repair", repair=True)
    del repair["joint_limits"]
    repair["q_final"][2] += 2 * math.pi
    # the paper's timing, and the shortest duration its limits allow
    shortest = dict(copy.deepcopy(base), name="every-field-shortest", duration="auto", timing="linear")
    # the spline through seven points of the Bezier curve
    spline = dict(copy.deepcopy(base), name="every-field-spline")
    control = spline.pop("control_points")
    spline["path"] = {"kind": "spline", "points": [bezier(control, k / 6) for k in range(7)]}
    infeasible = dict(load("paper-II-bad1"), num_samples=101, duration=3.0, solver="exact")
    return [base, exact, fixed, repair, shortest, spline, infeasible, load("repair-self-motion")]


def drop_path(case):
    """A spline whose kind is lost reads as a Bezier without control points."""
    del case["path"]
    case["control_points"] = []


# Each field of path_request_t as the request reads when that field arrives
# as zero (what a decoder that loses it gives): a zero means the default
# where path_request_t.lcm says so, else itself.
LOST = {
    "link_length": drop("links"), "link_radius": drop("link_radius"), "clearance": drop("clearance"),
    "has_joint_limits": drop("joint_limits"), "joint_min": zero("joint_limits.min", [0, 0, 0]),
    "joint_max": zero("joint_limits.max", [0, 0, 0]),
    "has_velocity_limits": drop("velocity_limits"), "velocity_max": zero("velocity_limits", [0, 0, 0]),
    "has_acceleration_limits": drop("acceleration_limits"),
    "acceleration_max": zero("acceleration_limits", [0, 0, 0]),
    "num_control_points": zero("control_points", []),
    "control_points": lambda c: c.update(control_points=[[0, 0]] * len(c["control_points"])),
    "q_initial": zero("q_initial", [0, 0, 0]), "q_final": zero("q_final", [0, 0, 0]),
    "pose_tolerance": drop("pose_tolerance"), "num_samples": drop("num_samples"),
    "duration": drop("duration"), "solver": zero("solver", "ga"), "a6": zero("a6", 0.0),
    "repair": drop("repair"), "population": drop("ga.population"), "generations": drop("ga.generations"),
    "selection_rate": drop("ga.selection_rate"), "mutation_rate": drop("ga.mutation_rate"),
    "a6_min": zero("ga.a6_min", 0.0), "a6_max": zero("ga.a6_max", 0.0), "seed": drop("ga.seed"),
    "scan_resolution": drop("scan_resolution"), "feasible_intervals": drop("feasible_intervals"),
    "swept_checks": drop("swept_checks"), "timing": drop("timing"), "duration_auto": drop("duration"),
    "path_kind": drop_path, "num_waypoints": lambda c: c["path"].update(points=[]),
    "waypoints": lambda c: c["path"].update(points=[[0, 0]] * len(c["path"]["points"])),
}
# Not planning inputs: the reply echoes request_id (checked below); name
# and utime are the client's own.  deadline_ms bounds the time a plan may
# take, which changes a plan only by where it is cut, and no comparison to
# the bit can hold a plan cut short: every-field carries one that never
# comes (so it crosses the bus), invalid_requests shows a bad one refused
# by name over LCM, and test_daemon.py a reached one over LCM.
IDENTITY = {"utime", "request_id", "name", "deadline_ms"}

# The same for the obstacles of an obstacle_set_t.
LOST_OBSTACLE = {
    "kind": lambda o: o.update(kind="none"), "center": lambda o: o.update(center=[0, 0]),
    "radius": lambda o: o.update(radius=0), "num_vertices": lambda o: o.update(vertices=[]),
    "vertices": lambda o: o.update(vertices=[[0, 0]] * len(o["vertices"])),
}


class Contract(LiveDaemonCase):
    URL, FIRST_ID, SET_UTIME = URL, FIRST_ID, SET_UTIME
    requests = staticmethod(requests)

    def test_every_field_is_set_and_matters(self):
        """Each field of path_request_t is away from its default in one of
        the requests, and there the answer depends on it; the same for the
        fields of the obstacles."""
        self.assertEqual(set(LOST) | IDENTITY, set(path_request_t.__slots__))
        shown = set()
        for case, want in zip(self.cases, self.want):
            msg = sml.request_from_case(case, 1)
            for field, lose in LOST.items():
                if field in shown or not nonzero(getattr(msg, field)):
                    continue
                changed = copy.deepcopy(case)
                lose(changed)
                if plan_json(changed) != want:
                    shown.add(field)
        self.assertEqual(set(LOST) - shown, set(), "fields no request shows")
        kinds = {o["kind"] for o in self.cases[0]["obstacles"]}
        self.assertEqual(kinds, {"circle", "polygon"})
        self.assertEqual(set(LOST_OBSTACLE), set(obstacle_t.__slots__))
        for i, o in enumerate(self.cases[0]["obstacles"]):
            fields = ("kind", "center", "radius") if o["kind"] == "circle" else ("kind", "num_vertices", "vertices")
            for field in fields:
                changed = copy.deepcopy(self.cases[0])
                LOST_OBSTACLE[field](changed["obstacles"][i])
                self.assertNotEqual(plan_json(changed), self.want[0], ("obstacles[%d]" % i, field))
        changed = dict(copy.deepcopy(self.cases[0]), obstacles=[])
        self.assertNotEqual(plan_json(changed), self.want[0], "num_obstacles")

    def test_the_requests_say_something(self):
        """Each plan is worth comparing: found, with samples; the repair
        repaired; the feasible band and the rate checks there."""
        for want in self.want[:6]:
            self.assertEqual(want["status"], "ok", want["name"])
        base, exact, fixed, repair, shortest, spline, infeasible, self_motion = self.want
        self.assertEqual((shortest["timing"], shortest["check_names"]),
                         ("linear", "samples|joint_limits|velocity|acceleration|swept_rates"))
        self.assertIn("duration_binding", shortest)
        self.assertNotEqual(shortest["duration"], base["duration"])
        self.assertEqual(infeasible["status"], "infeasible")
        self.assertTrue(any(s["flags"] for s in infeasible["samples"]))
        self.assertEqual(self_motion["repair"], "self_motion")
        self.assertTrue(self_motion["pre_samples"] and self_motion["post_samples"])
        self.assertEqual(base["check_names"], "samples|joint_limits|velocity|acceleration")
        self.assertTrue(base["feasible_intervals"])
        self.assertIn("swept", exact["check_names"])
        self.assertEqual((fixed["solver"], fixed["a6"]), ("fixed", -140.25))
        self.assertEqual((repair["repaired"], repair["repair"]), (True, "labels"))

    def test_daemon_replies_equal_selfmotion_plan(self):
        replies = []
        for case, want in zip(self.cases, self.want):
            reply = self.ask(case)
            self.assertEqual(reply.request_id, type(self).next_id)
            self.assert_same(reply, case, want)
            replies.append(reply)
        # What the replies leave at its default a lost field could hide in;
        # intervals_truncated needs more than 64 feasible intervals, and
        # deadline_reached a plan cut short (which no comparison to the bit
        # can hold): test_lcm_glue's round trip sets both, test_daemon.py
        # the second over LCM.
        unset = {f for f in joint_trajectory_t.__slots__ if not any(nonzero(getattr(r, f)) for r in replies)}
        self.assertEqual(unset, {"intervals_truncated", "deadline_reached"})
        samples = [s for r in replies for s in r.samples + r.pre_samples + r.post_samples]
        unset = {f for f in trajectory_sample_t.__slots__ if not any(nonzero(getattr(s, f)) for s in samples)}
        self.assertEqual(unset, set())

    def test_log_replay_equals_selfmotion_plan(self):
        with tempfile.TemporaryDirectory() as tmp:
            _, events = self.replay_cases(tmp, SET_UTIME, 77)
            replies = [joint_trajectory_t.decode(e.data) for e in events]
        self.assertEqual([r.request_id for r in replies], [77 + k for k in range(len(self.cases))])
        for k, (reply, case, want) in enumerate(zip(replies, self.cases, self.want)):
            self.assertEqual(reply.obstacles_utime, SET_UTIME + k)
            self.assert_same(reply, case, want)

    def expect_invalid(self, case, field, request=None, obstacles=None):
        reply = self.ask(case, request, obstacles)
        self.assertEqual((reply.status, reply.num_samples), (joint_trajectory_t.STATUS_INVALID, 0),
                         (field, reply.message))
        self.assertTrue(reply.message.startswith(field), (field, reply.message))
        for json_name in ("links[", "ga.", "joint_limits.", "velocity_limits", "acceleration_limits"):
            self.assertNotIn(json_name, reply.message)
        return reply.message

    def test_invalid_values_are_refused(self):
        """invalid_requests over LCM, named as path_request_t names them."""
        for base, change, _, field, limit in invalid_requests.INVALID:
            if field is not None:
                case = load(base)
                change(case)
                message = self.expect_invalid(case, field)
                if limit:
                    self.assertIn(limit, message, field)

    def test_values_only_lcm_can_carry(self):
        """Enumerations and integers out of range, which JSON spells as names
        or cannot hold."""
        case = load("every-field")
        for attr, value, field in (("solver", 9, "solver"), ("swept_checks", 7, "swept_checks"), ("timing", 2, "timing"),
                                   ("seed", -1, "seed"), ("seed", 2**53 + 1, "seed")):
            msg = sml.request_from_case(case, 0)
            setattr(msg, attr, value)
            self.expect_invalid(case, field, msg)
        obstacles = sml.obstacles_from_case(case, 0)
        obstacles.obstacles[1].kind = 7
        self.expect_invalid(case, "obstacles[1].kind", obstacles=obstacles)

    def test_not_finite_doubles_are_refused(self):
        """NaN and infinity in each double of a request and of its obstacle
        set, which JSON cannot say: refused, the field named."""
        case = load("every-field")
        scalars = ("link_radius", "clearance", "pose_tolerance", "duration", "selection_rate", "mutation_rate",
                   "a6_min", "a6_max", "scan_resolution", "a6")
        doubles = [(attr, None, attr) for attr in scalars]
        for attr in ("link_length", "joint_min", "joint_max", "velocity_max", "acceleration_max"):
            doubles += [(attr, j, "%s[%d]" % (attr, j)) for j in range(3)]
        for attr in ("q_initial", "q_final"):  # named as a whole
            doubles += [(attr, j, attr) for j in range(3)]
        for value in (math.nan, math.inf, -math.inf):
            for attr, j, field in doubles:
                msg = sml.request_from_case(case, 0)
                if j is None:
                    setattr(msg, attr, value)
                else:
                    getattr(msg, attr)[j] = value
                self.expect_invalid(case, field, msg)
            for k in range(len(case["control_points"])):
                for axis in "xy":
                    msg = sml.request_from_case(case, 0)
                    setattr(msg.control_points[k], axis, value)
                    self.expect_invalid(case, "control_points[%d]" % k, msg)
        for value in (math.nan, math.inf, -math.inf):
            for i, o in enumerate(case["obstacles"]):
                points = [("center", o["center"])] if o["kind"] == "circle" else \
                         [("vertices[%d]" % k, v) for k, v in enumerate(o["vertices"])]
                for name, point in points:
                    for axis in range(2):
                        saved = point[axis]
                        point[axis] = value
                        self.expect_invalid(case, "obstacles[%d].%s" % (i, name), sml.request_from_case(case, 0))
                        point[axis] = saved
                if o["kind"] == "circle":
                    bad = copy.deepcopy(case)
                    bad["obstacles"][i]["radius"] = value
                    self.expect_invalid(bad, "obstacles[%d].radius" % i, sml.request_from_case(case, 0))


if __name__ == "__main__":
    unittest.main(argv=[sys.argv[0], "-v"])
