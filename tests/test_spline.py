#!/usr/bin/env python3
"""Paths through waypoints, against scipy: the planner's spline is
CubicSpline(u, W, bc_type="natural") over the normalised cumulative chord
lengths u (docs/method.md §3), and every sample's pose is on it."""
import copy
import json
import math
import os
import subprocess
import sys
import unittest

import numpy as np
from scipy.interpolate import CubicSpline

from sm_build import CASES, PLAN
LINKS = (30.0, 30.0, 20.0)


def case(name):
    with open(os.path.join(CASES, name + ".json")) as f:
        return json.load(f)


def plan(request):
    p = subprocess.run([PLAN, "--compact", "-"], input=json.dumps(request), capture_output=True, text=True,
                       timeout=120)
    return p.returncode, json.loads(p.stdout) if p.stdout else None, p.stderr


def reference(points):
    """scipy's natural spline over the chord-length knots."""
    w = np.array(points, dtype=float)
    u = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(w, axis=0).T))])
    return CubicSpline(u / u[-1], w, bc_type="natural")


def fk(q):
    a = np.cumsum(q)
    return np.array([sum(l * math.cos(t) for l, t in zip(LINKS, a)), sum(l * math.sin(t) for l, t in zip(LINKS, a))])


def ik(p, theta):
    """The elbow-up pose with its end effector at p, orientation theta."""
    w = (p[0] - LINKS[2] * math.cos(theta), p[1] - LINKS[2] * math.sin(theta))
    c2 = (w[0] ** 2 + w[1] ** 2 - LINKS[0] ** 2 - LINKS[1] ** 2) / (2 * LINKS[0] * LINKS[1])
    q2 = math.acos(c2)
    q1 = math.atan2(w[1], w[0]) - math.atan2(LINKS[1] * math.sin(q2), LINKS[0] + LINKS[1] * c2)
    return [q1, q2, theta - q1 - q2]


def bernstein(points, r):
    m = len(points) - 1
    return sum(math.comb(m, k) * (1 - r) ** (m - k) * r ** k * points[k] for k in range(m + 1))


def distance_to_curve(control, x, r0):
    """How far x is from the Bezier curve: Newton's method on
    (B(r) - x) . B'(r) = 0 from r0, B' and B'' from the hodographs."""
    c = np.array(control, dtype=float)
    n = len(c) - 1
    d1, d2 = n * np.diff(c, axis=0), n * (n - 1) * np.diff(c, n=2, axis=0)
    r = r0
    for _ in range(20):
        e, t, a = bernstein(c, r) - x, bernstein(d1, r), bernstein(d2, r)
        r = min(1.0, max(0.0, r - np.dot(e, t) / (np.dot(t, t) + np.dot(e, a))))
    return np.hypot(*(bernstein(c, r) - x))


def bezier(control, r):
    return list(bernstein(np.array(control, dtype=float), r))


def through_bezier(name, count):
    """The case with its path replaced by the spline through count points of
    its Bezier curve, evenly spaced in r."""
    c = case(name)
    control = c.pop("control_points")
    c["path"] = {"kind": "spline", "points": [bezier(control, k / (count - 1)) for k in range(count)]}
    return c


def theta_g(request, a6, r):
    """θg(r) of docs/method.md §4 from the sums of q_initial and q_final."""
    ti, tf = sum(request["q_initial"]), sum(request["q_final"])
    return ti + (tf - ti) * r ** 3 * (10 - 15 * r + 6 * r * r) + a6 * r ** 3 * (r - 1) ** 3


def ik_many(p, theta):
    """ik over arrays: p of shape (..., 2), theta of shape (...)."""
    w = p - LINKS[2] * np.stack([np.cos(theta), np.sin(theta)], axis=-1)
    c2 = (w[..., 0] ** 2 + w[..., 1] ** 2 - LINKS[0] ** 2 - LINKS[1] ** 2) / (2 * LINKS[0] * LINKS[1])
    q2 = np.arccos(c2)
    q1 = np.arctan2(w[..., 1], w[..., 0]) - np.arctan2(LINKS[1] * np.sin(q2), LINKS[0] + LINKS[1] * c2)
    return np.stack([q1, q2, theta - q1 - q2], axis=-1)


