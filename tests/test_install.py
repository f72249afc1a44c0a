#!/usr/bin/env python3
"""The install, as a downstream project sees it.

This build is installed into a temporary prefix, which is then moved (the
prefix is relocatable).  From the moved prefix alone:
- examples/cpp (copied out of the checkout) configures and builds with
  find_package(selfmotion) and nothing but the prefix on CMAKE_PREFIX_PATH;
- the prefix's selfmotiond answers both examples, C++ and Python, with the
  plan selfmotion-plan (also the prefix's) prints for examples/request.json,
  to the bit; so does the planner's library linked into C++ in process;
- selfmotion-client and selfmotion-plot run from the prefix, and the pip
  package's console scripts with the prefix's types;
- selfmotion-spy puts the prefix's jar, with the types, on lcm-spy's class
  path;
- share/selfmotion/cases holds the repository's reference requests;
- the session, recorded with lcm-logger, is a CTest test of the example
  project through selfmotion_add_log_test, which passes, and fails once a
  recorded reply is altered.
docs/stack.md's table of channels names each type's fingerprint as this
build generated it, and the version.

CTest runs it; the build and its checkout come from sm_build."""
import glob
import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
import unittest

import lcm
import lcm_logger
import require
import selfmotion
from selfmotion import joint_trajectory_t
from sm_build import BUILD, CMAKE, CTEST, SOURCE, VERSION

PORT = 32000 + os.getpid() % 700  # CONTRIBUTING.md: the ranges
URL = "udpm://239.255.76.67:%d?ttl=0" % PORT
SUPERVISED_URL = "udpm://239.255.76.67:%d?ttl=0" % (3800 + os.getpid() % 100)
REQUEST = os.path.join(SOURCE, "examples", "request.json")
# Optional parts, as this build configured them (no JDK: no jar, no spy).
HAVE_JAR = os.path.exists(os.path.join(BUILD, "lcmtypes", "selfmotion_lcmtypes.jar"))
HAVE_SPY = os.path.exists(os.path.join(BUILD, "selfmotion-spy"))


def clean_env(**extra):
    """The environment without this build's paths (CTest sets them)."""
    env = {k: v for k, v in os.environ.items()
           if k not in ("PYTHONPATH", "SELFMOTION_PLAN", "CMAKE_PREFIX_PATH", "LCM_DEFAULT_URL")}
    env.update(extra)
    return env


def run(args, timeout=120, check=True, **kw):
    p = subprocess.run(args, capture_output=True, text=True, timeout=timeout, env=kw.pop("env", clean_env()),
                       **kw)
    if check and p.returncode != 0:
        raise AssertionError("%s: exit %d\n%s\n%s" % (" ".join(args), p.returncode, p.stdout, p.stderr))
    return p


def printed_plan(text):
    """The examples' "key value" lines: numbers as numbers."""
    out = {}
    for line in text.splitlines():
        key, _, value = line.partition(" ")
        if key in ("a6", "objective"):
            out[key] = float(value)
        elif key in ("status", "evaluations", "samples", "request_id", "obstacles_utime"):
            out[key] = int(value)
        elif key == "q_final":
            out[key] = [float(v) for v in value.split()]
    return out


