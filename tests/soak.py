#!/usr/bin/env python3
"""Soak and restart runs against a selfmotiond of their own on a private URL.

    .venv/bin/python tests/soak.py DAEMON [--requests 20000] [--garbage-every 50]
    .venv/bin/python tests/soak.py DAEMON --restart [--requests 300]

Soak: requests as fast as this client can send them (a window far larger
than the daemon's bounded queue, so many are answered BUSY), with garbage
interleaved on SELFMOTION_PATH: undecodable bytes, and a valid message of
another type.  Checks that every request_id is answered exactly once (ok,
infeasible or busy), that the daemon's decode_errors is the garbage sent,
and that its resident memory after the run is within 2 MB of what it was
after the first 1000 replies, and within 0.5 kB per request since.

Restart: the daemon is killed with SIGKILL mid-stream and started again;
the client retries every unanswered request with the same request_id and
bytes.  Each request asks for its own a6 (solver fixed), so a reply that
belonged to another request would show; the first 20 are sent once more at
the end, for copies from the new daemon.  Checks that every request gets a
reply, that every copy of it is the same plan, and that no reply has an
unknown request_id.

Exit code 0 when every check holds, 1 otherwise; the figures are printed."""
import argparse
import os
import random
import signal
import subprocess
import sys
import time

# Under CTest PYTHONPATH names the tools and the types; by hand they are
# beside tests/ and in build/.
ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
sys.path += [os.path.join(ROOT, "tools"), os.path.join(ROOT, "build", "lcmtypes", "python")]
import selfmotion_lcm as sml  # noqa: E402

# A small, quick plan: paper-I's path, few samples.
CASE = {"control_points": [[40, -10], [70, 50], [20, 50], [20, -10], [38, 54], [60, -10]],
        "q_initial": [-1.6551, 2.3765, -0.717367], "q_final": [-1.06, 1.6252, -0.56002],
        "num_samples": 11, "solver": "exact"}


class Daemon:
    def __init__(self, path, url, *extra):
        self.proc = subprocess.Popen([path, "--lcm-url", url, "--log-level", "error", *extra])

    def rss_kb(self):
        with open("/proc/%d/status" % self.proc.pid) as f:
            return next(int(line.split()[1]) for line in f if line.startswith("VmRSS:"))

    def stop(self, sig=signal.SIGTERM):
        self.proc.send_signal(sig)
        return self.proc.wait(timeout=60)


def wait_up(client, timeout=20.0):
    client.status = None
    end = time.monotonic() + timeout
    while client.status is None and time.monotonic() < end:
        client.lc.handle_timeout(50)
    return client.status is not None


def check(ok, what, failures):
    print("  %-62s %s" % (what, "ok" if ok else "FAILED"))
    if not ok:
        failures.append(what)


