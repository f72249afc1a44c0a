#!/usr/bin/env python3
"""What another version, or junk, puts on selfmotion's channels, against
this build's listeners.

- selfmotion-client plans through a bus where a daemon of another version
  sends heartbeats and junk arrives on every channel: its reply is
  selfmotion-plan's JSON, and each channel's undecodable messages are
  named once on stderr.
- The daemon: while another version's heartbeat is heard, a request of
  another version of the types is left to that daemon; junk on the
  heartbeat channel (one byte, or a heartbeat-like packet whose version
  string breaks the rule) is counted as a decode error and changes no
  routing: the old request is refused at once, naming its fingerprint.
- selfmotion-plot reads an LCM log with junk on every channel as it reads
  the log without it, and names each channel once.

CTest runs it; the build's programs come from sm_build."""
import json
import os
import subprocess
import tempfile
import threading
import time
import unittest

import lcm
import selfmotion_lcm as sml
from plans import plan_json, same
from sm_build import CASES, CLIENT, DAEMON, PLAN, PLOT

PORT = 8000 + 3 * (os.getpid() % 333)  # three ports of its own (CONTRIBUTING.md: the ranges)
OTHER_FINGERPRINT = bytes.fromhex("0123456789abcdef")
SET_UTIME = 1767000000000000


def url(k):
    return "udpm://239.255.76.67:%d?ttl=0&recv_buf_size=4194304" % (PORT + k)


def case(name):
    with open(os.path.join(CASES, name + ".json")) as f:
        return json.load(f)


def other_version(message):
    """The message's bytes as a build of other types would send them: the
    same layout after another fingerprint."""
    return OTHER_FINGERPRINT + message.encode()[8:]


def heartbeat_of(version, instance="old-host:1"):
    m = sml.daemon_status_t()
    m.utime, m.version, m.instance, m.workers, m.fleet_size = int(time.time() * 1e6), version, instance, 1, 1
    return other_version(m)


# One byte, a few bytes of nothing, and one of this version's types cut short.
JUNK = (b"\x7f", b"\x00" * 5, sml.daemon_status_t().encode()[:11])
CHANNELS = (sml.PATH, sml.OBSTACLES, sml.TRAJECTORY, sml.PROGRESS, sml.STATUS, sml.ARM_PATH, sml.ARM_OBSTACLES,
            sml.ARM_TRAJECTORY, sml.ARM_PROGRESS)


class Noise(threading.Thread):
    """Publishes, every 20 ms until stopped, what another version's daemon
    would (its heartbeat) and junk on every channel."""

    def __init__(self, bus_url, heartbeat=True, channels=CHANNELS):
        super().__init__(daemon=True)
        self.lc, self.heartbeat, self.channels = lcm.LCM(bus_url), heartbeat, channels
        self.halt, self.sent = threading.Event(), 0

    def run(self):
        while not self.halt.is_set():
            if self.heartbeat:
                self.lc.publish(sml.STATUS, heartbeat_of("0.4.0"))
            for channel in self.channels:
                for junk in JUNK:
                    self.lc.publish(channel, junk)
            self.sent += 1
            self.halt.wait(0.02)

    def stop(self):
        self.halt.set()
        self.join(timeout=10)


class Daemon:
    def __init__(self, k):
        self.url = url(k)
        self.proc = subprocess.Popen([DAEMON, "--lcm-url", self.url, "--log-level", "info"],
                                     stderr=subprocess.PIPE, text=True)
        self.client = sml.Client(self.url, undecoded=sml.Undecoded(say=lambda text: None))
        try:  # a loaded machine starts a daemon slowly; one that never beats is not left running
            self.wait(lambda: self.client.status is not None and self.client.status.instance, 30, "no heartbeat")
        except AssertionError:
            self.proc.kill()
            self.proc.communicate()
            raise

    def wait(self, done, seconds, what):
        end = time.monotonic() + seconds
        while not done():
            assert time.monotonic() < end, what
            self.client.lc.handle_timeout(20)

    def heartbeat_after(self, utime):
        """The daemon's first heartbeat sent after utime (its counters)."""
        self.wait(lambda: self.client.status is not None and self.client.status.utime > utime, 5, "no heartbeat")
        return self.client.status

    def stop(self):
        self.proc.terminate()
        err = self.proc.communicate(timeout=30)[1]
        assert self.proc.returncode == 0, err
        return err


class ClientThroughNoise(unittest.TestCase):
    def test_client_plans_through_another_version_and_junk(self):
        """The client starts first and retries: for a second, before the
        daemon is up, it hears nothing but the noise."""
        noise, daemon = Noise(url(0)), None
        noise.start()
        with tempfile.TemporaryDirectory() as tmp:
            saved = os.path.join(tmp, "reply.json")
            client = subprocess.Popen([CLIENT, "--lcm-url", url(0), "--retry-after", "0.5", "--quiet", "--save",
                                       saved, os.path.join(CASES, "paper-I-obstacles.json")],
                                      stderr=subprocess.PIPE, text=True)
            try:
                time.sleep(1.0)
                daemon = Daemon(0)
                err = client.communicate(timeout=120)[1]
            finally:
                client.kill()
                noise.stop()
                daemon_err = daemon.stop() if daemon else ""
            self.assertEqual(client.returncode, 0, err)
            with open(saved) as f:
                got = json.load(f)
        self.assertGreater(noise.sent, 10)  # so "once" means once of many
        want = plan_json(case("paper-I-obstacles"))
        for key in ("status", "a6", "objective", "evaluations", "samples"):
            self.assertTrue(same(got[key], want[key]), key)
        lines = err.splitlines()
        # Each channel it listens on named once, however many came; the
        # status channel twice, whichever came first: its junk, and the
        # other version's heartbeat.
        for channel in (sml.TRAJECTORY, sml.PROGRESS, sml.STATUS, sml.ARM_TRAJECTORY, sml.ARM_PROGRESS):
            named = [line for line in lines if line.startswith("selfmotion-client: %s: " % channel)]
            self.assertEqual(len(named), 2 if channel == sml.STATUS else 1, (channel, err))
        heartbeats = [line for line in lines if "a heartbeat of a selfmotion 0.4.0 daemon" in line]
        self.assertEqual(len(heartbeats), 1, err)
        self.assertTrue("a daemon of selfmotion 0.4.0 is on the bus" in daemon_err,
                        "the daemon did not log the other version's daemon")


