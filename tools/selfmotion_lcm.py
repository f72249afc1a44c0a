"""selfmotion's LCM messages from Python: JSON requests (the format of
cases/ and selfmotion-plan) to messages and back, replies to the
result JSON selfmotion-plan prints, LCM logs read, and a client that
publishes requests and collects replies and progress by request_id.

Used by selfmotion-client, selfmotion-plot (for logs) and the tests.
The generated types (the package selfmotion) are imported as any module
is: an installed prefix's site-packages, or a build's lcmtypes/python,
must be on the path (the launchers in bin/ and in the build tree put them
there; so does CTest).  selfmotion-plan, which validates a case, is
$SELFMOTION_PLAN, else the one on PATH."""
import json
import math
import os
import re
import shutil
import subprocess
import sys
import time

import lcm
try:
    from selfmotion import (arm_path_request_t, arm_trajectory_t, daemon_status_t, joint_trajectory_t,
                            obstacle3_set_t, obstacle3_t, obstacle_set_t, obstacle_t, path_request_t,
                            plan_progress_t, point2_t, point3_t)
except ImportError as e:
    raise ImportError("selfmotion's LCM types are not importable (%s): put an installed prefix's "
                      "site-packages or a build's lcmtypes/python on PYTHONPATH, or run the "
                      "selfmotion-client launcher" % e) from e

DEFAULT_URL = os.environ.get("LCM_DEFAULT_URL", "udpm://239.255.76.67:7667?ttl=0")
PATH, OBSTACLES, TRAJECTORY, PROGRESS, STATUS = (
    "SELFMOTION_PATH", "SELFMOTION_OBSTACLES", "SELFMOTION_TRAJECTORY", "SELFMOTION_PROGRESS",
    "SELFMOTION_STATUS")
# The seven-joint arms' requests, obstacles, replies and progress
# (arm_path_request_t, obstacle3_set_t, arm_trajectory_t, plan_progress_t);
# the heartbeats are shared.
ARM_PATH, ARM_OBSTACLES, ARM_TRAJECTORY, ARM_PROGRESS = (
    "SELFMOTION_ARM_PATH", "SELFMOTION_ARM_OBSTACLES", "SELFMOTION_ARM_TRAJECTORY", "SELFMOTION_ARM_PROGRESS")
ROBOTS = {"iiwa14": arm_path_request_t.ROBOT_IIWA14, "iiwa7": arm_path_request_t.ROBOT_IIWA7,
          "srs": arm_path_request_t.ROBOT_SRS}
ROBOT_NAMES = {v: k for k, v in ROBOTS.items()}

SOLVERS = {"ga": path_request_t.SOLVER_GA, "ga+nlopt": path_request_t.SOLVER_GA_NLOPT,
           "exact": path_request_t.SOLVER_EXACT, "fixed": path_request_t.SOLVER_FIXED}
SOLVER_NAMES = {v: k for k, v in SOLVERS.items()}
TIMINGS = {"rest_to_rest": path_request_t.TIMING_REST_TO_REST, "linear": path_request_t.TIMING_LINEAR}
TIMING_NAMES = {v: k for k, v in TIMINGS.items()}
STATUS_NAMES = {joint_trajectory_t.STATUS_OK: "ok", joint_trajectory_t.STATUS_INFEASIBLE: "infeasible",
                joint_trajectory_t.STATUS_INVALID: "invalid", joint_trajectory_t.STATUS_BUSY: "busy",
                joint_trajectory_t.STATUS_INTERNAL: "internal",
                joint_trajectory_t.STATUS_UNAVAILABLE: "unavailable",
                joint_trajectory_t.STATUS_TIMEOUT: "timeout"}
GOAL_NAMES = {joint_trajectory_t.GOAL_REACHED: "reached", joint_trajectory_t.GOAL_WRAPPED: "wrapped",
              joint_trajectory_t.GOAL_OTHER_BRANCH: "other_branch"}