class Install(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="sm-install-")
        cls.daemon = cls.logger = None
        try:
            cls.set_up()
        except BaseException:
            cls.tearDownClass()
            raise

    @classmethod
    def set_up(cls):
        stage, cls.prefix = os.path.join(cls.tmp, "stage"), os.path.join(cls.tmp, "prefix")
        cls.stage = stage
        run([CMAKE, "--install", BUILD, "--prefix", stage])
        os.rename(stage, cls.prefix)
        cls.bin = os.path.join(cls.prefix, "bin")
        cls.site = glob.glob(os.path.join(cls.prefix, "lib", "python3*", "site-packages"))[0]
        cls.examples = os.path.join(cls.tmp, "examples")
        shutil.copytree(os.path.join(SOURCE, "examples"), cls.examples)
        cls.example_build = os.path.join(cls.tmp, "example-build")
        # CMake's default generator (Unix Makefiles), and only the prefix.
        run([CMAKE, "-S", os.path.join(cls.examples, "cpp"), "-B", cls.example_build,
             "-DCMAKE_PREFIX_PATH=" + cls.prefix, "-DCMAKE_BUILD_TYPE=Release"])
        run([CMAKE, "--build", cls.example_build, "-j", str(os.cpu_count() or 2)], timeout=300)
        cls.want = cls.plan_json()

        cls.log = os.path.join(cls.tmp, "session.lcmlog")
        cls.logger = lcm_logger.start(URL, cls.log)
        cls.daemon = subprocess.Popen([os.path.join(cls.bin, "selfmotiond"), "--lcm-url", URL,
                                       "--log-level", "warn"], env=clean_env())
        lcm_logger.wait_until_logged(lcm.LCM(URL), cls.log, b"up")

    @classmethod
    def tearDownClass(cls):
        for p in (cls.daemon, cls.logger):
            if p and p.poll() is None:
                p.send_signal(signal.SIGINT)
                p.wait(timeout=60)
        shutil.rmtree(cls.tmp, ignore_errors=True)

    @classmethod
    def plan_json(cls):
        out = run([os.path.join(cls.bin, "selfmotion-plan"), REQUEST], check=False).stdout
        return json.loads(out)

    def assert_same_plan(self, got, kind):
        want = self.want
        self.assertEqual(want["status"], "ok")
        self.assertEqual(got["status"], 0, kind)
        for key in ("a6", "objective", "evaluations"):
            self.assertEqual(got[key], want[key], "%s: %s" % (kind, key))
        self.assertEqual(got["samples"], len(want["samples"]), kind)
        self.assertEqual(got["q_final"], want["samples"][-1]["q"], kind)

    # ---- the prefix ----

    def test_layout(self):
        paths = ["bin/selfmotiond", "bin/selfmotion-plan", "bin/selfmotion-client", "bin/selfmotion-plot",
                 "include/selfmotion/selfmotion.h", "lib/libselfmotion.a",
                 "include/lcmtypes/selfmotion_path_request_t.h",
                 "include/lcmtypes/selfmotion/joint_trajectory_t.hpp",
                 "share/selfmotion/lcmtypes/path_request_t.lcm",
                 "share/selfmotion/cmake/selfmotionConfig.cmake",
                 "share/selfmotion/cmake/selfmotionConfigVersion.cmake",
                 "share/selfmotion/systemd/selfmotiond.service", "share/selfmotion/procman/selfmotiond.procman"]
        paths += ["share/java/selfmotion_lcmtypes.jar"] if HAVE_JAR else []
        paths += ["share/java/selfmotion_spy.jar"] if HAVE_SPY else []
        paths += ["bin/selfmotion-spy"] if HAVE_SPY else []
        for path in paths:
            self.assertTrue(os.path.exists(os.path.join(self.prefix, path)), path)
        for name in ("selfmotion/joint_trajectory_t.py", "selfmotion_lcm.py", "selfmotion_client.py",
                     "selfmotion_plot.py"):
            self.assertTrue(os.path.exists(os.path.join(self.site, name)), name)

    def test_reference_cases(self):
        """The install carries the repository's reference requests, as
        they are, and its selfmotion-plan plans them."""
        installed = os.path.join(self.prefix, "share", "selfmotion", "cases")
        mine = sorted(os.path.relpath(p, os.path.join(SOURCE, "cases"))
                      for p in glob.glob(os.path.join(SOURCE, "cases", "*", "*.json")))
        self.assertEqual(sorted(os.path.relpath(p, installed) for p in glob.glob(os.path.join(installed, "*", "*"))),
                         mine)
        for name in mine:
            with open(os.path.join(SOURCE, "cases", name), "rb") as a, open(os.path.join(installed, name), "rb") as b:
                self.assertEqual(a.read(), b.read(), name)
        p = run([os.path.join(self.bin, "selfmotion-plan"), "--compact",
                 os.path.join(installed, "iiwa14", "srs-free.json")])
        self.assertEqual(json.loads(p.stdout)["status"], "ok")

    def supervisor_file(self, name):
        """The unit or stanza as installed, naming the prefix it was
        installed to, and as it reads once edited for the moved one."""
        with open(os.path.join(self.prefix, "share", "selfmotion", name)) as f:
            text = f.read()
        self.assertIn(os.path.join(self.stage, "bin", "selfmotiond") + " ", text)
        return text.replace(self.stage, self.prefix)

    def test_systemd_unit(self):
        """The stop fits the drain, it restarts on failure, LCM's URL is in
        the environment; systemd-analyze verify accepts it."""
        text = self.supervisor_file("systemd/selfmotiond.service")
        keys = dict(line.split("=", 1) for line in text.splitlines() if "=" in line and not line.startswith("#"))
        drain = float(keys["ExecStart"].split("--drain-seconds ")[1].split()[0])
        self.assertGreater(float(keys["TimeoutStopSec"]), drain + 1)
        self.assertEqual((keys["KillSignal"], keys["Restart"]), ("SIGTERM", "on-failure"))
        self.assertEqual(keys["Environment"], "LCM_DEFAULT_URL=udpm://239.255.76.67:7667?ttl=0")
        analyze = shutil.which("systemd-analyze")
        if not analyze:
            require.skip(self, "no systemd-analyze to verify the unit (Debian's systemd has it)")
        unit = os.path.join(self.tmp, "selfmotiond.service")
        with open(unit, "w") as f:
            f.write(text)
        p = run([analyze, "verify", unit], check=False)
        self.assertEqual((p.returncode, p.stderr), (0, ""))

    def test_procman_stanza(self):
        """The deputy's stop signal and allowance fit the drain; its command
        line, run as a deputy runs it (a shell), starts the prefix's daemon,
        which stops on that signal well inside the allowance."""
        text = self.supervisor_file("procman/selfmotiond.procman")
        attrs = {}
        for line in text.splitlines():
            line = line.strip()
            if " = " in line and not line.startswith("#"):
                key, value = line.rstrip(";").split(" = ", 1)
                attrs[key] = value.strip('"')
        drain = float(attrs["exec"].split("--drain-seconds ")[1].split()[0])
        allowed, sig = int(attrs["stop_time_allowed"]), int(attrs["stop_signal"])
        self.assertGreater(allowed, drain + 1)
        self.assertIn(sig, (signal.SIGINT, signal.SIGTERM))
        self.assertEqual(attrs["auto_respawn"], "true")
        command = attrs["exec"].replace("udpm://239.255.76.67:7667?ttl=0", SUPERVISED_URL)
        daemon = subprocess.Popen(["sh", "-c", "exec " + command], env=clean_env(), stderr=subprocess.PIPE,
                                  text=True)
        lc = lcm.LCM(SUPERVISED_URL)
        beats = []
        lc.subscribe("SELFMOTION_STATUS", lambda ch, data: beats.append(data))
        end = time.monotonic() + 10
        while not beats and time.monotonic() < end:
            lc.handle_timeout(50)
        self.assertTrue(beats, "the stanza's command did not start a daemon")
        daemon.send_signal(sig)
        start = time.monotonic()
        err = daemon.communicate(timeout=allowed)[1]
        self.assertEqual(daemon.returncode, 0, err)
        self.assertLess(time.monotonic() - start, allowed)

    def test_example_build_sees_only_the_prefix(self):
        """Nothing of the example's configuration points into this build or
        the checkout, but for LCM, which tools/setup.sh put in the checkout's
        venv and the package finds where selfmotion was built with it."""
        with open(os.path.join(self.example_build, "CMakeCache.txt")) as f:
            cache = f.read()
        self.assertNotIn(BUILD, cache)
        venv = os.path.join(SOURCE, ".venv")
        self.assertNotIn(SOURCE + "/", cache.replace(venv, "<lcm>"))
        self.assertIn("selfmotion_DIR:PATH=" + os.path.join(self.prefix, "share", "selfmotion", "cmake"), cache)

    def test_docs_name_the_types_fingerprints(self):
        with open(os.path.join(SOURCE, "docs", "stack.md")) as f:
            page = f.read()
        self.assertIn("fingerprints of the types of selfmotion %s." % VERSION, page)
        for name in ("path_request_t", "obstacle_set_t", "joint_trajectory_t", "plan_progress_t",
                     "daemon_status_t", "arm_path_request_t", "obstacle3_set_t", "arm_trajectory_t"):
            fingerprint = getattr(selfmotion, name)._get_packed_fingerprint().hex()
            self.assertIn("| `selfmotion.%s` | `%s` |" % (name, fingerprint), page)

    # ---- the examples against the prefix's daemon ----

    def test_cpp_example_over_lcm(self):
        p = run([os.path.join(self.example_build, "plan_over_lcm"), URL], timeout=60)
        got = printed_plan(p.stdout)
        self.assert_same_plan(got, "C++ over LCM")
        self.assertNotEqual(got["obstacles_utime"], 0)  # planned against the set it sent

    def test_python_example_over_lcm(self):
        p = run([sys.executable, os.path.join(self.examples, "python", "plan_over_lcm.py"), URL], timeout=60,
                env=clean_env(PYTHONPATH=self.site))
        got = printed_plan(p.stdout)
        self.assert_same_plan(got, "Python over LCM")
        self.assertNotEqual(got["obstacles_utime"], 0)

    def test_cpp_example_in_process(self):
        p = run([os.path.join(self.example_build, "plan_in_process"), REQUEST])
        self.assert_same_plan(printed_plan(p.stdout), "C++ in process")

    # ---- the tools from the prefix ----

    def test_client_and_plot_from_the_prefix(self):
        saved = os.path.join(self.tmp, "client.json")
        run([os.path.join(self.bin, "selfmotion-client"), "--lcm-url", URL, "--quiet", "--save", saved, REQUEST],
            timeout=60)
        with open(saved) as f:
            got = json.load(f)
        for key in ("a6", "objective", "evaluations", "samples"):
            self.assertEqual(got[key], self.want[key], key)
        figures = os.path.join(self.tmp, "figures")
        p = run([os.path.join(self.bin, "selfmotion-plot"), "--case", REQUEST, "--out-dir", figures, saved])
        self.assertEqual(sorted(os.path.basename(f) for f in p.stdout.split()),
                         ["example-envelope.png", "example-error.png", "example-joints.png"])

    @require.skip_unless(HAVE_SPY, "no JDK or no lcm-spy: no selfmotion-spy")
    def test_spy_class_path(self):
        p = run([os.path.join(self.bin, "selfmotion-spy"), "--class-path"])
        jar, plugins = p.stdout.strip().split(":")
        java = os.path.join(self.prefix, "share", "java")
        self.assertEqual(os.path.realpath(jar), os.path.realpath(os.path.join(java, "selfmotion_lcmtypes.jar")))
        self.assertEqual(os.path.realpath(plugins), os.path.realpath(os.path.join(java, "selfmotion_spy.jar")))
        javap = shutil.which("javap")
        if not javap:
            require.skip(self, "no javap (a JDK has it) to read the jars' classes")
        p = run([javap, "-cp", jar, "selfmotion.joint_trajectory_t"])
        self.assertIn("lcm.lcm.LCMEncodable", p.stdout)
        p = run([javap, "-cp", plugins, "selfmotion.spy.TrajectoryPlugin"])
        self.assertIn("implements lcm.spy.SpyPlugin", p.stdout)

    def test_pip_package(self):
        """pip install gives the console scripts; they plan with the
        prefix's types and selfmotion-plan."""
        src = os.path.join(self.tmp, "pysrc")
        os.makedirs(os.path.join(src, "tools"))
        for name in ("pyproject.toml", "README.md"):
            shutil.copy(os.path.join(SOURCE, name), src)
        for name in ("selfmotion_lcm.py", "selfmotion_client.py", "selfmotion_plot.py"):
            shutil.copy(os.path.join(SOURCE, "tools", name), os.path.join(src, "tools"))
        target = os.path.join(self.tmp, "pip")
        run([sys.executable, "-m", "pip", "install", "-q", "--disable-pip-version-check", "--no-deps",
             "--no-build-isolation", "--target", target, src], timeout=300)
        env = clean_env(PYTHONPATH=target + os.pathsep + self.site,
                        PATH=self.bin + os.pathsep + os.environ.get("PATH", ""))
        for script in ("selfmotion-client", "selfmotion-plot"):
            run([os.path.join(target, "bin", script), "--help"], env=env)
        saved = os.path.join(self.tmp, "pip-client.json")
        run([os.path.join(target, "bin", "selfmotion-client"), "--lcm-url", URL, "--quiet", "--save", saved,
             REQUEST], env=env, timeout=60)
        with open(saved) as f:
            self.assertEqual(json.load(f)["a6"], self.want["a6"])

    # ---- last: the recorded session as a log test ----

    def test_zz_recorded_session_is_a_log_test(self):
        lcm_logger.wait_until_logged(lcm.LCM(URL), self.log, b"done")
        self.logger.send_signal(signal.SIGINT)
        self.logger.wait(timeout=30)
        replies = [e for e in lcm.EventLog(self.log, "r") if e.channel == "SELFMOTION_TRAJECTORY"]
        self.assertGreaterEqual(len(replies), 4)  # C++, Python, and the two clients

        def ctest(log):
            run([CMAKE, "-S", os.path.join(self.examples, "cpp"), "-B", self.example_build,
                 "-DSELFMOTION_EXAMPLE_LOG=" + log])
            return run([CTEST, "--test-dir", self.example_build, "--output-on-failure"], check=False, timeout=120)

        p = ctest(self.log)
        self.assertEqual(p.returncode, 0, p.stdout + p.stderr)
        self.assertIn("recorded_session", p.stdout)

        # One recorded reply altered: the test names its request and fails.
        altered = os.path.join(self.tmp, "altered.lcmlog")
        out, changed = lcm.EventLog(altered, "w", overwrite=True), None
        for e in lcm.EventLog(self.log, "r"):
            data = e.data
            if e.channel == "SELFMOTION_TRAJECTORY" and changed is None:
                m = joint_trajectory_t.decode(data)
                if m.status == joint_trajectory_t.STATUS_OK:
                    m.objective += 1e-9
                    data, changed = m.encode(), m.request_id
            out.write_event(e.timestamp, e.channel, data)
        out.close()
        self.assertIsNotNone(changed)
        p = ctest(altered)
        self.assertNotEqual(p.returncode, 0)
        self.assertIn(str(changed), p.stdout)


if __name__ == "__main__":
    unittest.main(argv=[sys.argv[0], "-v"])
