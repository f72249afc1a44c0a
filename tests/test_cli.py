#!/usr/bin/env python3
"""selfmotion-plan end to end: exit codes, result keys, overrides, and bad
requests that must give exit code 2 with a message naming the field."""
import json
import math
import os
import subprocess
import sys
import tempfile
import unittest

import invalid_requests

from sm_build import CASES, PLAN, SRS_CASES
RESULT_KEYS = {"status", "message", "flags", "a6", "objective", "theta_g_initial",
               "theta_g_final", "q_initial", "q_final", "evaluations", "solve_seconds", "samples"}
SAMPLE_KEYS = {"t", "r", "x", "y", "theta_g", "q", "qd", "qdd", "position_error", "flags"}


def case(name):
    with open(os.path.join(CASES, name + ".json")) as f:
        return json.load(f)


def run(request=None, *args, path=None):
    with tempfile.TemporaryDirectory() as tmp:
        if path is None:
            path = os.path.join(tmp, "request.json")
            with open(path, "w") as f:
                f.write(request if isinstance(request, str) else json.dumps(request))
        p = subprocess.run([PLAN, *args, path], capture_output=True, text=True, timeout=120)
    return p.returncode, p.stdout, p.stderr


class SharedCases(unittest.TestCase):
    def test_exit_codes_and_keys(self):
        expect = {"paper-I": 0, "paper-I-obstacles": 0, "paper-II": 0,
                  "paper-II-bad1": 1, "paper-II-bad2": 1}
        for name, code in expect.items():
            rc, out, _ = run(path=os.path.join(CASES, name + ".json"))
            self.assertEqual(rc, code, name)
            res = json.loads(out)
            self.assertTrue(RESULT_KEYS <= res.keys(), name)
            self.assertEqual(res["status"], "ok" if code == 0 else "infeasible")
            self.assertEqual(len(res["samples"]), 201)
            self.assertTrue(SAMPLE_KEYS <= res["samples"][0].keys())
            flags = 0
            for s in res["samples"]:
                flags |= s["flags"]
            self.assertEqual(flags, res["flags"])
            if code == 1:
                self.assertIn("UNREACHABLE", res["message"])
                bad = [s for s in res["samples"] if s["flags"] & 1]
                self.assertTrue(all(s["qd"][0] is None for s in bad))

    def test_overrides(self):
        path = os.path.join(CASES, "paper-I-obstacles.json")
        rc, out, _ = run(None, "--samples", "51", "--seed", "7", "--compact", path=path)
        self.assertEqual(rc, 0)
        res = json.loads(out)
        self.assertEqual(len(res["samples"]), 51)
        rc2, out2, _ = run(None, "--samples", "51", "--seed", "7", path=path)
        self.assertEqual(json.loads(out2)["a6"], res["a6"])
        rc3, out3, _ = run(None, "--samples", "51", "--seed", "8", path=path)
        self.assertNotEqual(json.loads(out3)["a6"], res["a6"])
        for args in (["--solver", "nope"], ["--seed", "-3"], ["--samples", "1"], ["--frobnicate"]):
            rc, _, err = run(None, *args, path=path)
            self.assertEqual(rc, 2, args)

    def test_deadline(self):
        """deadline_ms cuts a long search short: a feasible best is ok with
        deadline_reached, an infeasible one exit code 4, "timeout"; one that
        does not come leaves deadline_reached false."""
        slow = dict(case("paper-I-obstacles"), num_samples=2001, solver="ga",
                    joint_limits={"min": [-100] * 3, "max": [100] * 3}, deadline_ms=50)
        slow.setdefault("ga", {}).update(generations=1000, seed=11)  # its first candidate is feasible
        rc, out, _ = run(slow, "--compact")
        res = json.loads(out)
        self.assertEqual((rc, res["status"], res["deadline_reached"]), (0, "ok", True))
        self.assertLess(res["evaluations"], 20 * 1000)
        bad = dict(case("paper-II-bad1"), num_samples=2001, deadline_ms=20)
        bad.setdefault("ga", {})["generations"] = 1000
        rc, out, _ = run(bad, "--compact")
        res = json.loads(out)
        self.assertEqual((rc, res["status"], res["deadline_reached"]), (4, "timeout", True))
        self.assertTrue(res["message"].startswith("deadline: reached after"))
        self.assertTrue(any(s["flags"] for s in res["samples"]))
        rc, out, _ = run(dict(case("paper-I"), deadline_ms=600000), "--compact")
        self.assertEqual((rc, json.loads(out)["deadline_reached"]), (0, False))

    def test_stdin(self):
        with open(os.path.join(CASES, "paper-I.json")) as f:
            p = subprocess.run([PLAN, "-"], stdin=f, capture_output=True, text=True, timeout=60)
        self.assertEqual(p.returncode, 0)
        self.assertEqual(json.loads(p.stdout)["status"], "ok")

    def test_a_request_of_several_megabytes_is_read_whole(self):
        """Its name comes last, after 3 MiB of spaces: a reader that stops
        early would lose it, or fail on the cut JSON."""
        req = case("paper-I")
        req.pop("name", None)
        text = json.dumps(req)[:-1] + "," + " " * (3 << 20) + '"name": "at the end"}'
        rc, out, err = run(text, "--compact", "--samples", "21")
        self.assertEqual(rc, 0, err)
        self.assertEqual(json.loads(out)["name"], "at the end")