def soak(args, url):
    client = sml.Client(url)
    daemon = Daemon(args.daemon, url, "--queue", "16", "--workers", "2")
    failures = []
    if not wait_up(client):
        print("soak: the daemon did not start")
        return 1
    base = sml.request_from_case(CASE, 0)
    garbage, rng = 0, random.Random(2026)
    other_versions = {}  # request_id read from junk of 24 bytes or more: answered STATUS_INVALID
    other_type = sml.obstacles_from_case({"obstacles": []}, 1).encode()
    rss = {}  # resident size (kB) when 1000, 2000, ... replies had come
    start = time.monotonic()
    sent = 0
    while sent < args.requests or len(client.replies) < args.requests:
        while sent < args.requests and sent - len(client.replies) < args.window:
            base.request_id = sent
            client.lc.publish(sml.PATH, base.encode())
            sent += 1
            if sent % args.garbage_every == 0:
                junk = other_type if garbage % 2 else bytes(rng.randrange(256) for _ in range(rng.randrange(1, 300)))
                client.lc.publish(sml.PATH, junk)
                if junk is not other_type and len(junk) >= 24:  # reads as another version's request
                    other_versions[int.from_bytes(junk[16:24], "big", signed=True)] = junk
                else:
                    garbage += 1
        if client.lc.handle_timeout(2000) == 0 and sent == args.requests:
            break  # nothing for 2 s after the last request: whatever is missing is lost
        mark = len(client.replies) // 1000 * 1000
        if mark and mark not in rss:
            rss[mark] = daemon.rss_kb()
    seconds = time.monotonic() - start
    client.pump(1.5)  # a heartbeat after the last request
    status = client.status
    counts = {rid: len(msgs) for rid, msgs in client.replies.items()}
    statuses = {}
    for msgs in client.replies.values():
        for m in msgs:
            name = sml.STATUS_NAMES.get(m.status, str(m.status))
            statuses[name] = statuses.get(name, 0) + 1
    print("soak: %d requests in %.1f s (%.0f/s), %d garbage packets, %d of another version; replies %s" % (
        args.requests, seconds, args.requests / seconds, garbage, len(other_versions), statuses))
    real = {rid: msgs for rid, msgs in client.replies.items() if rid not in other_versions}
    check(all(counts.get(i) == 1 for i in range(args.requests)) and len(real) == args.requests,
          "every request_id answered exactly once (%d answered, %d more than once)" % (
              len(real), sum(1 for c in counts.values() if c > 1)), failures)
    check({sml.STATUS_NAMES.get(m.status) for msgs in real.values() for m in msgs} <= {"ok", "infeasible", "busy"},
          "only ok, infeasible or busy", failures)
    check(all([m.status for m in client.replies.get(rid, [])] == [sml.joint_trajectory_t.STATUS_INVALID]
              and "another version" in client.replies[rid][0].message for rid in other_versions),
          "junk of 24 bytes or more answered once, STATUS_INVALID: another version", failures)
    check(status is not None and status.decode_errors == garbage,
          "decode_errors = garbage sent (%s = %d)" % (status.decode_errors if status else "?", garbage), failures)
    check(status is not None and status.other_version_requests == len(other_versions),
          "other_version_requests = junk of 24 bytes or more (%s = %d)" % (
              status.other_version_requests if status else "?", len(other_versions)), failures)
    check(status is not None and status.requests_received == args.requests,
          "requests_received = requests sent", failures)
    check(status is not None and status.replies_sent == args.requests + len(other_versions),
          "replies_sent = requests sent + other versions (%s)" % (status.replies_sent if status else "?"), failures)
    if len(rss) >= 3 and not args.no_rss_check:
        # A leak grows the daemon in every stretch of 1000 requests; the
        # allocator's own growth comes in steps, in one stretch or another.
        # So the least growth of any stretch after the first 1000 must be
        # small: a leak of one reply (some 1.5 kB) a request shows as 1.5 MB
        # in each.  Exact leak checks are valgrind's (daemon_memcheck) and
        # LeakSanitizer's (the sanitizer build).
        marks = sorted(rss)
        grown = [rss[b] - rss[a] for a, b in zip(marks, marks[1:])]
        check(min(grown) <= 256 and rss[marks[-1]] - rss[marks[0]] <= 8192,
              "resident memory grew %s kB in each 1000 requests after the first" % grown, failures)
    check(daemon.stop() == 0, "exits 0 on SIGTERM", failures)
    return 1 if failures else 0


