#!/usr/bin/env python3
"""Figures of selfmotion plans, as in the paper: the motion envelope (the arm
drawn along the path, obstacles filled, start and goal postures emphasised,
flagged samples in red), the joint angles, theta_g and the joint rates
(velocity and acceleration, with the request's limits dashed) against time, and the
position error against r with the UNREACHABLE stretches shaded.  A
seven-joint plan (robot iiwa14, iiwa7 or an SRS arm's own lengths) gets a 3-D
envelope (the arm at about 25 samples, the path, spheres, boxes and hulls),
its seven joints with their limits dashed, psi over r, and the rates.

    selfmotion-plot [--case CASE.json] [--overlay] [--out-dir DIR] [--name NAME]
                    [--format png|svg] [--size WxH] [--every K] INPUT [INPUT ...]

An INPUT is a result JSON (selfmotion-plan's output, or a reply saved by
selfmotion-client) or an LCM log with joint_trajectory_t replies (several
logs are read together, so the requests may be in one and the replies in
another; --request-id picks replies).  Each plan gives DIR/NAME-envelope,
-joints and -error; --overlay draws all of them on one set of axes (e.g. the
optimum and a6 = +-75, with solver "fixed").  The arm's geometry comes from
--case, or for a log from the logged request and obstacle set; without
either, link lengths are recovered from the samples and no obstacles are
drawn."""
import argparse
import json
import math
import os
import re
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.patches import Circle, Polygon  # noqa: E402

UNREACHABLE = 1
FLAGGED = "#d62728"            # flagged samples, and nothing else, are this red
PLAN_COLOURS = ["#1f77b4", "#ff7f0e", "#17becf", "#8c564b", "#e377c2", "#bcbd22", "#7f7f7f"]
POSTURE = "#7f9fbf"
START, GOAL = "#2ca02c", "#6a3d9a"
SELF_MOTION = "#efe7f7"
DPI = 100


class PlotError(Exception):
    pass


# ---- geometry ----

def arm_points(q, links):
    """Base, elbow, wrist and tip of the arm at joint angles q."""
    pts, angle, at = [(0.0, 0.0)], 0.0, np.zeros(2)
    for qj, lj in zip(q, links):
        angle += qj
        at = at + lj * np.array([math.cos(angle), math.sin(angle)])
        pts.append(tuple(at))
    return np.array(pts)


def infer_links(result):
    """Link lengths from the samples alone: where a sample is reachable its
    point is exactly l1 u1 + l2 u2 + l3 u3 (u the links' directions), so a
    least-squares fit over those samples recovers l."""
    rows, rhs = [], []
    for s in all_samples(result):
        if s["flags"] & UNREACHABLE or s["position_error"] is None or s["position_error"] > 1e-9:
            continue
        a = np.cumsum(s["q"])
        rows += [np.cos(a), np.sin(a)]
        rhs += [s["x"], s["y"]]
    if len(rows) < 6:
        raise PlotError("%s: too few reachable samples to recover the links; give --case" % result.get("name", "plan"))
    links, *_ = np.linalg.lstsq(np.array(rows), np.array(rhs), rcond=None)
    return [float(v) for v in links]


# ---- the seven-joint arm (docs/seven-joint.md §2: DH, standard convention, all a_i = 0) ----

SRS_ROBOTS = {"iiwa14": (0.360, 0.420, 0.400, 0.126), "iiwa7": (0.340, 0.400, 0.400, 0.126)}
IIWA_LIMITS = [math.radians(d) for d in (170, 120, 170, 120, 170, 120, 175)]
SRS_TWIST = (-math.pi / 2, math.pi / 2, math.pi / 2, -math.pi / 2, -math.pi / 2, math.pi / 2, 0.0)


def is_seven(result):
    return "psi" in result["samples"][0]


def srs_lengths(result, case):
    """d_bs, d_se, d_ew, d_wf: the case's own robot, else the named one."""
    robot = (case or {}).get("robot", result.get("robot"))
    if isinstance(robot, dict):
        return tuple(robot[k] for k in ("d_bs", "d_se", "d_ew", "d_wf"))
    if robot in SRS_ROBOTS:
        return SRS_ROBOTS[robot]
    raise PlotError("%s: a seven-joint plan of robot %r: give --case with its lengths" % (
        result.get("name", "plan"), robot))