REPAIR_NAMES = {joint_trajectory_t.REPAIR_NONE: "none", joint_trajectory_t.REPAIR_LABELS: "labels",
                joint_trajectory_t.REPAIR_SELF_MOTION: "self_motion",
                joint_trajectory_t.REPAIR_OTHER_BRANCH: "other_branch"}


def _bit_names(prefix):
    """The generated constants PREFIX_NAME = bit, lowest bit first."""
    return sorted((v, k[len(prefix):]) for k, v in vars(joint_trajectory_t).items()
                  if k.startswith(prefix) and isinstance(v, int))


FLAG_NAMES = _bit_names("FLAG_")   # [(1, "UNREACHABLE"), (2, "COLLISION"), ...]
CHECK_NAMES = [(bit, name.lower()) for bit, name in _bit_names("CHECK_")]

# selfmotion-plan's exit codes, and the client's for a plan it never got.
EXIT_NO_REPLY = 4
# as selfmotion-plan's: a timeout (the request's deadline came with no
# feasible plan) is no plan, like no reply
EXIT_CODES = {"ok": 0, "infeasible": 1, "invalid": 2, "internal": 3, "timeout": EXIT_NO_REPLY}


def flag_names(flags, names=FLAG_NAMES):
    """As selfmotion-plan writes them: "UNREACHABLE|COLLISION", "" for none."""
    return "|".join(n for bit, n in names if flags & bit)


def safe_name(name):
    """A plan's name as a file name: no directories, nothing hidden."""
    return re.sub(r"[^A-Za-z0-9._+-]", "_", name).lstrip(".") or "plan"


# ---- JSON requests -> messages ----

def plan_program():
    """The selfmotion-plan to run: $SELFMOTION_PLAN, else PATH's."""
    plan = os.environ.get("SELFMOTION_PLAN") or shutil.which("selfmotion-plan")
    if not plan:
        raise RuntimeError("selfmotion-plan not found: set SELFMOTION_PLAN or put a prefix's bin/ on PATH")
    return plan


def check_case(case):
    """selfmotion-plan's own strict reading and validation of a request (no
    planning): None when valid, else its message, which names the field.
    The conversions below assume a case that passed."""
    p = subprocess.run([plan_program(), "--check", "-"], input=json.dumps(case), capture_output=True, text=True,
                       timeout=60)
    if p.returncode == 0:
        return None
    try:
        return json.loads(p.stdout)["message"]
    except (ValueError, KeyError):
        return p.stderr.strip() or "selfmotion-plan --check failed (exit %d)" % p.returncode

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


def _limits(case, r):
    """The rate limits and, if given, the joint limits (both request types
    name them alike); True when the joint limits are given."""
    if "velocity_limits" in case:
        r.has_velocity_limits = True
        r.velocity_max = [float(v) for v in case["velocity_limits"]]
    if "acceleration_limits" in case:
        r.has_acceleration_limits = True
        r.acceleration_max = [float(v) for v in case["acceleration_limits"]]
    if "joint_limits" not in case:
        return False
    r.joint_min = [float(v) for v in case["joint_limits"]["min"]]
    r.joint_max = [float(v) for v in case["joint_limits"]["max"]]
    return True


def request_from_case(case, request_id):
    """A path_request_t for a JSON request; absent keys stay 0 (the default)."""
    r = path_request_t()
    r.utime = int(time.time() * 1e6)
    r.request_id = request_id
    r.name = case.get("name", "")
    r.link_length = [float(v) for v in case.get("links", [0, 0, 0])]
    r.link_radius = float(case.get("link_radius", 0))
    r.clearance = float(case.get("clearance", 0))
    r.has_joint_limits = _limits(case, r)
    path = case.get("path", {"kind": "bezier", "control_points": case.get("control_points")})
    if path.get("kind") == "spline":
        r.path_kind = path_request_t.PATH_SPLINE
        r.waypoints = [point(p) for p in path["points"]]
        r.num_waypoints = len(r.waypoints)
    else:
        r.control_points = [point(p) for p in path["control_points"]]
        r.num_control_points = len(r.control_points)
    r.q_initial = [float(v) for v in case["q_initial"]]
    r.q_final = [float(v) for v in case["q_final"]]
    _shared_fields(case, r)
    return r


