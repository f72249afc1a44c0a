#!/usr/bin/env bash
# Checks selfmotion-spy on a virtual display: starts Xvfb, selfmotiond and
# lcm-spy on a private URL, sends one request through the client, opens the
# decoded SELFMOTION_TRAJECTORY message (a double click on its row) and
# saves a screenshot (the channel list with each selfmotion type, and the
# reply's fields) for a person to look at.  It fails when the client gets no
# ok reply or lcm-spy opens no viewer for the reply's channel, which it
# names only once the message decodes with the types jar.
#   tools/spy-shot.sh [OUT.png]      (default out/lcm-spy.png)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
shot=${1:-$root/out/lcm-spy.png}
mkdir -p "$(dirname "$shot")"
. "$root/tools/spy-session.sh"
sleep 3   # a few heartbeats on SELFMOTION_STATUS too
# The rows are sorted by channel name: LCM_SELF_TEST, then the five
# SELFMOTION_* channels, SELFMOTION_TRAJECTORY last (the 6th row).
xdotool mousemove 60 107 click --repeat 2 --delay 80 1
sleep 2
# Without a window manager the viewer opens over the list: move it beside.
viewers=$(xdotool search --name SELFMOTION_TRAJECTORY 2>/dev/null || true)
[ -n "$viewers" ] || { echo "spy-shot: lcm-spy opened no SELFMOTION_TRAJECTORY viewer" >&2; exit 1; }
for w in $viewers; do
  xdotool windowmove "$w" 790 0 windowsize "$w" 600 880
done
sleep 2
import -window root "$shot"
echo "$shot"