def srs_points(q, lengths):
    """Base, shoulder, elbow, wrist and flange at q: frames 1, 3, 5 and 7
    of the product T1 ... T7, Ti = Rz(qi) Tz(di) Rx(alpha_i)."""
    d_bs, d_se, d_ew, d_wf = lengths
    d = (d_bs, 0.0, d_se, 0.0, d_ew, 0.0, d_wf)
    t, pts = np.eye(4), [np.zeros(3)]
    for i in range(7):
        c, s, ca, sa = math.cos(q[i]), math.sin(q[i]), math.cos(SRS_TWIST[i]), math.sin(SRS_TWIST[i])
        t = t @ np.array([[c, -s * ca, s * sa, 0], [s, c * ca, -c * sa, 0], [0, sa, ca, d[i]], [0, 0, 0, 1]])
        if i % 2 == 0:
            pts.append(t[:3, 3].copy())
    return np.array(pts)


def srs_limits(result, case):
    limits = (case or {}).get("joint_limits")
    if limits:
        return limits["min"], limits["max"]
    if (case or {}).get("robot", result.get("robot")) in SRS_ROBOTS:
        return [-v for v in IIWA_LIMITS], IIWA_LIMITS
    return None


def _rpy_matrix(rpy):
    r, p, y = rpy
    rx = np.array([[1, 0, 0], [0, math.cos(r), -math.sin(r)], [0, math.sin(r), math.cos(r)]])
    ry = np.array([[math.cos(p), 0, math.sin(p)], [0, 1, 0], [-math.sin(p), 0, math.cos(p)]])
    rz = np.array([[math.cos(y), -math.sin(y), 0], [math.sin(y), math.cos(y), 0], [0, 0, 1]])
    return rz @ ry @ rx


def _draw_obstacles3(ax, case):
    for o in (case or {}).get("obstacles", []):
        if o["kind"] == "sphere":
            u, v = np.meshgrid(np.linspace(0, 2 * math.pi, 24), np.linspace(0, math.pi, 12))
            c, r = o["center"], o["radius"]
            ax.plot_surface(c[0] + r * np.cos(u) * np.sin(v), c[1] + r * np.sin(u) * np.sin(v),
                            c[2] + r * np.cos(v), color="#9a9a9a", alpha=0.6, linewidth=0)
            continue
        if o["kind"] == "box":
            R, h = _rpy_matrix(o.get("rpy", [0, 0, 0])), np.array(o["half_extents"])
            corners = [np.array(o["center"]) + R @ (h * np.array([sx, sy, sz]))
                       for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]
        else:
            corners = [np.array(v) for v in o["vertices"]]
        # the edges between corners one step apart (a box's twelve; a hull's all pairs, light)
        for a in range(len(corners)):
            for b in range(a + 1, len(corners)):
                if o["kind"] == "box" and bin(a ^ b).count("1") != 1:
                    continue
                seg = np.array([corners[a], corners[b]])
                ax.plot(seg[:, 0], seg[:, 1], seg[:, 2], "-", color="#404040", lw=1 if o["kind"] == "box" else 0.4)


def envelope3(ax, pairs, every=None):
    """The seven-joint arm's skeleton at about 25 samples, the path, the
    obstacles; flagged samples red, start and goal emphasised."""
    result0, case0 = pairs[0]
    _draw_obstacles3(ax, case0)
    everything = []
    for k, (result, case) in enumerate(pairs):
        lengths, samples = srs_lengths(result, case), result["samples"]
        step = every or max(1, round(len(samples) / 25))
        colour = PLAN_COLOURS[k % len(PLAN_COLOURS)] if len(pairs) > 1 else POSTURE
        for i in sorted(set(range(0, len(samples), step)) | {len(samples) - 1}):
            p = srs_points(_q(samples[i]), lengths)
            ax.plot(p[:, 0], p[:, 1], p[:, 2], "-o", color=FLAGGED if samples[i]["flags"] else colour, lw=1.0,
                    ms=2.5, alpha=0.75)
            everything.append(p)
        bad = [s for s in samples if s["flags"]]
        if bad:
            ax.plot([s["x"] for s in bad], [s["y"] for s in bad], [s["z"] for s in bad], "x", color=FLAGGED,
                    ms=6, mew=1.5, label="flagged samples" if k == 0 else None)
    path = np.array([[s["x"], s["y"], s["z"]] for s in result0["samples"]])
    ax.plot(path[:, 0], path[:, 1], path[:, 2], "-", color="black", lw=1.5, label="path")
    lengths0 = srs_lengths(result0, case0)
    for s, colour, name in ((result0["samples"][0], START, "start"), (result0["samples"][-1], GOAL, "goal")):
        p = srs_points(_q(s), lengths0)
        ax.plot(p[:, 0], p[:, 1], p[:, 2], "-o", color=colour, lw=3.0, ms=4, label=name)
    pts = np.concatenate(everything + [path])
    mid, half = (pts.max(0) + pts.min(0)) / 2, (pts.max(0) - pts.min(0)).max() / 2 + 0.05
    ax.set_xlim(mid[0] - half, mid[0] + half)
    ax.set_ylim(mid[1] - half, mid[1] + half)
    ax.set_zlim(max(0.0, mid[2] - half), mid[2] + half)
    ax.set_box_aspect((1, 1, 1) if mid[2] - half >= 0 else (1, 1, (mid[2] + half) / (2 * half)))
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_zlabel("z (m)")
    ax.legend(loc="upper left", fontsize="small")
    ax.set_title(_title(result0).replace("θg", "ψ"))