def is_arm(case):
    """Whether a JSON request is for a seven-joint arm ("robot" other than planar3r)."""
    return case.get("robot", "planar3r") != "planar3r"


def point3(xyz):
    p = point3_t()
    p.x, p.y, p.z = (float(v) for v in xyz)
    return p


def arm_obstacles_from_case(case, utime):
    msg = obstacle3_set_t()
    msg.utime = utime
    for o in case.get("obstacles", []):
        m = obstacle3_t()
        m.kind = {"sphere": obstacle3_t.SPHERE, "box": obstacle3_t.BOX, "hull": obstacle3_t.HULL}[o["kind"]]
        if o["kind"] == "hull":
            m.vertices = [point3(v) for v in o["vertices"]]
            m.num_vertices = len(m.vertices)
        else:
            m.center = point3(o["center"])
        if o["kind"] == "sphere":
            m.radius = float(o["radius"])
        if o["kind"] == "box":
            m.half_extents = point3(o["half_extents"])
            m.rpy = [float(v) for v in o.get("rpy", [0, 0, 0])]
        msg.obstacles.append(m)
    msg.num_obstacles = len(msg.obstacles)
    return msg


def _shared_fields(case, r):
    """The fields path_request_t and arm_path_request_t share, from a case."""
    r.pose_tolerance = float(case.get("pose_tolerance", 0))
    r.num_samples = int(case.get("num_samples", 0))
    if case.get("duration") == "auto":
        r.duration_auto = True
    else:
        r.duration = float(case.get("duration", 0))
    r.timing = TIMINGS[case.get("timing", "rest_to_rest")]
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
    r.a6 = float(case.get("a6", 0))
    r.scan_resolution = float(case.get("scan_resolution", 0))
    r.feasible_intervals = bool(case.get("feasible_intervals", False))
    r.repair = bool(case.get("repair", False))
    r.deadline_ms = int(case.get("deadline_ms", 0))
    if "swept_checks" in case:
        r.swept_checks = path_request_t.SWEPT_ON if case["swept_checks"] else path_request_t.SWEPT_OFF


def arm_request_from_case(case, request_id):
    """An arm_path_request_t for a seven-joint arm's JSON request; absent
    keys stay 0 (the default; the robot's own joint limits)."""
    r = arm_path_request_t()
    r.utime = int(time.time() * 1e6)
    r.request_id = request_id
    r.name = case.get("name", "")
    robot = case["robot"]
    if isinstance(robot, dict):
        r.robot = arm_path_request_t.ROBOT_SRS
        r.link_length = [float(robot[k]) for k in ("d_bs", "d_se", "d_ew", "d_wf")]
    else:
        r.robot = ROBOTS[robot]
    r.link_radius = [float(v) for v in case.get("link_radii", [0, 0, 0, 0])]
    r.clearance = float(case.get("clearance", 0))
    n = r.num_joints = 7
    r.joint_min = r.joint_max = r.velocity_max = r.acceleration_max = [0.0] * n
    if _limits(case, r):
        r.joint_limits = arm_path_request_t.JOINT_LIMITS_GIVEN
    path = case.get("path", {"kind": "bezier", "control_points": case.get("control_points")})
    spline = path.get("kind") == "spline"
    r.path_kind = arm_path_request_t.PATH_SPLINE if spline else arm_path_request_t.PATH_BEZIER
    r.points = [point3(p) for p in path["points" if spline else "control_points"]]
    r.num_points = len(r.points)
    r.q_initial = [float(v) for v in case["q_initial"]]
    r.q_final = [float(v) for v in case["q_final"]]
    _shared_fields(case, r)
    return r


