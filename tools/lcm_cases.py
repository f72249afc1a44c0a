#!/usr/bin/env python3
"""Send selfmotion requests (in the JSON request format of ../shared/cases)
to a running selfmotiond over LCM and print the replies as a table.

    tools/lcm_cases.py --lcm-url URL CASE.json [CASE.json ...]

Each case's obstacles are published as an obstacle set first, then its path
request.  Importable: the tests use the same conversions."""
import argparse
import json
import math
import os
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "build", "lcmtypes", "python"))

import lcm  # noqa: E402
from selfmotion import (joint_trajectory_t, obstacle_set_t, obstacle_t,  # noqa: E402
                        path_request_t, plan_progress_t, point2_t)

SOLVERS = {"ga": path_request_t.SOLVER_GA, "ga+nlopt": path_request_t.SOLVER_GA_NLOPT,
           "exact": path_request_t.SOLVER_EXACT}
STATUS_NAMES = {0: "ok", 1: "infeasible", 2: "invalid", 3: "busy", 4: "internal"}
# From the generated constants, lowest bit first: FLAG_SWEPT_COLLISION -> SWEPT_COLLISION.
FLAG_NAMES = sorted((v, k[len("FLAG_"):]) for k, v in vars(joint_trajectory_t).items()
                    if k.startswith("FLAG_") and isinstance(v, int))


def point(xy):
    p = point2_t()
    p.x, p.y = float(xy[0]), float(xy[1])
    return p


def obstacles_from_case(case, utime):
    msg = obstacle_set_t()
    msg.utime = utime
    for o in case.get("obstacles", []):
        m = obstacle_t()
        if o["kind"] == "circle":
            m.kind, m.center, m.radius = obstacle_t.CIRCLE, point(o["center"]), float(o["radius"])
        else:
            m.kind = obstacle_t.CONVEX_POLYGON
            m.vertices = [point(v) for v in o["vertices"]]
            m.num_vertices = len(m.vertices)
        msg.obstacles.append(m)
    msg.num_obstacles = len(msg.obstacles)
    return msg


def request_from_case(case, request_id):
    """A path_request_t for a JSON request; absent keys stay 0 (the default)."""
    r = path_request_t()
    r.utime = int(time.time() * 1e6)
    r.request_id = request_id
    r.name = case.get("name", "")
    r.link_length = [float(v) for v in case.get("links", [0, 0, 0])]
    r.link_radius = float(case.get("link_radius", 0))
    r.clearance = float(case.get("clearance", 0))
    if "joint_limits" in case:
        r.has_joint_limits = True
        r.joint_min = [float(v) for v in case["joint_limits"]["min"]]
        r.joint_max = [float(v) for v in case["joint_limits"]["max"]]
    if "velocity_limits" in case:
        r.has_velocity_limits = True
        r.velocity_max = [float(v) for v in case["velocity_limits"]]
    if "acceleration_limits" in case:
        r.has_acceleration_limits = True
        r.acceleration_max = [float(v) for v in case["acceleration_limits"]]
    r.control_points = [point(p) for p in case["control_points"]]
    r.num_control_points = len(r.control_points)
    r.q_initial = [float(v) for v in case["q_initial"]]
    r.q_final = [float(v) for v in case["q_final"]]
    r.pose_tolerance = float(case.get("pose_tolerance", 0))
    r.num_samples = int(case.get("num_samples", 0))
    r.duration = float(case.get("duration", 0))
    ga = case.get("ga", {})
    r.population = int(ga.get("population", 0))
    r.generations = int(ga.get("generations", 0))
    r.selection_rate = float(ga.get("selection_rate", 0))
    r.mutation_rate = float(ga.get("mutation_rate", 0))
    r.a6_min = float(ga.get("a6_min", 0))
    r.a6_max = float(ga.get("a6_max", 0))
    r.seed = int(ga.get("seed", 0))
    # JSON's default solver is ga+nlopt; over LCM 0 means SOLVER_GA.
    r.solver = SOLVERS[case.get("solver", "ga+nlopt")]
    r.scan_resolution = float(case.get("scan_resolution", 0))
    r.feasible_intervals = bool(case.get("feasible_intervals", False))
    r.repair = bool(case.get("repair", False))
    if "swept_checks" in case:
        r.swept_checks = path_request_t.SWEPT_ON if case["swept_checks"] else path_request_t.SWEPT_OFF
    return r


def flag_names(flags):
    return "|".join(n for bit, n in FLAG_NAMES if flags & bit) or "-"


class Client:
    """Publishes requests and collects replies and progress by request_id."""

    def __init__(self, url, prefix=""):
        self.lc = lcm.LCM(url)
        self.prefix = prefix
        self.replies, self.progress = {}, {}
        self.lc.subscribe(prefix + "SELFMOTION_TRAJECTORY", self._on_reply)
        self.lc.subscribe(prefix + "SELFMOTION_PROGRESS", self._on_progress)

    def _on_reply(self, channel, data):
        m = joint_trajectory_t.decode(data)
        self.replies.setdefault(m.request_id, []).append(m)

    def _on_progress(self, channel, data):
        m = plan_progress_t.decode(data)
        self.progress.setdefault(m.request_id, []).append(m)

    def publish(self, channel, msg):
        self.lc.publish(self.prefix + channel, msg.encode())

    def plan(self, case, request_id, timeout=30.0):
        """Sends the case's obstacles and request; returns the reply and the
        seconds from request to reply."""
        self.publish("SELFMOTION_OBSTACLES", obstacles_from_case(case, request_id))
        self.pump(0.05)
        start = time.monotonic()
        self.publish("SELFMOTION_PATH", request_from_case(case, request_id))
        while request_id not in self.replies:
            if time.monotonic() - start > timeout:
                raise TimeoutError("no reply to request %d within %g s" % (request_id, timeout))
            self.lc.handle_timeout(20)
        return self.replies[request_id][0], time.monotonic() - start

    def pump(self, seconds):
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            self.lc.handle_timeout(10)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--lcm-url", default=os.environ.get("LCM_DEFAULT_URL", "udpm://239.255.76.67:7667?ttl=0"))
    ap.add_argument("--channel-prefix", default="")
    ap.add_argument("--timeout", type=float, default=30.0)
    ap.add_argument("cases", nargs="+")
    args = ap.parse_args()
    client = Client(args.lcm_url, args.channel_prefix)
    print(f"{'case':<20} {'status':<11} {'a6':>12} {'objective':>10} {'flags':<12} {'plan ms':>8} {'reply ms':>8}")
    worst = 0
    for i, path in enumerate(args.cases):
        with open(path) as f:
            case = json.load(f)
        m, seconds = client.plan(case, int(time.time()) * 1000 + i, args.timeout)
        name = case.get("name", os.path.basename(path))
        print(f"{name:<20} {STATUS_NAMES.get(m.status, m.status):<11} {m.a6:>12.5f} {m.objective:>10.6f} "
              f"{flag_names(m.flags):<12} {1e3 * m.solve_seconds:>8.2f} {1e3 * seconds:>8.2f}")
        if m.repair or m.status not in (0, 1):
            print(f"  {m.message}")
            worst = 1
    return worst


if __name__ == "__main__":
    sys.exit(main())
