#!/usr/bin/env python3
"""lcm-spy's plugins without a display: three requests (obstacles; an
infeasible path; a repair with self-motions) are planned by
selfmotion-plan's log replay, and the trajectory plugin's JUnit test
(tests/spy/) reads the request log and the replies and checks what it would
draw; the monitor plugin's checks its progress bars and heartbeat table.
Both feed their channels junk and another version's messages too.

CTest runs it; the build's programs come from sm_build, the Java class
path and JUnit's console from the environment CTest sets."""
import json
import os
import subprocess
import sys
import tempfile

import lcm
import selfmotion_lcm as sml
from sm_build import CASES, PLAN, TEST_CASES

SET_UTIME = 1766300000000000


def case(folder, name):
    with open(os.path.join(folder, name + ".json")) as f:
        return json.load(f)


def main():
    cases = [case(CASES, "paper-I-obstacles"), case(CASES, "paper-II-bad1"),
             dict(case(TEST_CASES, "repair-self-motion"), repair=True)]
    with tempfile.TemporaryDirectory() as tmp:
        requests, replies = os.path.join(tmp, "requests.lcmlog"), os.path.join(tmp, "replies.lcmlog")
        log = lcm.EventLog(requests, "w", overwrite=True)
        for k, c in enumerate(cases):
            log.write_event(1000 * k, sml.OBSTACLES, sml.obstacles_from_case(c, SET_UTIME + k).encode())
            log.write_event(1000 * k + 1, sml.PATH, sml.request_from_case(c, 100 + k).encode())
        log.close()
        subprocess.run([PLAN, "--lcm-log-in", requests, "--lcm-log-out", replies], check=True, timeout=120)
        java = os.environ.get("SM_JAVA", "java")
        p = subprocess.run([java, "-Djava.awt.headless=true", "-Dselfmotion.spy.requests=" + requests,
                            "-Dselfmotion.spy.replies=" + replies, "-jar", os.environ["SM_JUNIT_CONSOLE"],
                            "-cp", os.environ["SM_SPY_TEST_CLASSPATH"], "--select-class", "selfmotion.spy.SceneTest",
                            "--select-class", "selfmotion.spy.MonitorTest", "--fail-if-no-tests",
                            "--disable-banner", "--details=tree"], timeout=300)
        return p.returncode


if __name__ == "__main__":
    sys.exit(main())