def messages_for(case, request_id, set_utime):
    """The channels and messages of a JSON request of either arm: (path
    channel, request, obstacles channel, obstacle set)."""
    if is_arm(case):
        return (ARM_PATH, arm_request_from_case(case, request_id), ARM_OBSTACLES,
                arm_obstacles_from_case(case, set_utime))
    return PATH, request_from_case(case, request_id), OBSTACLES, obstacles_from_case(case, set_utime)


# ---- messages -> JSON ----

def _number(v):
    """JSON has no NaN: selfmotion-plan writes null."""
    return None if isinstance(v, float) and not math.isfinite(v) else v


def _sample(s):
    if hasattr(s, "psi"):  # an arm_sample_t
        out = {"t": s.t, "r": s.r, "x": s.position.x, "y": s.position.y, "z": s.position.z,
               "orientation": list(s.orientation), "psi": s.psi}
    else:
        out = {"t": s.t, "r": s.r, "x": s.position.x, "y": s.position.y, "theta_g": s.theta_g}
    out.update({"q": [_number(v) for v in s.q], "qd": [_number(v) for v in s.qd],
                "qdd": [_number(v) for v in s.qdd], "position_error": _number(s.position_error),
                "flags": s.flags})
    return out


def result_from_reply(m, name=""):
    """A joint_trajectory_t or arm_trajectory_t as the JSON selfmotion-plan
    prints for the same request: the same keys in the same order, the same
    numbers."""
    out = {"name": name} if name else {}
    out["status"] = STATUS_NAMES.get(m.status, str(m.status))
    out["message"] = m.message
    if m.num_samples == 0:
        return out
    out.update({"flags": m.flags, "flag_names": flag_names(m.flags), "checks": m.checks,
                "check_names": flag_names(m.checks, CHECK_NAMES), "violations": m.violations,
                "a6": m.a6, "objective": m.objective})
    if hasattr(m, "psi_initial"):
        out.update({"robot": ROBOT_NAMES.get(m.robot, str(m.robot)), "psi_initial": m.psi_initial,
                    "psi_final": m.psi_final})
    else:
        out.update({"theta_g_initial": m.theta_g_initial, "theta_g_final": m.theta_g_final})
    out.update({"q_initial": list(m.q_initial),
                "q_final": list(m.q_final), "goal": GOAL_NAMES.get(m.goal, str(m.goal)),
                "solver": SOLVER_NAMES.get(m.solver, str(m.solver)), "evaluations": m.evaluations,
                "deadline_reached": bool(m.deadline_reached), "solve_seconds": m.solve_seconds, "duration": m.duration,
                "timing": TIMING_NAMES.get(m.timing, str(m.timing))})
    if m.duration_joint >= 0:
        out["duration_binding"] = {"joint": m.duration_joint,
                                   "limit": "acceleration" if m.duration_limit == joint_trajectory_t.FLAG_ACCEL_LIMIT
                                   else "velocity"}
    if m.interval_resolution > 0:
        out["feasible_intervals"] = [[i.lo, i.hi] for i in m.feasible_intervals]
        out["interval_resolution"] = m.interval_resolution
        out["intervals_truncated"] = bool(m.intervals_truncated)
    out["repaired"] = bool(m.repaired)
    out["repair"] = REPAIR_NAMES.get(m.repair, str(m.repair))
    for part in ("pre_samples", "samples", "post_samples"):
        out[part] = [_sample(s) for s in getattr(m, part)]
    return out


