#!/usr/bin/env python3
"""needs_multicast.py CMD [ARG ...]: runs CMD when this host can send LCM's
UDP multicast to itself, else exits 77, which CTest's SKIP_RETURN_CODE
reports as skipped, with the reason (under SM_REQUIRE_ALL: exits 1, a
failure that names it; require.py).

The probe is what every LCM test needs: open a udpm URL (LCM refuses one it
has no route for) and hear one's own message on it within 2 s.  Its port,
4000 to 4999, is no test's (CONTRIBUTING.md: the ranges)."""
import os
import sys
import time

import require


def probe():
    try:
        import lcm
    except ImportError as e:
        return "no lcm module for %s: %s" % (sys.executable, e)
    url = "udpm://239.255.76.67:%d?ttl=0" % (4000 + os.getpid() % 1000)
    try:
        lc = lcm.LCM(url)
    except Exception as e:  # LCM says only that it could not
        return ("LCM cannot open %s (%s): this host has no multicast route; "
                "sudo ip route add 224.0.0.0/4 dev lo" % (url, e))
    heard = []
    lc.subscribe("SELFMOTION_PROBE", lambda ch, data: heard.append(data))
    token = ("probe %d" % os.getpid()).encode()
    end = time.monotonic() + 2.0
    while token not in heard and time.monotonic() < end:
        lc.publish("SELFMOTION_PROBE", token)
        lc.handle_timeout(100)
    if token not in heard:
        return "%s opens but its own messages do not come back (a firewall, or multicast off on lo)" % url
    return None


def main():
    if len(sys.argv) < 2:
        print(__doc__, file=sys.stderr)
        return 2
    why = probe()
    if why:
        return require.exit_code(why)
    os.execvp(sys.argv[1], sys.argv[1:])


if __name__ == "__main__":
    sys.exit(main())