def _redundancy(ax, result, samples, k, overlay, across, key, name):
    """The redundancy, the samples' key (θg or ψ, called name), against
    their across (t or r): black, or in an overlay plan k's colour; the
    flagged samples dotted red."""
    colour = PLAN_COLOURS[k % len(PLAN_COLOURS)] if overlay else "black"
    ax.plot([s[across] for s in samples], [s[key] for s in samples], "-", color=colour, lw=1.5,
            label=_label(result) if overlay else name)
    bad = [s for s in samples if s["flags"]]
    if bad:
        ax.plot([s[across] for s in bad], [s[key] for s in bad], ".", color=FLAGGED, ms=5,
                label="flagged samples" if k == 0 else None)


def joints7(axes, pairs):
    """The seven joints against t with their limits as lines, ψ against r,
    and the rates with the request's limits."""
    top, middle = axes[:2]
    overlay = len(pairs) > 1
    rates(axes[2:], pairs, joints=7)
    for k, (result, case) in enumerate(pairs):
        samples = result["samples"]
        t, q = [s["t"] for s in samples], np.array([_q(s) for s in samples])
        for j in range(7):
            colour = PLAN_COLOURS[(k if overlay else j) % len(PLAN_COLOURS)]
            top.plot(t, q[:, j], "-", color=colour, lw=1.5, label=("q%d" % (j + 1)) if not overlay or k == 0 else None)
        limits = srs_limits(result, case)
        if limits and k == 0:
            for j in range(7):
                for v in (limits[0][j], limits[1][j]):
                    top.axhline(v, color=PLAN_COLOURS[j % len(PLAN_COLOURS)], ls="--", lw=0.8, alpha=0.6)
        _redundancy(middle, result, samples, k, overlay, "r", "psi", "ψ")
    top.set_ylabel("joint angle (rad)")
    top.set_xlabel("t (s)")
    middle.set_ylabel("ψ, the arm angle (rad)")
    middle.set_xlabel("r (normalised time)")
    axes[-1].set_xlabel("t (s)")
    for ax in axes:
        ax.grid(True, alpha=0.3)
        ax.legend(loc="best", fontsize="x-small", ncol=4)
    top.set_title(_title(pairs[0][0]).replace("θg", "ψ") + "; limits dashed")


def links_of(result, case):
    return case.get("links", [30.0, 30.0, 20.0]) if case else infer_links(result)


def all_samples(result):
    return result.get("pre_samples", []) + result.get("samples", []) + result.get("post_samples", [])


def _q(s):
    return [math.nan if v is None else v for v in s["q"]]


# ---- inputs ----