def case_from_messages(req, obstacles):
    """The geometry of a logged request (links, path, obstacles, rate
    limits) as a JSON request, enough to draw it: link lengths 0 are the
    default."""
    links = list(req.link_length) if any(req.link_length) else [30.0, 30.0, 20.0]
    case = {"name": req.name, "links": links,
            "control_points": [[p.x, p.y] for p in req.control_points],
            "q_initial": list(req.q_initial), "q_final": list(req.q_final),
            "link_radius": req.link_radius, "clearance": req.clearance, "obstacles": []}
    if req.path_kind == path_request_t.PATH_SPLINE:
        del case["control_points"]
        case["path"] = {"kind": "spline", "points": [[p.x, p.y] for p in req.waypoints]}
    if req.has_velocity_limits:
        case["velocity_limits"] = list(req.velocity_max)
    if req.has_acceleration_limits:
        case["acceleration_limits"] = list(req.acceleration_max)
    for o in (obstacles.obstacles if obstacles else []):
        if o.kind == obstacle_t.CIRCLE:
            case["obstacles"].append({"kind": "circle", "center": [o.center.x, o.center.y],
                                      "radius": o.radius})
        else:
            case["obstacles"].append({"kind": "polygon", "vertices": [[v.x, v.y] for v in o.vertices]})
    return case


def _events(paths):
    """The events of the logs merged in time order (ties: the order given,
    so requests logged in one file come before a replay's replies)."""
    events = []
    for k, path in enumerate(paths):
        for n, event in enumerate(lcm.EventLog(path, "r")):
            events.append((event.timestamp, k, n, event.channel, event.data))
    events.sort(key=lambda e: e[:3])
    return [(channel, data) for _, _, _, channel, data in events]


def arm_case_from_messages(req, obstacles):
    """A logged arm_path_request_t's geometry as a JSON request, enough to
    draw it (the robot, path, poses, capsules, limits and obstacles)."""
    robot = ROBOT_NAMES.get(req.robot, "srs")
    if req.robot == arm_path_request_t.ROBOT_SRS:
        robot = dict(zip(("d_bs", "d_se", "d_ew", "d_wf"), req.link_length))
    points = [[p.x, p.y, p.z] for p in req.points]
    spline = req.path_kind == arm_path_request_t.PATH_SPLINE
    case = {"name": req.name, "robot": robot,
            "path": {"kind": "spline", "points": points} if spline else {"kind": "bezier", "control_points": points},
            "q_initial": list(req.q_initial), "q_final": list(req.q_final), "clearance": req.clearance,
            "obstacles": []}
    if any(req.link_radius):
        case["link_radii"] = list(req.link_radius)
    if req.joint_limits == arm_path_request_t.JOINT_LIMITS_GIVEN:
        case["joint_limits"] = {"min": list(req.joint_min), "max": list(req.joint_max)}
    if req.has_velocity_limits:
        case["velocity_limits"] = list(req.velocity_max)
    if req.has_acceleration_limits:
        case["acceleration_limits"] = list(req.acceleration_max)
    for o in (obstacles.obstacles if obstacles else []):
        p3 = lambda p: [p.x, p.y, p.z]  # noqa: E731
        if o.kind == obstacle3_t.SPHERE:
            case["obstacles"].append({"kind": "sphere", "center": p3(o.center), "radius": o.radius})
        elif o.kind == obstacle3_t.BOX:
            case["obstacles"].append({"kind": "box", "center": p3(o.center), "half_extents": p3(o.half_extents),
                                      "rpy": list(o.rpy)})
        else:
            case["obstacles"].append({"kind": "hull", "vertices": [p3(v) for v in o.vertices]})
    return case


# ---- what does not decode ----

TYPES = (arm_path_request_t, arm_trajectory_t, daemon_status_t, joint_trajectory_t, obstacle3_set_t,
         obstacle_set_t, path_request_t, plan_progress_t)
OWN_FINGERPRINTS = {t._get_packed_fingerprint() for t in TYPES}