class BadRequests(unittest.TestCase):
    def expect_invalid(self, request, field):
        rc, out, err = run(request)
        self.assertEqual(rc, 2, (field, out, err))
        res = json.loads(out)
        self.assertEqual(res["status"], "invalid")
        self.assertIn(field, res["message"])
        self.assertIn(field, err)

    def test_missing_keys(self):
        for key in ("q_initial", "q_final", "control_points"):
            r = case("paper-I")
            del r[key]
            self.expect_invalid(r, key + ": missing")

    def test_unknown_key(self):
        r = case("paper-I")
        r["q_inital"] = [0, 0, 0]
        self.expect_invalid(r, "q_inital: unknown key")
        r = case("paper-I")
        r["ga"] = {"populaton": 10}
        self.expect_invalid(r, "ga.populaton: unknown key")

    def test_not_finite(self):
        text = json.dumps(case("paper-I")).replace("-1.6551", "NaN", 1)
        self.expect_invalid(text, "not valid JSON")
        text = json.dumps(case("paper-I")).replace("-1.6551", "1e999", 1)
        self.expect_invalid(text, "q_initial")

    def test_wrong_types(self):
        r = case("paper-I")
        r["links"] = "thirty"
        self.expect_invalid(r, "links")
        r = case("paper-I")
        r["num_samples"] = 20.5
        self.expect_invalid(r, "num_samples")
        r = case("paper-I")
        r["q_final"] = [1, 2]
        self.expect_invalid(r, "q_final")
        r = case("paper-I")
        r["control_points"][2] = [1, "x"]
        self.expect_invalid(r, "control_points[2][1]")

    def test_duplicate_key(self):
        text = json.dumps(case("paper-I"))[:-1] + ', "num_samples": 201, "num_samples": "lots"}'
        self.expect_invalid(text, "num_samples: given twice")

    def test_bad_obstacle_kind(self):
        r = case("paper-I")
        r["obstacles"] = [{"kind": "square", "center": [0, 0]}]
        self.expect_invalid(r, "obstacles[0].kind")

    def test_checks_and_rate_limits(self):
        r = case("paper-I")
        r["swept_checks"] = "yes"
        self.expect_invalid(r, "swept_checks")
        r = case("paper-I")
        r["acceleration_limits"] = [1, 1]
        self.expect_invalid(r, "acceleration_limits")
        for swept, names in ((True, "samples|swept|velocity|swept_rates"), (False, "samples|velocity")):
            r = case("paper-I")
            r["swept_checks"] = swept
            r["velocity_limits"] = [100, 100, 100]
            rc, out, _ = run(json.dumps(r))
            res = json.loads(out)
            self.assertEqual((rc, res["check_names"]), (0, names))

    def test_shortest_duration_needs_a_bounded_motion(self):
        """Two samples, both reachable, and between them the path bulges out
        of reach: the samples alone pass, but no duration can be proven, so
        duration "auto" makes the plan infeasible and says why."""
        r = {"control_points": [[60, 0], [160, 40], [0, 60]], "num_samples": 2, "swept_checks": False,
             "q_initial": [-0.9547279, 1.622379, -0.367651], "q_final": [0.6355722, 1.6471117, -0.4826839],
             "solver": "fixed", "a6": 0, "velocity_limits": [2, 2, 2]}
        rc, out, _ = run(json.dumps(dict(r, duration=1.0)))
        self.assertEqual((rc, json.loads(out)["status"]), (0, "ok"))
        rc, out, _ = run(json.dumps(dict(r, duration="auto")))
        res = json.loads(out)
        self.assertEqual((rc, res["status"]), (1, "infeasible"))
        self.assertTrue(res["message"].startswith("duration: no shortest duration is proven"), res["message"])
        self.assertIn("singular pose (|s2| below 1e-06)", res["message"])  # the arm's own guard

    def test_repair(self):
        r = case("paper-II-bad2")
        r["repair"] = "yes"
        self.expect_invalid(r, "repair")
        rc, out, _ = run(json.dumps(case("paper-II-bad2")))
        res = json.loads(out)
        self.assertEqual((rc, res["repaired"], res["repair"]), (1, False, "none"))
        r["repair"] = True
        rc, out, _ = run(json.dumps(r))
        res = json.loads(out)
        self.assertEqual((rc, res["status"], res["repaired"], res["repair"]), (0, "ok", True, "labels"))
        self.assertEqual((res["pre_samples"], res["post_samples"]), ([], []))
        self.assertIn("q_final[2]", res["message"])

    def test_fixed_solver(self):
        """solver "fixed" plans the given a6 as is: theta_g is docs/method.md §4's
        polynomial at every sample, the objective its arc length (summed
        here on a dense grid), and a6 = +-75 are the paper's larger
        envelopes; exact's optimum given back as fixed is exact's plan."""
        base = case("paper-I")
        theta_i, theta_f = sum(base["q_initial"]), sum(base["q_final"])
        d = theta_f - theta_i
        for a6 in (75.0, -75.0):
            rc, out, _ = run(None, "--a6", repr(a6), path=os.path.join(CASES, "paper-I.json"))
            res = json.loads(out)
            self.assertEqual((rc, res["solver"], res["a6"], res["evaluations"]), (0, "fixed", a6, 1))
            a5 = -3 * a6 + 6 * d
            a4 = (-9 * a6 - 5 * a5) / 2
            a3 = d - a6 - a5 - a4
            theta = lambda r: a6 * r**6 + a5 * r**5 + a4 * r**4 + a3 * r**3 + theta_i
            for s in res["samples"]:
                self.assertAlmostEqual(s["theta_g"], theta(s["r"]), delta=1e-12)
            n = 20000
            arc = sum(math.hypot(1.0 / n, theta((k + 1) / n) - theta(k / n)) for k in range(n))
            self.assertAlmostEqual(res["objective"], arc, delta=1e-6)
            self.assertAlmostEqual(res["objective"], 2.6504, delta=1e-4)  # docs/method.md §12, the paper's figures
        r = case("paper-I-obstacles")
        r["solver"] = "exact"
        rc, out, _ = run(json.dumps(r))
        exact = json.loads(out)
        r["solver"], r["a6"] = "fixed", exact["a6"]
        rc2, out, _ = run(json.dumps(r))
        fixed = json.loads(out)
        self.assertEqual((rc, rc2), (0, 0))
        self.assertEqual(fixed["samples"], exact["samples"])
        self.assertEqual(fixed["objective"], exact["objective"])
        rc, out, _ = run(None, "--a6", "0", path=os.path.join(CASES, "paper-I-obstacles.json"))
        res = json.loads(out)
        self.assertEqual((rc, res["status"]), (1, "infeasible"))  # docs/method.md §12: a6 = 0 collides
        self.assertIn("a6 = 0 is infeasible", res["message"])
        self.assertIn("COLLISION", res["flag_names"])

    def test_fixed_solver_errors(self):
        r = case("paper-I")
        r["solver"] = "fixed"
        self.expect_invalid(r, "a6: required")
        r["a6"] = "big"
        self.expect_invalid(r, "a6")
        path = os.path.join(CASES, "paper-I.json")
        for args, field in ((("--solver", "fixed"), "--solver fixed"), (("--solver", "ga", "--a6", "1"), "--a6"),
                            (("--a6", "x"), "--a6")):
            rc, _, err = run(None, *args, path=path)
            self.assertEqual(rc, 2, args)
            self.assertIn(field, err)

    def test_invalid_values(self):
        """Each request of invalid_requests (one bad value, shared with the
        LCM test): exit 2, the message starts with the field and holds the
        limit where docs/input-limits.md lists one."""
        for base, change, field, _, limit in invalid_requests.INVALID:
            if field is None:
                continue
            r = case(base)
            change(r)
            rc, out, err = run(r)
            self.assertEqual(rc, 2, (field, out))
            msg = json.loads(out)["message"]
            self.assertTrue(msg.startswith(field), (field, msg))
            self.assertIn(field, err)
            if limit:
                self.assertIn(limit, msg, field)

    def test_joint_limits_flag_exactly_the_samples_outside(self):
        """As test_trajectory's test_joint_limits, through the JSON: a limit
        0.05 below q1's highest value flags the samples above it, no
        other, and only JOINT_LIMIT."""
        r = case("paper-I")
        r.update(solver="fixed", a6=40.0, swept_checks=False)
        rc, out, _ = run(r, "--compact")
        self.assertEqual(rc, 0)
        free = json.loads(out)["samples"]
        top = max(s["q"][0] for s in free)
        r["joint_limits"] = {"min": [-10, -10, -10], "max": [top - 0.05, 10, 10]}
        rc, out, _ = run(r, "--compact")
        self.assertEqual(rc, 1)
        res = json.loads(out)
        outside = [s["q"][0] > top - 0.05 for s in free]
        self.assertEqual([s["flags"] for s in res["samples"]], [4 if o else 0 for o in outside])
        self.assertEqual(res["violations"], sum(outside))
        self.assertGreater(sum(outside), 0)
        self.assertIn("joint_limits", res["check_names"])

    def test_work_bound(self):
        """(100 x 1497 + 300) x 20000 = 3e9 weighted sample evaluations is
        the most a request may ask for; one generation more is refused
        (invalid_requests.py), and so is the same work with an obstacle,
        which doubles the cost of each swept sample."""
        r = case("paper-I")
        r.update(num_samples=20000, ga={"population": 100, "generations": 1497})
        rc, out, err = run(r, "--check")
        self.assertEqual((rc, json.loads(out)["status"]), (0, "ok"), err)
        r["obstacles"] = [{"kind": "circle", "center": [200, 200], "radius": 1}]
        rc, out, err = run(r, "--check")
        self.assertEqual(rc, 2, out)
        self.assertIn("ga.generations: the request would take some 9e+09", json.loads(out)["message"])

    def test_check_plans_nothing(self):
        rc, out, _ = run(None, "--check", path=os.path.join(CASES, "paper-I-obstacles.json"))
        self.assertEqual((rc, json.loads(out)), (0, {"status": "ok", "message": "valid"}))
        r = case("paper-I")
        r["q_final"] = [0, 0, 0]
        rc, out, err = run(r, "--check")
        self.assertEqual((rc, json.loads(out)["status"]), (2, "invalid"))
        self.assertIn("q_final", err)
        # The log replay plans the log's requests as they are: no overrides.
        p = subprocess.run([PLAN, "--lcm-log-in", "a", "--lcm-log-out", "b", "--a6", "1"], capture_output=True,
                           text=True, timeout=60)
        self.assertEqual(p.returncode, 2)
        self.assertIn("usage", p.stderr)

    def test_malformed_and_missing_file(self):
        self.expect_invalid('{"control_points": [[0, 0], ', "not valid JSON")
        self.expect_invalid("[1, 2, 3]", "request")
        rc, out, err = run(None, path="/nonexistent/request.json")
        self.assertEqual(rc, 2)
        self.assertEqual(json.loads(out)["status"], "invalid")