STEP = 1e-3  # in r: the stencil's truncation (STEP^4 q⁽⁶⁾ / 90) and rounding (1e-15 / STEP^2) both below 1e-9


def rates(request, a6, piece, r):
    """q′ and q″ at r (arrays) on one piece of scipy's spline, continued
    past its ends, by the five-point central stencils on the IK; with
    linear timing at T = 1 they are q̇ and q̈."""
    ref = reference(request["path"]["points"])
    x0, c = ref.x[piece], ref.c[:, piece, :]
    at = r[:, None] + STEP * np.array([-2, -1, 0, 1, 2])
    p = sum(c[k] * (at[..., None] - x0) ** (3 - k) for k in range(4))
    q = ik_many(p, theta_g(request, a6, at))
    d = np.remainder(q - q[:, 2:3, :] + math.pi, 2 * math.pi) - math.pi  # each joint's turn from the centre
    qd = (d[:, 0] - 8 * d[:, 1] + 8 * d[:, 3] - d[:, 4]) / (12 * STEP)
    qdd = (-d[:, 0] + 16 * d[:, 1] + 16 * d[:, 3] - d[:, 4]) / (12 * STEP ** 2)
    return qd, qdd


def need_at(request, a6, piece, r):
    """The duration the rates at r need: rates scale as 1/T and 1/T²."""
    qd, qdd = rates(request, a6, piece, np.atleast_1d(np.asarray(r, dtype=float)))
    v, a = np.array(request["velocity_limits"]), np.array(request["acceleration_limits"])
    return np.maximum(np.abs(qd) / v, np.sqrt(np.abs(qdd) / a)).max(axis=1)


def dense_need(request, a6, per_piece=3000):
    """The largest need of a linear-timed plan on a spline path, from each
    piece sampled at per_piece points (both ends: the knots), every sampled
    peak within 1e-6 of the highest refined by golden section between its
    neighbours."""
    knots = reference(request["path"]["points"]).x
    best = 0.0
    for piece in range(len(knots) - 1):
        r = np.linspace(knots[piece], knots[piece + 1], per_piece)
        need = need_at(request, a6, piece, r)
        for k in np.flatnonzero(need >= need.max() * (1 - 1e-6)):
            lo, hi = r[max(k - 1, 0)], r[min(k + 1, per_piece - 1)]
            for _ in range(60):
                a, b = hi - 0.618033988749895 * (hi - lo), lo + 0.618033988749895 * (hi - lo)
                lo, hi = (lo, b) if need_at(request, a6, piece, a)[0] >= need_at(request, a6, piece, b)[0] else (a, hi)
            best = max(best, need[k], need_at(request, a6, piece, 0.5 * (lo + hi))[0])
    return best