def load_inputs(paths, case_path=None, prefix="", request_ids=None):
    """(result, case) pairs, in order: JSON results as given, then the
    replies of the logs (read together)."""
    case = None
    if case_path:
        with open(case_path) as f:
            case = json.load(f)
    pairs, logs = [], []
    for path in paths:
        with open(path, "rb") as f:
            head = f.read(4)
        if head == b"\xed\xa1\xda\x01":  # LCM's sync word starts every logged event
            logs.append(path)
            continue
        with open(path) as f:
            try:
                result = json.load(f)
            except (json.JSONDecodeError, UnicodeDecodeError) as e:
                raise PlotError("%s: not a result JSON or an LCM log (%s)" % (path, e))
        if not isinstance(result, dict) or "status" not in result:
            raise PlotError("%s: not a selfmotion result" % path)
        if not result.get("samples"):
            raise PlotError("%s: a result without samples (status %s: %s)" % (
                path, result.get("status"), result.get("message")))
        result.setdefault("name", os.path.splitext(os.path.basename(path))[0])
        pairs.append((result, case))
    if logs:
        import selfmotion_lcm  # needs the generated bindings; JSON inputs do not
        for result, logged in selfmotion_lcm.read_log(logs, prefix, selfmotion_lcm.Undecoded("selfmotion-plot")):
            if (request_ids and result["request_id"] not in request_ids) or not result.get("samples"):
                continue
            pairs.append((result, case or logged))
    if not pairs:
        raise PlotError("no plan with samples in the inputs")
    return pairs


# ---- figures ----

def _fmt(v, spec):
    return "-" if v is None else spec % v  # null: not a number (NaN in the plan)


def _title(result):
    timing = ", T = %s s %s" % (_fmt(result["duration"], "%.4g"), result.get("timing", "")) if "duration" in result else ""
    return "%s: %s, a6 = %s, arc length of θg %s%s" % (
        result.get("name", "plan"), result["status"], _fmt(result.get("a6"), "%.6g"),
        _fmt(result.get("objective"), "%.5f"), timing)


def _label(result):
    timing = ", %s" % result["timing"] if "timing" in result else ""
    return "a6 = %s (arc length %s, %s%s)" % (_fmt(result.get("a6"), "%.6g"), _fmt(result.get("objective"), "%.4f"),
                                              result["status"], timing)


def _draw_obstacles(ax, case):
    for o in (case or {}).get("obstacles", []):
        if o["kind"] == "circle":
            ax.add_patch(Circle(o["center"], o["radius"], facecolor="#9a9a9a", edgecolor="#404040",
                                alpha=0.7, zorder=1))
        else:
            ax.add_patch(Polygon(o["vertices"], closed=True, facecolor="#9a9a9a", edgecolor="#404040",
                                 alpha=0.7, zorder=1))


def _draw_arm(ax, q, links, colour, width, alpha=1.0, label=None, zorder=2):
    p = arm_points(q, links)
    ax.plot(p[:, 0], p[:, 1], "-o", color=colour, lw=width, ms=width + 1.5, alpha=alpha, label=label,
            zorder=zorder, solid_capstyle="round")


