"""selfmotion-client: send plans to a running selfmotiond and show the answer.

    selfmotion-client [options] CASE.json [CASE.json ...]
    selfmotion-client [options] --path "X,Y X,Y ..." --q-initial A,B,C --q-final A,B,C
                            [--links A,B,C] [--circle X,Y,R ...] [--polygon "X,Y X,Y X,Y" ...]

A case is a JSON request, selfmotion-plan's input (the reference ones are
in cases/ of the repository, share/selfmotion/cases/ of an install).  Its
obstacles are published as an obstacle set, then the request; a live
progress bar follows SELFMOTION_PROGRESS.  The request is sent again, with
the same request_id and bytes, whenever nothing (no progress, no reply) has
come for --retry-after seconds (doubling with each resend) and the daemon's
heartbeat does not show it busy, or when the daemon answered BUSY or
UNAVAILABLE (it was stopping: another daemon of the fleet, or the one
restarted, takes the copy); a reply
planned against another obstacle set than this client's (the daemon
restarted, or another client published one in between) makes it publish its
set again and retry.  After --timeout seconds with no reply and no progress
it gives up.

One case: a one-screen summary; several: one table row each.  --save writes
the reply as selfmotion-plan's JSON (a directory for several cases), --plot
DIR the figures of selfmotion-plot.

A case is first read and validated by selfmotion-plan --check, as strictly
as selfmotion-plan reads it, so an invalid one never reaches the bus.

Exit code (as selfmotion-plan): 0 ok, 1 infeasible, 2 invalid (request or
command line), 3 internal error, 4 no plan: no reply within --timeout of the
last progress, still BUSY or UNAVAILABLE, or the request's deadline_ms came
with no feasible plan (timeout).  With several cases, the largest."""
import argparse
import json
import os
import sys
import time

import selfmotion_lcm as sml

BAR = 30


def _numbers(text, n, what):
    try:
        values = [float(v) for v in text.replace(",", " ").split()]
    except ValueError:
        raise argparse.ArgumentTypeError("%s: not numbers: %r" % (what, text))
    if n and len(values) != n:
        raise argparse.ArgumentTypeError("%s: need %d numbers, got %d" % (what, n, len(values)))
    return values


def _points(text):
    pairs = [p for p in text.split() if p]
    return [_numbers(p, 2, "point") for p in pairs]


def case_from_args(args):
    """A JSON request from --path and friends, as if read from a file."""
    case = {"name": args.name or "command-line", "control_points": _points(args.path),
            "q_initial": _numbers(args.q_initial, 3, "--q-initial"),
            "q_final": _numbers(args.q_final, 3, "--q-final"), "obstacles": []}
    if args.links:
        case["links"] = _numbers(args.links, 3, "--links")
    for c in args.circle or []:
        x, y, r = _numbers(c, 3, "--circle")
        case["obstacles"].append({"kind": "circle", "center": [x, y], "radius": r})
    for p in args.polygon or []:
        case["obstacles"].append({"kind": "polygon", "vertices": _points(p)})
    return case


def apply_overrides(case, args):
    case = dict(case)
    if args.name and args.path is None:
        case["name"] = args.name
    if args.solver:
        case["solver"] = args.solver
        if args.solver != "fixed":
            case.pop("a6", None)  # as selfmotion-plan's --solver: the case's fixed a6 goes
    if args.a6 is not None:
        case["solver"], case["a6"] = "fixed", args.a6
    if args.seed is not None:
        case.setdefault("ga", {})
        case["ga"] = dict(case["ga"], seed=args.seed)
    if args.samples is not None:
        case["num_samples"] = args.samples
    if args.repair:
        case["repair"] = True
    return case