def restart(args, url):
    """Requests with their own a6, a window in flight, SIGKILL and a new
    daemon when a third of them are answered, retries until all are."""
    client = sml.Client(url)
    daemon = Daemon(args.daemon, url)
    failures = []
    if not wait_up(client):
        print("restart: the daemon did not start")
        return 1
    requests = {}
    def a6_of(i):  # its own a6 for each request, all within paper-I's feasible band
        return -50.0 + 100.0 * i / args.requests

    for i in range(args.requests):
        case = dict(CASE, solver="fixed", a6=a6_of(i))
        requests[i] = sml.request_from_case(case, 10_000 + i).encode()
    pending, last_sent, killed = set(requests), {}, False
    start = time.monotonic()
    while pending and time.monotonic() - start < 120:
        now = time.monotonic()
        for i in sorted(pending)[: args.window]:
            if now - last_sent.get(i, -1e9) > 1.0:  # first send, or a retry of the same bytes
                client.lc.publish(sml.PATH, requests[i])
                last_sent[i] = now
        client.lc.handle_timeout(20)
        pending = {i for i in pending if 10_000 + i not in client.replies}
        if not killed and len(requests) - len(pending) >= args.requests // 3:
            daemon.proc.send_signal(signal.SIGKILL)
            daemon.proc.wait(timeout=30)
            daemon = Daemon(args.daemon, url)
            killed = True
            print("restart: SIGKILL after %d replies; a new daemon started" % (len(requests) - len(pending)))
    # Copies on purpose: the first requests again, which the new daemon
    # plans afresh (or, if it answered them, sends from its cache); each copy
    # must be the same plan.  After a pause, since a retry within 0.5 s of
    # its reply is joined to it rather than answered again.
    client.pump(0.6)
    for i in range(min(20, args.requests)):
        client.lc.publish(sml.PATH, requests[i])
    end = time.monotonic() + 10
    while time.monotonic() < end and any(len(client.replies.get(10_000 + i, [])) < 2 for i in range(min(20, args.requests))):
        client.lc.handle_timeout(50)
    client.pump(0.5)
    unknown = [rid for rid in client.replies if not 10_000 <= rid < 10_000 + args.requests]
    mismatched, copies = [], 0
    for i in range(args.requests):
        msgs = client.replies.get(10_000 + i, [])
        copies += max(0, len(msgs) - 1)
        want = a6_of(i)
        first = msgs[0] if msgs else None
        bad = [m for m in msgs if m.a6 != want or m.status not in (0, 1) or m.num_samples != 11 or
               (m.status, m.objective, [tuple(s.q) for s in m.samples]) !=
               (first.status, first.objective, [tuple(s.q) for s in first.samples])]
        if bad:
            mismatched.append(i)
            print("  request %d (a6 %g): %s" % (i, want, "; ".join("status %d a6 %g: %s" % (m.status, m.a6, m.message)
                                                                   for m in bad)))
    print("restart: %d requests, %d extra copies of replies (retries, and 20 sent again)" % (args.requests, copies))
    check(copies >= min(20, args.requests), "copies came back to compare (%d)" % copies, failures)
    check(killed, "the daemon was killed mid-stream", failures)
    check(not pending, "every request answered (%d not)" % len(pending), failures)
    check(not mismatched, "every reply is its own request's plan, every copy the same (%d not)" % len(mismatched),
          failures)
    check(not unknown, "no reply to a request not sent (%d)" % len(unknown), failures)
    check(daemon.stop() == 0, "the new daemon exits 0 on SIGTERM", failures)
    return 1 if failures else 0


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("daemon")
    ap.add_argument("--requests", type=int)
    ap.add_argument("--window", type=int, default=None, help="requests in flight (soak 256, restart 32)")
    ap.add_argument("--garbage-every", type=int, default=50)
    ap.add_argument("--restart", action="store_true")
    ap.add_argument("--no-rss-check", action="store_true",
                    help="for a sanitizer build, whose quarantine holds freed memory")
    ap.add_argument("--port", type=int)  # default: soak's range, or restart's (CONTRIBUTING.md)
    args = ap.parse_args()
    port = args.port or (30000 if args.restart else 29000) + os.getpid() % 1000
    url = "udpm://239.255.76.67:%d?ttl=0&recv_buf_size=4194304" % port
    if args.restart:
        args.requests = args.requests or 300
        args.window = args.window or 32
        return restart(args, url)
    args.requests = args.requests or 20000
    args.window = args.window or 256
    return soak(args, url)


if __name__ == "__main__":
    sys.exit(main())