def envelope(ax, pairs, every=None):
    overlay = len(pairs) > 1
    result0, case0 = pairs[0]
    _draw_obstacles(ax, case0)
    for k, (result, case) in enumerate(pairs):
        links = links_of(result, case)
        samples = result["samples"]
        step = every or max(1, round(len(samples) / 25))
        colour = PLAN_COLOURS[k % len(PLAN_COLOURS)] if overlay else POSTURE
        shown = sorted(set(range(0, len(samples), step)) | {len(samples) - 1})
        for n, i in enumerate(shown):
            s = samples[i]
            _draw_arm(ax, _q(s), links, FLAGGED if s["flags"] else colour, 1.0, alpha=0.75,
                      label=_label(result) if overlay and n == 0 else None)
        for part in ("pre_samples", "post_samples"):
            seg = result.get(part, [])
            for s in seg[:: max(1, len(seg) // 6)]:
                _draw_arm(ax, _q(s), links, FLAGGED if s["flags"] else "#b39ddb", 1.0, alpha=0.8)
        bad = [s for s in all_samples(result) if s["flags"]]
        if bad:
            ax.plot([s["x"] for s in bad], [s["y"] for s in bad], "x", color=FLAGGED, ms=6, mew=1.5,
                    zorder=4, label="flagged samples" if k == 0 else None)
    ax.plot([s["x"] for s in result0["samples"]], [s["y"] for s in result0["samples"]], "-",
            color="black", lw=1.5, zorder=3, label="path")
    everything = all_samples(result0)
    links0 = links_of(result0, case0)
    _draw_arm(ax, _q(everything[0]), links0, START, 3.0, label="start", zorder=5)
    _draw_arm(ax, _q(everything[-1]), links0, GOAL, 3.0, label="goal", zorder=5)
    ax.plot([0], [0], "s", color="black", ms=8, zorder=6)
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(True, alpha=0.3)
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    ax.legend(loc="best", fontsize="small")
    ax.set_title("motion envelope" if overlay else _title(result0))


def _shade_self_motion(axes, result):
    pre, post = result.get("pre_samples", []), result.get("post_samples", [])
    for seg in (pre, post):
        if seg:
            for ax in axes:
                ax.axvspan(seg[0]["t"], seg[-1]["t"], color=SELF_MOTION, zorder=0)


def _rates(s, key):
    return [math.nan if v is None else v for v in s[key]]


def _limits(ax, case, key, overlay):
    """The request's rate limits, +- each joint's, dashed in its colour."""
    limits = (case or {}).get(key)
    if not limits:
        return
    for j, v in enumerate(limits):
        colour = "grey" if overlay else PLAN_COLOURS[j % len(PLAN_COLOURS)]
        for sign in (1, -1):
            ax.axhline(sign * v, color=colour, ls="--", lw=1, alpha=0.8,
                       label=("limit q%d" % (j + 1)) if sign > 0 and not overlay else None)


def rates(axes, pairs, joints=3):
    """q̇ and q̈ against t, with the limits when the request sets them."""
    overlay = len(pairs) > 1
    for k, (result, _) in enumerate(pairs):
        samples = all_samples(result)
        t = [s["t"] for s in samples]
        for ax, key in zip(axes, ("qd", "qdd")):
            v = np.array([_rates(s, key) for s in samples])
            for j in range(joints):
                colour = PLAN_COLOURS[k % len(PLAN_COLOURS)] if overlay else PLAN_COLOURS[j % len(PLAN_COLOURS)]
                style = ("-", "--", ":")[j % 3] if overlay else "-"
                ax.plot(t, v[:, j], style, color=colour, lw=1.5,
                        label=("q%d" % (j + 1)) if not overlay else (_label(result) if j == 0 else None))
    for ax, key, limits, unit in zip(axes, ("qd", "qdd"), ("velocity_limits", "acceleration_limits"),
                                     ("rad/s", "rad/s²")):
        _limits(ax, pairs[0][1], limits, overlay)
        ax.set_ylabel("%s (%s)" % ("q̇" if key == "qd" else "q̈", unit))


def joints(axes, pairs):
    overlay = len(pairs) > 1
    top, bottom = axes[:2]
    rates(axes[2:], pairs)
    for k, (result, _) in enumerate(pairs):
        samples = all_samples(result)
        t = [s["t"] for s in samples]
        q = np.array([_q(s) for s in samples])
        _shade_self_motion(axes, result)
        for j in range(3):
            colour = PLAN_COLOURS[k % len(PLAN_COLOURS)] if overlay else PLAN_COLOURS[j]
            style = ("-", "--", ":")[j] if overlay else "-"
            top.plot(t, q[:, j], style, color=colour, lw=1.5,
                     label=("q%d" % (j + 1)) if not overlay else (_label(result) if j == 0 else None))
        _redundancy(bottom, result, samples, k, overlay, "t", "theta_g", "θg")
    top.set_ylabel("joint angle (rad)")
    bottom.set_ylabel("θg (rad)")
    axes[-1].set_xlabel("t (s)")
    for ax in axes:
        ax.grid(True, alpha=0.3)
        ax.legend(loc="best", fontsize="small")
    top.set_title("joint angles, θg and rates: q1 solid, q2 dashed, q3 dotted" if overlay else _title(pairs[0][0]))


def _runs(samples, bit):
    """Consecutive stretches of samples with the given flag bit, as index pairs."""
    runs, first = [], None
    for i, s in enumerate(samples + [{"flags": 0}]):
        if s["flags"] & bit and first is None:
            first = i
        elif not s["flags"] & bit and first is not None:
            runs.append((first, i - 1))
            first = None
    return runs


def position_error(ax, pairs):
    overlay = len(pairs) > 1
    worst, any_error = 0.0, False
    for k, (result, _) in enumerate(pairs):
        samples = result["samples"]
        r = [s["r"] for s in samples]
        err = [math.nan if s["position_error"] is None else s["position_error"] for s in samples]
        known = [e for e in err if e == e]
        worst, any_error = max([worst] + known), any_error or bool(known)
        colour = PLAN_COLOURS[k % len(PLAN_COLOURS)] if overlay else "black"
        ax.plot(r, err, "-", color=colour, lw=1.5, label=_label(result) if overlay else "position error")
        half = 0.5 / max(1, len(samples) - 1)
        for n, (a, b) in enumerate(_runs(samples, UNREACHABLE)):
            ax.axvspan(r[a] - half, r[b] + half, color=FLAGGED, alpha=0.18, zorder=0,
                       label="UNREACHABLE" if k == 0 and n == 0 else None)
    if worst < 1e-9 and any_error:
        ax.text(0.5, 0.5, "every sample reachable: the errors are rounding (at most %.1e)" % worst,
                transform=ax.transAxes, ha="center", va="center")
        ax.set_ylim(-1, 1)
    ax.set_xlim(0, 1)
    ax.set_xlabel("r (normalised time)")
    ax.set_ylabel("position error |P(r) − FK(q)|")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize="small")
    ax.set_title("position error" if overlay else _title(pairs[0][0]))


def write_figures(pairs, prefix, fmt="png", size=(1200, 900), every=None):
    """The three figures of one plan (or of several, overlaid) as
    PREFIX-envelope.FMT, -joints and -error; returns their paths."""
    figsize = (size[0] / DPI, size[1] / DPI)
    out = []
    seven = is_seven(pairs[0][0])
    if any(is_seven(r) != seven for r, _ in pairs):
        raise PlotError("--overlay: plans of a planar and a seven-joint arm do not share axes")
    for kind in ("envelope", "joints", "error"):
        if kind == "joints" and seven:
            fig, axes = plt.subplots(4, 1, figsize=figsize, dpi=DPI)
            joints7(axes, pairs)
        elif kind == "joints":
            fig, axes = plt.subplots(4, 1, figsize=figsize, dpi=DPI, sharex=True)
            joints(axes, pairs)
        elif kind == "envelope" and seven:
            fig = plt.figure(figsize=figsize, dpi=DPI)
            envelope3(fig.add_subplot(projection="3d"), pairs, every)
        else:
            fig, ax = plt.subplots(figsize=figsize, dpi=DPI)
            (envelope(ax, pairs, every) if kind == "envelope" else position_error(ax, pairs))
        fig.tight_layout()
        path = "%s-%s.%s" % (prefix, kind, fmt)
        fig.savefig(path, dpi=DPI, format=fmt)  # no bbox_inches: the size stays as asked
        plt.close(fig)
        out.append(path)
    return out


def _size(text):
    try:
        w, h = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise argparse.ArgumentTypeError("must be WIDTHxHEIGHT in pixels, e.g. 1200x900")
    if not (100 <= w <= 10000 and 100 <= h <= 10000):
        raise argparse.ArgumentTypeError("each side must be 100 to 10000 pixels")
    return w, h


def main(argv=None):
    ap = argparse.ArgumentParser(prog="selfmotion-plot", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("inputs", nargs="+", metavar="INPUT")
    ap.add_argument("--case", help="the request the results were planned for (links, obstacles)")
    ap.add_argument("--overlay", action="store_true", help="all plans on one set of axes")
    ap.add_argument("--out-dir", default=".")
    ap.add_argument("--name", help="file name prefix (default: the plan's name; 'overlay' with --overlay)")
    ap.add_argument("--format", choices=("png", "svg"), default="png")
    ap.add_argument("--size", type=_size, default=(1200, 900), help="WIDTHxHEIGHT pixels (1200x900)")
    ap.add_argument("--every", type=int, help="draw the arm at every K-th sample (about 25 postures)")
    ap.add_argument("--request-id", type=int, action="append", help="LCM logs: only these replies")
    ap.add_argument("--channel-prefix", default="")
    args = ap.parse_args(argv)
    try:
        pairs = load_inputs(args.inputs, args.case, args.channel_prefix, args.request_id)
        os.makedirs(args.out_dir, exist_ok=True)
        if not args.case and any(case is None for _, case in pairs):
            print("selfmotion-plot: no --case: link lengths recovered from the samples, obstacles not drawn",
                  file=sys.stderr)
        groups = [pairs] if args.overlay else [[p] for p in pairs]
        if args.name and len(groups) > 1:
            raise PlotError("--name names one figure set: use --overlay, or one input")
        for group in groups:
            name = args.name or ("overlay" if args.overlay else group[0][0].get("name", "plan"))
            name = re.sub(r"[^A-Za-z0-9._+-]", "_", name).lstrip(".") or "plan"  # a file name, no path
            for path in write_figures(group, os.path.join(args.out_dir, name), args.format, args.size,
                                      args.every):
                print(path)
    except (OSError, PlotError) as e:
        print("selfmotion-plot: %s" % e, file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