class Routing(unittest.TestCase):
    def setUp(self):
        self.daemon = Daemon(1)
        self.request = sml.request_from_case(case("paper-I"), 901)
        self.lc = lcm.LCM(self.daemon.url)

    def tearDown(self):
        self.daemon.stop()

    def send_old(self, request_id):
        self.request.request_id = request_id
        self.lc.publish(sml.PATH, other_version(self.request))

    def listen(self, seconds):
        self.end = time.monotonic() + seconds
        while time.monotonic() < self.end:
            self.daemon.client.lc.handle_timeout(20)

    def test_old_request_is_left_to_the_old_daemon(self):
        noise = Noise(self.daemon.url, heartbeat=True, channels=())
        noise.start()
        try:
            self.listen(0.3)
            self.send_old(902)
            self.listen(1.0)
        finally:
            noise.stop()
        self.assertEqual(self.daemon.client.replies.get(902, []), [])
        status = self.daemon.heartbeat_after(int(time.time() * 1e6))
        self.assertEqual(status.other_version_requests, 1)

    def test_junk_on_the_heartbeats_changes_no_routing(self):
        before = self.daemon.heartbeat_after(0).decode_errors
        # One byte, and packets shaped as another version's heartbeat whose
        # version breaks the rule: too long, not printable, not ended.
        broken = bytearray(heartbeat_of("0.4.0"))
        broken[20] = 0x07
        unended = bytearray(heartbeat_of("0.4.0"))
        unended[25] = 0x41  # the NUL after "0.4.0"
        junk = [b"\x7f", heartbeat_of("9" * 64), bytes(broken), bytes(unended)]
        for packet in junk:
            self.lc.publish(sml.STATUS, packet)
        self.listen(0.2)
        self.send_old(903)
        start = time.monotonic()
        self.daemon.wait(lambda: 903 in self.daemon.client.replies, 2.0,
                         "junk on the heartbeats made the daemon leave the old request to nobody")
        self.assertLess(time.monotonic() - start, 2.0)
        reply = self.daemon.client.replies[903][0]
        self.assertEqual(reply.status, sml.joint_trajectory_t.STATUS_INVALID)
        self.assertIn("fingerprint 0123456789abcdef is another version", reply.message)
        status = self.daemon.heartbeat_after(int(time.time() * 1e6))
        self.assertEqual(status.decode_errors - before, len(junk))
        self.assertEqual(status.other_version_requests, 1)


class LogWithJunk(unittest.TestCase):
    def test_plot_reads_a_log_with_junk(self):
        with tempfile.TemporaryDirectory() as tmp:
            requests, replies = os.path.join(tmp, "requests.lcmlog"), os.path.join(tmp, "replies.lcmlog")
            log = lcm.EventLog(requests, "w", overwrite=True)
            c = case("paper-I-obstacles")
            log.write_event(0, sml.OBSTACLES, sml.obstacles_from_case(c, SET_UTIME).encode())
            log.write_event(1, sml.PATH, sml.request_from_case(c, 41).encode())
            log.close()
            subprocess.run([PLAN, "--lcm-log-in", requests, "--lcm-log-out", replies], check=True, timeout=120)
            clean = lcm.EventLog(replies, "r")
            events = [(e.channel, e.data) for e in clean]
            clean.close()
            noisy = os.path.join(tmp, "noisy.lcmlog")
            log = lcm.EventLog(noisy, "w", overwrite=True)
            t = 0
            for channel, data in events:
                for junk_channel in CHANNELS:
                    for junk in JUNK + (heartbeat_of("0.4.0"),):
                        log.write_event(t, junk_channel, junk)
                        t += 1
                log.write_event(t, channel, data)
                t += 1
            log.close()
            heard = []
            got = sml.read_log([noisy], undecoded=sml.Undecoded("reader", heard.append))
            self.assertEqual(got, sml.read_log([replies]))
            self.assertEqual(len(got), 1)
            # read_log reads both families' request, obstacle and reply channels
            read = (sml.PATH, sml.OBSTACLES, sml.TRAJECTORY, sml.ARM_PATH, sml.ARM_OBSTACLES, sml.ARM_TRAJECTORY)
            self.assertEqual(sorted(line.split(":")[1].strip() for line in heard), sorted(read))
            out = os.path.join(tmp, "figures")
            p = subprocess.run([PLOT, "--out-dir", out, noisy], capture_output=True, text=True, timeout=300)
            self.assertEqual(p.returncode, 0, p.stderr)
            named = [line for line in p.stderr.splitlines() if line.startswith("selfmotion-plot: SELFMOTION_")]
            self.assertEqual(len(named), len(read), p.stderr)
            self.assertTrue(p.stdout.split(), "no figures")


if __name__ == "__main__":
    unittest.main()
