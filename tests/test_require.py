#!/usr/bin/env python3
"""A test that cannot run here skips with its reason, and under
SM_REQUIRE_ALL=1 (what .ci/run sets) fails instead, naming what is missing
(support/require.py).

The machine without multicast is made, not hoped for: `unshare -rn` gives
CTest a network namespace with no route at all, where a network test run
through support/needs_multicast.py, in a CTest file of its own, would
skip.  Outside it, the stand-in for a test CMake could not build
(support/missing.py), a unittest skip, and the receive-buffer check.

CTest runs it; the build's CTest comes from sm_build."""
import os
import subprocess
import sys
import tempfile
import unittest

import require
from sm_build import CTEST, SOURCE

SUPPORT = os.path.join(SOURCE, "tests", "support")


def env(required):
    e = dict(os.environ)
    e.pop("SM_REQUIRE_ALL", None)
    if required:
        e["SM_REQUIRE_ALL"] = "1"
    return e


class WithoutMulticast(unittest.TestCase):
    def setUp(self):
        probe = subprocess.run(["unshare", "-rn", "true"], capture_output=True)
        if probe.returncode != 0:
            require.skip(self, "unshare -rn is not allowed here: %s" % probe.stderr.decode().strip())
        self.tmp = tempfile.TemporaryDirectory()
        # A network test as tests/CMakeLists.txt registers one
        # (sm_add_network_test), in a CTest file of its own.
        with open(os.path.join(self.tmp.name, "CTestTestfile.cmake"), "w") as f:
            f.write('add_test(net "%s" "%s" "%s" -c "pass")\n' % (
                sys.executable, os.path.join(SUPPORT, "needs_multicast.py"), sys.executable))
            f.write("set_tests_properties(net PROPERTIES SKIP_RETURN_CODE 77)\n")

    def tearDown(self):
        self.tmp.cleanup()

    def ctest(self, required):
        return subprocess.run(["unshare", "-rn", CTEST, "--test-dir", self.tmp.name, "--output-on-failure"],
                              capture_output=True, text=True, env=env(required), timeout=120)

    def test_a_network_test_skips_outside_ci(self):
        p = self.ctest(required=False)
        self.assertEqual(p.returncode, 0, p.stdout + p.stderr)
        self.assertIn("Skipped", p.stdout)

    def test_and_fails_under_require_all(self):
        p = self.ctest(required=True)
        self.assertNotEqual(p.returncode, 0, p.stdout)
        self.assertIn("Failed", p.stdout)
        self.assertIn("SM_REQUIRE_ALL=1, and this test cannot run", p.stdout)
        self.assertIn("no multicast route", p.stdout)


class Skips(unittest.TestCase):
    def test_missing_at_configure_time(self):
        script = os.path.join(SUPPORT, "missing.py")
        p = subprocess.run([sys.executable, script, "No JUnit 5"], capture_output=True, text=True, env=env(False))
        self.assertEqual((p.returncode, p.stdout.strip()), (77, "skipped: No JUnit 5"))
        p = subprocess.run([sys.executable, script, "No JUnit 5"], capture_output=True, text=True, env=env(True))
        self.assertEqual(p.returncode, 1)
        self.assertIn("cannot run: No JUnit 5", p.stdout)

    def test_a_unittest_skip(self):
        """skip_unless on a method that would fail if it ran."""
        code = ("import unittest, require\n"
                "class T(unittest.TestCase):\n"
                "    @require.skip_unless(False, 'no frobnicator')\n"
                "    def test_it(self):\n"
                "        raise AssertionError('ran')\n"
                "unittest.main()\n")
        run = lambda required: subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,  # noqa: E731
                                              env=dict(env(required), PYTHONPATH=SUPPORT))
        p = run(False)
        self.assertEqual(p.returncode, 0, p.stderr)
        self.assertIn("skipped=1", p.stderr)
        p = run(True)
        self.assertEqual(p.returncode, 1, p.stderr)
        self.assertIn("cannot run: no frobnicator", p.stderr)
        self.assertNotIn("ran", p.stderr.replace("Ran 1 test", ""))

    def test_receive_buffer_below_what_the_url_asks(self):
        url = "udpm://239.255.76.67:7667?ttl=0&recv_buf_size=4194304"
        self.assertEqual(require.recv_buf_size(url), 4194304)
        self.assertEqual(require.recv_buf_size("udpm://239.255.76.67:7667?ttl=0"), 0)
        with self.assertRaises(unittest.SkipTest if not require.required() else AssertionError) as raised:
            require.receive_buffer(self, url, cap=212992)
        self.assertIn("net.core.rmem_max is 212992, below the 4194304 bytes", str(raised.exception))
        self.assertIn("sudo sysctl -w net.core.rmem_max=4194304", str(raised.exception))
        require.receive_buffer(self, url, cap=4194304)  # enough: nothing to say
        require.receive_buffer(self, "udpm://239.255.76.67:7667?ttl=0", cap=212992)  # asks for nothing


if __name__ == "__main__":
    unittest.main()