class Progress:
    """A bar on a terminal (redrawn in place), plain lines otherwise."""

    def __init__(self, name, mode):
        self.name = name
        self.tty = sys.stderr.isatty()
        self.on = mode == "on" or (mode == "auto" and self.tty)
        self.last_line = 0.0

    def show(self, p, elapsed):
        if not self.on:
            return
        frac = p.generation / p.generations if p.generations > 0 else (1.0 if p.done else 0.0)
        if p.done:
            frac = 1.0
        fill = int(round(frac * BAR))
        text = "%s [%s%s] %3d/%d  best %.6g %s  %d evaluations  %.1f s%s" % (
            self.name, "#" * fill, "." * (BAR - fill), p.generation, p.generations, p.best_objective,
            "feasible" if p.best_feasible else "%d flagged" % p.best_violations, p.evaluations, elapsed,
            "  done" if p.done else "")
        if self.tty:
            sys.stderr.write("\r\x1b[K" + text + ("\n" if p.done else ""))
        elif p.done or elapsed - self.last_line >= 0.5:
            sys.stderr.write(text + "\n")
            self.last_line = elapsed
        sys.stderr.flush()

    def note(self, text):
        if self.on or not self.tty:
            sys.stderr.write(("\r\x1b[K" if self.tty and self.on else "") + text + "\n")


class Exchange:
    """One request and the wait for its reply.

    Resends, always the same bytes: after a silence (no progress on this
    request, no reply) of `wait` seconds, which doubles with each resend up
    to MAX_BACKOFF times --retry-after, unless the daemon's last heartbeat
    says it is busy (its queue or workers may hold this request: another
    copy would only queue up behind it); and a quarter of a second after a
    BUSY or UNAVAILABLE reply (the daemon did not plan it), whatever the
    heartbeat says.  A reply
    planned against another obstacle set than ours brings our set and the
    request again, at most once per --retry-after, since several stale
    replies can be on their way.  The deadline is --timeout after the last
    progress on this request."""

    MAX_BACKOFF = 8

    def __init__(self, client, case, request_id, args, progress):
        self.client, self.id, self.args, self.progress = client, request_id, args, progress
        self.set_utime = time.time_ns() // 1000
        self.path_channel, request, self.obstacles_channel, obstacles = sml.messages_for(case, request_id,
                                                                                       self.set_utime)
        self.obstacles, self.request = obstacles.encode(), request.encode()
        self.sends, self.why = 0, "no reply"

    def send(self, with_obstacles):
        # One socket and one daemon thread keep the set ahead of the request.
        c = self.client
        if with_obstacles and not self.args.bus_obstacles:
            c.lc.publish(c.prefix + self.obstacles_channel, self.obstacles)
            self.set_sent = time.monotonic()
        c.lc.publish(c.prefix + self.path_channel, self.request)
        self.sends += 1
        self.last_send = time.monotonic()

    def daemon_busy(self, now):
        hb = self.client.status
        return hb is not None and now - self.client.status_time < 1.5 and (hb.in_flight or hb.queue_depth)

    def run(self):
        """The reply, or None; and the seconds from first send."""
        args, start = self.args, time.monotonic()
        self.send(True)
        wait, last_progress, seen, busy_at = args.retry_after, start, 0, None
        while time.monotonic() < last_progress + args.timeout:
            self.client.lc.handle_timeout(20)
            now = time.monotonic()
            updates = self.client.progress.get(self.id, [])
            if len(updates) > seen:
                seen, last_progress = len(updates), now
                self.progress.show(updates[-1], now - start)
            for m in self.client.replies.pop(self.id, []):
                if m.status == sml.joint_trajectory_t.STATUS_BUSY:
                    # not taken: worth another try soon, whatever the heartbeat says
                    busy_at, self.why = now, "the daemon stayed busy"
                elif m.status == sml.joint_trajectory_t.STATUS_UNAVAILABLE:
                    # taken by a daemon that stopped: the copy goes to whoever runs now
                    busy_at, self.why = now, "the daemon stopped (unavailable) and no other answered"
                elif args.bus_obstacles or m.obstacles_utime == self.set_utime:
                    return m, now - start
                elif now - self.set_sent >= args.retry_after:
                    self.progress.note("reply planned against another obstacle set (utime %d, not %d): "
                                       "sending ours again" % (m.obstacles_utime, self.set_utime))
                    self.send(True)
            quiet = now - max(self.last_send, last_progress)
            if (busy_at is not None and now - busy_at >= min(wait, 0.25)) or \
                    (quiet >= wait and not self.daemon_busy(now)):
                busy_at = None
                self.send(False)
                wait = min(2 * wait, self.MAX_BACKOFF * args.retry_after)
        return None, time.monotonic() - start

    def failure(self):
        return "%s within %g s of the last progress (%d sends)" % (self.why, self.args.timeout, self.sends)


