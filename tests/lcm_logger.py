"""lcm-logger for the tests that record a session: started on a URL and
waited for until it records, and logs read and written as lists of
(timestamp, channel, data)."""
import subprocess
import time

import lcm
from sm_build import LCM_LOGGER


def start(url, path):
    """lcm-logger writing what it hears on url to path, flushed often."""
    return subprocess.Popen([LCM_LOGGER, "-f", "--flush-interval=10", "-l", url, path],
                            stdout=subprocess.DEVNULL)


def wait_until_logged(lc, path, nonce, timeout=30.0):
    """Publishes nonce on TEST_SYNC until lcm-logger has written it: it is
    then listening, and has everything published before.  Between sends
    lc handles what arrives, so its own subscriptions keep up."""
    end = time.monotonic() + timeout
    while not any(ch == "TEST_SYNC" and data == nonce for _, ch, data in logged_so_far(path)):
        assert time.monotonic() < end, "lcm-logger did not record %r within %g s" % (nonce, timeout)
        lc.publish("TEST_SYNC", nonce)
        for _ in range(5):
            lc.handle_timeout(10)


def read_events(path):
    return [(e.timestamp, e.channel, e.data) for e in lcm.EventLog(path, "r")]


def logged_so_far(path):
    """The events written yet; none while the file is not there."""
    try:
        return read_events(path)
    except (IOError, OSError, ValueError):
        return []


def write_events(path, events):
    log = lcm.EventLog(path, "w", overwrite=True)
    for timestamp, channel, data in events:
        log.write_event(timestamp, channel, data)
    log.close()
