#!/usr/bin/env python3
"""Asks a running selfmotiond for one plan over LCM, with the Python types
of an installed selfmotion: the same request as ../cpp/plan_over_lcm.cpp
(and ../request.json; the install test holds the three to one plan), the
same printout.

    PYTHONPATH=PREFIX/lib/python3.X/site-packages python3 plan_over_lcm.py [LCM_URL]

(no PYTHONPATH when selfmotion was installed into this Python's own prefix).
Exit code: 0 a plan (ok or infeasible), 1 an error reply, 2 no reply."""
import sys
import time

import lcm
from selfmotion import joint_trajectory_t, obstacle_set_t, obstacle_t, path_request_t, point2_t


def point(x, y):
    p = point2_t()
    p.x, p.y = float(x), float(y)
    return p


def obstacles(utime):
    circle = obstacle_t()
    circle.kind, circle.center, circle.radius = obstacle_t.CIRCLE, point(17.5, 1.0), 3.9
    box = obstacle_t()
    box.kind = obstacle_t.CONVEX_POLYGON
    box.vertices = [point(34, -43), point(43, -42), point(42, -34), point(35, -35)]
    box.num_vertices = len(box.vertices)
    s = obstacle_set_t()
    s.utime = utime
    s.obstacles = [circle, box]
    s.num_obstacles = len(s.obstacles)
    return s


def request(request_id):
    """A field left at zero takes the daemon's default."""
    r = path_request_t()
    r.utime = int(time.time() * 1e6)
    r.request_id = request_id
    r.name = "example"
    r.link_length = [30.0, 30.0, 20.0]
    r.q_initial = [-1.6551, 2.3765, -0.717367]
    r.q_final = [-1.06, 1.6252, -0.56002]
    r.control_points = [point(*p) for p in ((40, -10), (70, 50), (20, 50), (20, -10), (38, 54), (60, -10))]
    r.num_control_points = len(r.control_points)
    r.num_samples = 51
    r.solver = path_request_t.SOLVER_GA_NLOPT
    r.seed = 11
    return r


def main():
    lc = lcm.LCM(sys.argv[1]) if len(sys.argv) > 1 else lcm.LCM()
    request_id = int(time.time() * 1e6)  # ours among other clients' ids
    replies, undecoded = [], []

    def on_reply(channel, data):
        try:
            m = joint_trajectory_t.decode(data)
        except Exception as e:  # another version's reply, or junk: named once, then only counted
            if not undecoded:
                print("plan_over_lcm: %s: a message that does not decode (%r), ignored" % (channel, e),
                      file=sys.stderr)
            undecoded.append(channel)
            return
        if m.request_id == request_id and m.status != joint_trajectory_t.STATUS_BUSY:
            replies.append(m)

    lc.subscribe("SELFMOTION_TRAJECTORY", on_reply)
    set_bytes = obstacles(int(time.time() * 1e6)).encode()
    req_bytes = request(request_id).encode()  # the same bytes on a resend
    for _ in range(10):
        lc.publish("SELFMOTION_OBSTACLES", set_bytes)
        lc.handle_timeout(50)  # the set first: a request plans against the latest
        lc.publish("SELFMOTION_PATH", req_bytes)
        end = time.monotonic() + 2.0
        while not replies and time.monotonic() < end:
            lc.handle_timeout(100)
        if replies:
            break
    if not replies:
        print("plan_over_lcm: no reply from selfmotiond", file=sys.stderr)
        return 2
    m = replies[0]
    print("request_id %d\nstatus %d\nmessage %s\nobstacles_utime %d" % (m.request_id, m.status, m.message,
                                                                        m.obstacles_utime))
    print("a6 %r\nobjective %r\nevaluations %d\nsamples %d" % (m.a6, m.objective, m.evaluations, m.num_samples))
    print("q_final %r %r %r" % tuple(m.q_final))
    return 0 if m.status <= joint_trajectory_t.STATUS_INFEASIBLE else 1


if __name__ == "__main__":
    sys.exit(main())