class Spline(unittest.TestCase):
    def test_samples_are_on_scipys_spline(self):
        """Waypoints unevenly spaced, both timings, swept checks or not: the
        path point of each sample and the FK of its angles are scipy's
        spline at the sample's r."""
        c = case("paper-I")
        points = [[40.0, -10.0], [52.0, 3.0], [58.0, 20.0], [49.0, 31.0], [30.0, 36.0], [22.0, 30.0],
                  [21.0, 18.0], [30.0, 5.0], [45.0, -2.0], [60.0, -10.0]]
        del c["control_points"]
        c["path"] = {"kind": "spline", "points": points}
        ref = reference(points)
        for timing in ("rest_to_rest", "linear"):
            for swept in (True, False):
                rc, res, err = plan(dict(c, timing=timing, swept_checks=swept, solver="exact", num_samples=301))
                self.assertEqual(rc, 0, err)
                worst = 0.0
                for s in res["samples"]:
                    at = ref(s["r"])
                    worst = max(worst, np.hypot(*(at - [s["x"], s["y"]])), np.hypot(*(at - fk(s["q"]))))
                self.assertLess(worst, 1e-9, (timing, swept))

    def test_through_its_waypoints_in_chord_order(self):
        """r = 0 at the first waypoint, 1 at the last; a straight spline
        through evenly spaced points is the line run at a constant speed."""
        c = case("paper-I")
        a, b = c["control_points"][0], c["control_points"][-1]
        del c["control_points"]
        c["path"] = {"kind": "spline", "points": [[a[0] + (b[0] - a[0]) * k / 4, a[1] + (b[1] - a[1]) * k / 4]
                                                  for k in range(5)]}
        rc, res, err = plan(dict(c, timing="linear", num_samples=11))
        self.assertEqual(rc, 0, err)
        for k, s in enumerate(res["samples"]):
            want = [a[0] + (b[0] - a[0]) * k / 10, a[1] + (b[1] - a[1]) * k / 10]
            self.assertLess(math.hypot(s["x"] - want[0], s["y"] - want[1]), 1e-12)

    def test_through_the_bezier_curve(self):
        """The spline through points of paper-I-obstacles's Bezier curve
        converges on that curve (the gap to it falls about fourfold as the
        points double: the natural ends have no curvature where the Bezier
        has some, which costs O(h^2) near them), and its a6 converges as
        well, about fourfold each time (3e-3 from 81 to 161 points).  It does not converge to the Bezier's own a6 (-97.897):
        the chord-length knots run the curve at about constant speed, while
        the Bezier's speed |P'| varies more than threefold along it, so the
        same r is another point of the path, where θg(r) puts the arm
        elsewhere.  Only a Bezier run at constant speed keeps its a6."""
        control = case("paper-I-obstacles")["control_points"]
        dense = np.linspace(0.0, 1.0, 4001)
        curve = np.array([bezier(control, r) for r in dense])
        speed = np.hypot(*np.gradient(curve, dense, axis=0).T)
        self.assertGreater(speed.max() / speed.min(), 3.0)
        gaps, a6 = [], []
        for count in (21, 41, 81, 161):
            c = through_bezier("paper-I-obstacles", count)
            ref = reference(c["path"]["points"])
            gaps.append(max(distance_to_curve(control, x, dense[np.argmin(np.hypot(*(curve - x).T))])
                            for x in ref(np.linspace(0.0, 1.0, 1001))))
            rc, res, err = plan(dict(c, solver="exact"))
            self.assertEqual(rc, 0, err)
            a6.append(res["a6"])
        for coarse, fine in zip(gaps, gaps[1:]):
            self.assertLess(fine, coarse / 3)
        steps = np.abs(np.diff(a6))
        self.assertTrue(all(later < earlier / 2 for earlier, later in zip(steps, steps[1:])), a6)
        self.assertLess(steps[-1], 4e-3, a6)
        self.assertGreater(abs(a6[-1] - -97.897), 10.0)

    def test_shortest_duration_on_a_spline(self):
        """duration "auto" reads the spline's derivatives, up to the third:
        within 1e-7 (its proof's margin) of the need its rates have, by
        differences of this test's own IK along scipy's spline (dense_need).
        q̈ has a kink at each knot, where the third derivative of P jumps,
        and its largest value may sit there: the waypoints are evenly spaced
        on an arc, and each piece is differenced on its own polynomial.
        Measured: 9.6e-8 over."""
        arc = [[50.0 * math.cos(-0.3 + 0.2 * k), 50.0 * math.sin(-0.3 + 0.2 * k)] for k in range(8)]
        start, end = math.atan2(arc[0][1], arc[0][0]) + 1.2, math.atan2(arc[-1][1], arc[-1][0]) + 0.9
        c = {"path": {"kind": "spline", "points": arc}, "q_initial": ik(arc[0], start), "q_final": ik(arc[-1], end),
             "timing": "linear", "duration": "auto", "solver": "exact",
             "velocity_limits": [2.0, 3.0, 2.5], "acceleration_limits": [8.0, 12.0, 10.0]}
        rc, res, err = plan(c)
        self.assertEqual(rc, 0, err)
        self.assertIn("swept_rates", res["check_names"])
        need = dense_need(c, res["a6"])
        print(f"spline: T {res['duration']:.12g}, dense {need:.12g} ({res['duration'] / need - 1:.3g} over)")
        self.assertGreaterEqual(res["duration"], need)
        self.assertLess(res["duration"], need * (1 + 1e-7 + 1e-9))
        rc, slow, _ = plan(dict(c, duration=0.99 * res["duration"]))
        self.assertEqual(rc, 1)
        self.assertTrue(slow["flags"] & (32 | 64))

if __name__ == "__main__":
    unittest.main(argv=sys.argv[:1], verbosity=2)