def problem_runs(result, limit=6):
    """Stretches of consecutive flagged samples, in words."""
    lines = []
    for part in ("pre_samples", "samples", "post_samples"):
        samples = result.get(part, [])
        i = 0
        while i < len(samples):
            if not samples[i]["flags"]:
                i += 1
                continue
            j, flags, worst = i, 0, 0.0
            while j < len(samples) and samples[j]["flags"]:
                flags |= samples[j]["flags"]
                worst = max(worst, samples[j]["position_error"] or 0.0)
                j += 1
            where = "r %.4g to %.4g" % (samples[i]["r"], samples[j - 1]["r"]) if part == "samples" else \
                "t %.4g to %.4g s" % (samples[i]["t"], samples[j - 1]["t"])
            err = ", position error up to %.4g" % worst if worst > 1e-9 else ""
            lines.append("%s%s (samples %d-%d): %s%s" % ("" if part == "samples" else part[:-8] + "-motion ",
                         where, i, j - 1, sml.flag_names(flags), err))
            i = j
    if len(lines) > limit:
        lines = lines[:limit] + ["... and %d more stretches" % (len(lines) - limit)]
    return lines


def timing_lines(result, case):
    """The duration, and each rate's peak against its limit."""
    b = result.get("duration_binding")
    how = ", the shortest: joint %d's %s limit binds" % (b["joint"], b["limit"]) if b else ""
    out = ["duration %.6g s (%s%s)" % (result["duration"], result["timing"], how)]
    joints = range(len(result["q_initial"]))
    for key, name, unit, limits in (("qd", "|qd|", "rad/s", "velocity_limits"),
                                    ("qdd", "|qdd|", "rad/s^2", "acceleration_limits")):
        peaks = [max((abs(s[key][j]) for s in result["samples"] if s[key][j] is not None), default=0.0)
                 for j in joints]
        if limits in case:
            j = max(joints, key=lambda j: peaks[j] / case[limits][j])
            out.append("peak %s %.4g of its limit %.4g %s (joint %d)" % (name, peaks[j], case[limits][j], unit, j))
        else:
            j = max(joints, key=lambda j: peaks[j])
            out.append("peak %s %.4g %s (joint %d, no limit)" % (name, peaks[j], unit, j))
    return ["   ".join(out)]


def summary(result, reply_seconds, request_id, case=None):
    out = ["%s: %s   (request %d, plan %.1f ms, reply %.1f ms)" % (
        result.get("name", "plan"), result["status"], request_id, 1e3 * result.get("solve_seconds", 0.0),
        1e3 * reply_seconds)]
    if result.get("samples"):
        out.append("  a6 %.9g   arc length of %s %.9g   solver %s   %d evaluations" % (
            result["a6"], "ψ" if "psi_initial" in result else "θg", result["objective"], result["solver"],
            result["evaluations"]))
        out.append("  flags %s   %d flagged samples   checks %s   goal %s   repair %s%s" % (
            result["flag_names"] or "none", result["violations"], result["check_names"], result["goal"],
            result["repair"], " (applied)" if result["repaired"] else ""))
        if result.get("feasible_intervals") is not None:
            out.append("  feasible a6: %s" % (", ".join("[%.6g, %.6g]" % tuple(i) for i in result["feasible_intervals"])
                                               or "none"))
        for line in timing_lines(result, case or {}) + problem_runs(result):
            out.append("  " + line)
    out.append("  " + result["message"])
    return "\n".join(out)