def srs_case(name):
    with open(os.path.join(SRS_CASES, name + ".json")) as f:
        return json.load(f)


class SevenJoint(unittest.TestCase):
    """The iiwa14 cases through the CLI: exit codes, the seven-joint keys,
    determinism, overrides, and bad requests named."""

    def test_cases_keys_and_exit_codes(self):
        for name, code in {"srs-free": 0, "srs-elbow-obstacle": 0, "srs-joint-limit": 1}.items():
            rc, out, err = run(path=os.path.join(SRS_CASES, name + ".json"))
            self.assertEqual(rc, code, err)
            res = json.loads(out)
            self.assertEqual(res["robot"], "iiwa14")
            self.assertTrue({"psi_initial", "psi_final", "q_initial", "q_final", "a6", "objective"} <= res.keys())
            self.assertNotIn("theta_g_initial", res)
            self.assertEqual(len(res["q_final"]), 7)
            for s in res["samples"]:
                self.assertTrue({"z", "orientation", "psi"} <= s.keys())
                self.assertEqual(len(s["q"]), 7)
                self.assertAlmostEqual(sum(v * v for v in s["orientation"]), 1.0, places=12)

    def test_deterministic_and_overrides(self):
        path = os.path.join(SRS_CASES, "srs-elbow-obstacle.json")
        outs = [json.loads(run(None, "--solver", "ga", "--seed", "5", "--samples", "101", path=path)[1])
                for _ in range(2)]
        for res in outs:
            del res["solve_seconds"]
        self.assertEqual(outs[0], outs[1])  # every number read back to the same double
        res = outs[0]
        self.assertEqual(len(res["samples"]), 101)
        rc, out, _ = run(None, "--a6", "-40", path=path)
        self.assertEqual((rc, json.loads(out)["a6"]), (0, -40))

    def test_bad_requests_name_the_field(self):
        def bad(change, field):
            req = srs_case("srs-elbow-obstacle")
            change(req)
            rc, out, err = run(req)
            self.assertEqual(rc, 2, (field, out))
            self.assertTrue(json.loads(out)["message"].startswith(field), (field, out))
        bad(lambda r: r.update(q_initial=r["q_initial"][:6]), "q_initial")
        bad(lambda r: r.update(q_final=r["q_final"] + [0.0]), "q_final")
        bad(lambda r: r.update(robot={"d_bs": 0.36, "d_se": 0.42, "d_ew": 0.4, "d_wf": 0.126, "d_x": 1}), "robot.d_x")
        bad(lambda r: r.update(robot="ur5"), "robot")
        bad(lambda r: r["obstacles"].append({"kind": "box", "center": [0, 0, 1]}), "obstacles[1].half_extents")
        bad(lambda r: r["obstacles"][0].update(radius=1e300), "obstacles[0].radius")
        bad(lambda r: r.update(link_radius=0.1), "link_radius")
        bad(lambda r: r["path"]["control_points"][1].pop(), "path.control_points[1]")


if __name__ == "__main__":
    unittest.main(argv=[sys.argv[0], "-v"])