def other_version_heartbeat(data):
    """The version named by a heartbeat of another version's daemon, else
    None: read as the daemon reads it (docs/daemon.md, Versions), by the
    two fields every daemon_status_t begins with, utime and version (a
    string of 1 to 63 printable characters), after a fingerprint that is
    none of this version's types."""
    if len(data) < 20 or bytes(data[:8]) in OWN_FINGERPRINTS:
        return None
    n = int.from_bytes(data[16:20], "big", signed=True)
    if not 1 <= n <= 64 or len(data) < 20 + n or data[19 + n] != 0:
        return None
    text = bytes(data[20:19 + n])
    return text.decode("ascii") if all(0x20 <= b <= 0x7e for b in text) else None


def describe_undecoded(channel, message_type, data, error):
    """What a message that did not decode as message_type most likely is."""
    name = "selfmotion." + message_type.__name__
    version = other_version_heartbeat(data) if message_type is daemon_status_t else None
    if version is not None:
        return "%s: a heartbeat of a selfmotion %s daemon (another version's daemon_status_t)" % (channel, version)
    if len(data) >= 8 and bytes(data[:8]) not in OWN_FINGERPRINTS:
        return "%s: %d bytes of fingerprint %s, not %s of this version (%s): another version's, or junk" % (
            channel, len(data), bytes(data[:8]).hex(), name, message_type._get_packed_fingerprint().hex())
    return "%s: %d bytes that do not decode as %s (%s)" % (channel, len(data), name, error or "too short")


class Undecoded:
    """Messages that did not decode, counted by channel.  The first on each
    channel is named (on stderr, by default), the rest only counted: a bus
    carrying another version's types, or junk, is told once, and whoever
    listens goes on.  A heartbeat of another version's daemon is a kind of
    its own, named the first time whatever else came on its channel: it
    says a rolling upgrade is under way."""

    def __init__(self, program=None, say=None):
        self.program = program or os.path.basename(sys.argv[0] or "selfmotion")
        self.say = say or (lambda text: print(text, file=sys.stderr, flush=True))
        self.counts, self.named = {}, set()

    def note(self, channel, message_type, data, error=None):
        self.counts[channel] = self.counts.get(channel, 0) + 1
        heartbeat = message_type is daemon_status_t and other_version_heartbeat(data) is not None
        kind = (channel, heartbeat)
        if kind not in self.named:
            self.named.add(kind)
            self.say("%s: %s; ignored, and any more like it on the channel only counted" % (
                self.program, describe_undecoded(channel, message_type, data, error)))

    def decode(self, channel, message_type, data):
        """The message, or None (noted) when it does not decode."""
        try:
            return message_type.decode(data)
        except Exception as e:  # a generated decoder's ValueError, struct.error, UnicodeDecodeError...
            self.note(channel, message_type, data, "%s: %s" % (type(e).__name__, e))
            return None

    @property
    def total(self):
        return sum(self.counts.values())


# Each family's channels (request, obstacles, reply) and types, and how a
# logged request becomes a case.
FAMILIES = ((PATH, OBSTACLES, TRAJECTORY, path_request_t, obstacle_set_t, joint_trajectory_t, case_from_messages),
            (ARM_PATH, ARM_OBSTACLES, ARM_TRAJECTORY, arm_path_request_t, obstacle3_set_t, arm_trajectory_t,
             arm_case_from_messages))