def table_row(result, reply_seconds):
    has = bool(result.get("samples"))
    return "%-22s %-11s %12s %10s %-16s %8.2f %8.2f" % (
        result.get("name", "")[:22], result["status"], "%.6g" % result["a6"] if has else "-",
        "%.6f" % result["objective"] if has else "-", (result.get("flag_names") or "-") if has else "-",
        1e3 * result.get("solve_seconds", 0.0), 1e3 * reply_seconds)


# Values that start with a minus sign but are not one number ("-1.6,2.3,0")
# would look like options to argparse; they are glued on with '='.
NUMERIC_OPTIONS = ("--path", "--q-initial", "--q-final", "--links", "--circle", "--polygon", "--a6")


def _glue_values(argv):
    out, i = [], 0
    while i < len(argv):
        if argv[i] in NUMERIC_OPTIONS and i + 1 < len(argv):
            out.append(argv[i] + "=" + argv[i + 1])
            i += 2
        else:
            out.append(argv[i])
            i += 1
    return out


def parse_args(argv):
    ap = argparse.ArgumentParser(prog="selfmotion-client", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("cases", nargs="*", metavar="CASE.json")
    ap.add_argument("--lcm-url", default=sml.DEFAULT_URL)
    ap.add_argument("--channel-prefix", default="")
    ap.add_argument("--timeout", type=float, default=30.0,
                    help="seconds to wait for a reply after the last progress on it (30)")
    ap.add_argument("--retry-after", type=float, default=2.0,
                    help="send again after this many seconds without a word from the daemon (2)")
    ap.add_argument("--request-id", type=int, help="of the first case (default: from the clock)")
    ap.add_argument("--progress", choices=("auto", "on", "off"), default="auto",
                    help="auto: a bar when standard error is a terminal")
    ap.add_argument("--bus-obstacles", action="store_true",
                    help="plan against the obstacle set already on the bus, publish none")
    ap.add_argument("--save", metavar="FILE|DIR", help="the reply as selfmotion-plan's JSON")
    ap.add_argument("--plot", metavar="DIR", help="write the envelope, joints and error figures there")
    ap.add_argument("--quiet", action="store_true", help="no summary, only the exit code")
    g = ap.add_argument_group("overrides (as selfmotion-plan's)")
    g.add_argument("--solver", choices=sorted(sml.SOLVERS))
    g.add_argument("--a6", type=float, help="evaluate this a6 (solver fixed)")
    g.add_argument("--seed", type=int)
    g.add_argument("--samples", type=int)
    g.add_argument("--repair", action="store_true")
    g.add_argument("--name")
    g = ap.add_argument_group("a case on the command line")
    g.add_argument("--path", help='control points "X,Y X,Y ..."')
    g.add_argument("--q-initial")
    g.add_argument("--q-final")
    g.add_argument("--links")
    g.add_argument("--circle", action="append", help="X,Y,R (repeatable)")
    g.add_argument("--polygon", action="append", help='"X,Y X,Y X,Y" convex (repeatable)')
    args = ap.parse_args(_glue_values(sys.argv[1:] if argv is None else argv))
    if bool(args.cases) == (args.path is not None):
        ap.error("give CASE.json files or --path (with --q-initial and --q-final), not both")
    if args.path is not None and not (args.q_initial and args.q_final):
        ap.error("--path needs --q-initial and --q-final")
    if args.solver and args.solver != "fixed" and args.a6 is not None:
        ap.error("--a6: only with --solver fixed")
    if args.name and len(args.cases) > 1:
        ap.error("--name: names one case, not %d" % len(args.cases))
    if args.timeout <= 0 or args.retry_after <= 0:
        ap.error("--timeout and --retry-after must be > 0")
    return ap, args


def load_cases(ap, args):
    if args.path is not None:
        try:
            return [case_from_args(args)]
        except argparse.ArgumentTypeError as e:
            ap.error(str(e))
    cases = []
    for path in args.cases:
        try:
            with open(path) as f:
                case = json.load(f)
        except (OSError, json.JSONDecodeError) as e:
            ap.error("%s: %s" % (path, e))
        if not isinstance(case, dict) or ("control_points" not in case and "path" not in case):
            ap.error("%s: not a selfmotion request" % path)
        case.setdefault("name", os.path.splitext(os.path.basename(path))[0])
        cases.append(case)
    if args.solver == "fixed" and args.a6 is None and any("a6" not in c for c in cases):
        ap.error("--solver fixed: needs --a6 (or a6 in the request)")
    return cases


def save(result, args, several):
    if not args.save:
        return
    if several or os.path.isdir(args.save):
        os.makedirs(args.save, exist_ok=True)
        path = os.path.join(args.save, sml.safe_name(result["name"]) + ".json")
    else:
        path = args.save
    with open(path, "w") as f:
        json.dump(result, f, indent=1, allow_nan=False)


def plot(result, case, args):
    if not args.plot or not result.get("samples"):
        return []
    import selfmotion_plot as plotting  # matplotlib loads only when asked for
    os.makedirs(args.plot, exist_ok=True)
    return plotting.write_figures([(result, case)], os.path.join(args.plot, sml.safe_name(result["name"])))


def answer(client, case, request_id, args):
    """The result (selfmotion-plan's JSON) and seconds to reply, or None."""
    problem = sml.check_case(case)
    if problem:  # the daemon would say the same; no need to ask it
        return {"name": case["name"], "status": "invalid", "message": problem}, 0.0
    progress = Progress(case["name"], "off" if args.quiet else args.progress)
    exchange = Exchange(client, case, request_id, args, progress)
    reply, seconds = exchange.run()
    if reply is None:
        print("%s: no plan: %s" % (case["name"], exchange.failure()), file=sys.stderr)
        return None, seconds
    return sml.result_from_reply(reply, case["name"]), seconds


def run(args, cases):
    client = sml.Client(args.lcm_url, args.channel_prefix, sml.Undecoded("selfmotion-client"))
    first_id = args.request_id if args.request_id is not None else time.time_ns() // 1000
    several = len(cases) > 1
    if several and not args.quiet:
        print("%-22s %-11s %12s %10s %-16s %8s %8s" % ("case", "status", "a6", "objective", "flags",
                                                       "plan ms", "reply ms"))
    worst = written = 0
    for k, case in enumerate(cases):
        request_id = first_id + k
        result, seconds = answer(client, case, request_id, args)
        if result is None:
            worst = max(worst, sml.EXIT_NO_REPLY)
            continue
        worst = max(worst, sml.EXIT_CODES.get(result["status"], sml.EXIT_NO_REPLY))
        save(result, args, several)
        figures = plot(result, case, args)
        written += len(figures)
        if args.quiet:
            continue
        print(table_row(result, seconds) if several else summary(result, seconds, request_id, case))
        if several and (result["status"] != "ok" or result.get("repair", "none") != "none"):
            print("  " + result["message"])
        for path in [] if several else figures:
            print("  wrote " + path)
    if several and written and not args.quiet:
        print("wrote %d figures to %s" % (written, args.plot))
    return worst


def main(argv=None):
    ap, args = parse_args(argv)
    cases = [apply_overrides(c, args) for c in load_cases(ap, args)]
    try:
        return run(args, cases)
    except KeyboardInterrupt:
        return 130
    except (OSError, RuntimeError) as e:  # a URL LCM refuses, a file that cannot be written
        print("selfmotion-client: %s" % e, file=sys.stderr)
        return 2
    except Exception as e:  # noqa: BLE001 - a bug: say so, with selfmotion-plan's code for it
        print("selfmotion-client: internal error: %r" % e, file=sys.stderr)
        return 3


if __name__ == "__main__":
    sys.exit(main())
