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
"$root/tools/setup.sh" xvfb x11-utils xdotool imagemagick
"$root/tools/build.sh" >/dev/null
mkdir -p "$(dirname "$shot")"
url="udpm://239.255.76.67:$((50000 + $$ % 10000))?ttl=0"
display=:$((90 + $$ % 100))

pids=()
trap 'kill "${pids[@]}" 2>/dev/null || true' EXIT
Xvfb "$display" -screen 0 1400x900x24 -nolisten tcp &
pids+=($!)
export DISPLAY=$display
for _ in $(seq 50); do xdpyinfo >/dev/null 2>&1 && break; sleep 0.1; done
"$root/build/selfmotiond" --lcm-url "$url" --log-level warn &
pids+=($!)
"$root/build/selfmotion-spy" --lcm-url="$url" >/dev/null 2>&1 &
pids+=($!)
sleep 4   # the JVM and lcm-spy's window
"$root/build/selfmotion-client" --lcm-url "$url" --quiet "$root/../shared/cases/paper-I-obstacles.json"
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