def read_log(paths, prefix="", undecoded=None):
    """The plans in one or more LCM logs, in time order, as (result, case)
    pairs: the result as selfmotion-plan's JSON (plus its request_id), the
    case (or None) from the request it answers.  Both families' channels
    are read, each with its own requests and obstacle sets.

    A reply answers the latest request before it with its request_id.  Of
    the replies to one request only the first is kept whose obstacles_utime
    is the set that was current when the request was sent, the one its
    client waited for; the others are copies for retries, or plans against
    a set the daemon had when it should have had another (after a restart,
    say).  Without that set in the log, the first reply is kept.  Messages
    that do not decode are skipped, counted in undecoded (an Undecoded: by
    default one that names the first on each channel on stderr)."""
    undecoded = undecoded if undecoded is not None else Undecoded()
    channels = {}
    for family, (path, obstacles, trajectory, *types) in enumerate(FAMILIES):
        for kind, name in enumerate((path, obstacles, trajectory)):
            channels[prefix + name] = (family, kind)
    sets, current, requests, out = {}, [None, None], {}, []
    for channel, data in _events(paths):
        if channel not in channels:
            continue
        family, kind = channels[channel]
        request_type, set_type, reply_type, to_case = FAMILIES[family][3:]
        m = undecoded.decode(channel, (request_type, set_type, reply_type)[kind], data)
        if m is None:
            continue
        if kind == 0:
            requests[family, m.request_id] = {"msg": m, "set": current[family], "answered": False}
        elif kind == 1:
            current[family] = m
            sets[family, m.utime] = m
        else:
            req = requests.get((family, m.request_id))
            if req is None:
                requests[family, m.request_id] = req = {"msg": None, "set": None, "answered": False}
            expected = req["set"].utime if req["set"] is not None else m.obstacles_utime
            unplanned = m.status in (joint_trajectory_t.STATUS_BUSY, joint_trajectory_t.STATUS_UNAVAILABLE)
            if req["answered"] or unplanned or m.obstacles_utime != expected:
                continue
            req["answered"] = True
            r = req["msg"]
            case = to_case(r, sets.get((family, m.obstacles_utime))) if r else None
            result = result_from_reply(m, r.name if r and r.name else "request-%d" % m.request_id)
            result["request_id"] = m.request_id
            out.append((result, case))
    return out


# ---- the client's side ----

REPLY_QUEUE = 4096


class Client:
    """Publishes requests and collects replies and progress by request_id.
    What does not decode on its channels (another version's messages,
    junk) is counted in undecoded, the first on each channel named."""

    def __init__(self, url=DEFAULT_URL, prefix="", undecoded=None):
        self.lc = lcm.LCM(url)
        self.prefix = prefix
        self.replies, self.progress = {}, {}
        self.status, self.status_time = None, 0.0  # the daemon's last heartbeat
        self.undecoded = undecoded if undecoded is not None else Undecoded()
        # LCM drops what a subscription has queued beyond its capacity (30 by
        # default) before handle() takes it: a burst of replies needs more.
        for channel, message_type, by_id in ((TRAJECTORY, joint_trajectory_t, self.replies),
                                             (ARM_TRAJECTORY, arm_trajectory_t, self.replies),
                                             (PROGRESS, plan_progress_t, self.progress),
                                             (ARM_PROGRESS, plan_progress_t, self.progress)):
            self.lc.subscribe(prefix + channel, self._collector(message_type, by_id)).set_queue_capacity(REPLY_QUEUE)
        self.lc.subscribe(prefix + STATUS, self._on_status)

    def _collector(self, message_type, by_id):
        def collect(channel, data):
            m = self.undecoded.decode(channel, message_type, data)
            if m is not None:
                by_id.setdefault(m.request_id, []).append(m)
        return collect

    def _on_status(self, channel, data):
        m = self.undecoded.decode(channel, daemon_status_t, data)
        if m is not None:
            self.status, self.status_time = m, time.monotonic()

    def publish(self, channel, msg):
        self.lc.publish(self.prefix + channel, msg.encode())

    def plan(self, case, request_id, timeout=30.0):
        """Sends the case's obstacles and request once; returns the reply and
        the seconds from request to reply (the tests' simple round trip;
        selfmotion-client retries)."""
        path, request, obstacles, obstacle_set = messages_for(case, request_id, request_id)
        self.publish(obstacles, obstacle_set)
        self.pump(0.05)
        start = time.monotonic()
        self.publish(path, request)
        while request_id not in self.replies:
            if time.monotonic() - start > timeout:
                raise TimeoutError("no reply to request %d within %g s" % (request_id, timeout))
            self.lc.handle_timeout(20)
        return self.replies[request_id][0], time.monotonic() - start

    def pump(self, seconds):
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            self.lc.handle_timeout(10)
