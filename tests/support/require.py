"""What a test does when this host lacks something it needs (multicast, a
tool, a permission): it skips, with the reason, or, when SM_REQUIRE_ALL is
set (CI's .ci/run sets it to 1), it fails and names what is missing, so
that a run in which a part went untested cannot pass.

The test programs import it (tests/support is on their PYTHONPATH);
needs_multicast.py and missing.py, beside it, run it as CTest's wrapper."""
import functools
import os
import sys

SKIP = 77  # CTest's SKIP_RETURN_CODE for the tests that can skip


def required():
    return os.environ.get("SM_REQUIRE_ALL", "") not in ("", "0")


def why(reason):
    if required():
        return "SM_REQUIRE_ALL=%s, and this test cannot run: %s" % (os.environ["SM_REQUIRE_ALL"], reason)
    return "skipped: %s" % reason


def skip(test, reason):
    """In a unittest.TestCase: skipTest, or fail under SM_REQUIRE_ALL."""
    if required():
        test.fail(why(reason))
    test.skipTest(reason)


def skip_unless(condition, reason):
    """unittest.skipUnless, failing instead under SM_REQUIRE_ALL."""
    def decorate(method):
        if condition:
            return method

        @functools.wraps(method)
        def cannot_run(self, *args, **kwargs):
            skip(self, reason)
        return cannot_run
    return decorate


def exit_code(reason):
    """For a whole test program: the reason printed, and 77 (skipped) or 1."""
    print(why(reason))
    return 1 if required() else SKIP


def recv_buf_size(url):
    """The receive buffer an LCM URL asks for (recv_buf_size=), or 0."""
    for option in url.partition("?")[2].split("&"):
        key, _, value = option.partition("=")
        if key == "recv_buf_size":
            return int(value)
    return 0


def rmem_max(path="/proc/sys/net/core/rmem_max"):
    """The kernel's cap on a socket's receive buffer, or None off Linux."""
    try:
        with open(path) as f:
            return int(f.read())
    except OSError:
        return None


def receive_buffer(test, url, cap=None):
    """For a test whose replies are over 200 KB: LCM sends them in
    fragments, and those that do not fit the socket's receive buffer are
    dropped, so below the buffer the URL asks for the test would fail as a
    timeout; it says why instead (skip, or fail under SM_REQUIRE_ALL)."""
    asked, cap = recv_buf_size(url), rmem_max() if cap is None else cap
    if asked and cap is not None and cap < asked:
        skip(test, "its replies are over 200 KB, and net.core.rmem_max is %d, below the %d bytes its URL asks "
                   "for (recv_buf_size), so the kernel would drop their fragments: "
                   "sudo sysctl -w net.core.rmem_max=%d" % (cap, asked, asked))
