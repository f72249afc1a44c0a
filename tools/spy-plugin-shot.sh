#!/usr/bin/env bash
# Checks selfmotion-spy's trajectory plugin on a virtual display: starts
# Xvfb, selfmotiond and selfmotion-spy on a private URL, sends
# paper-I-obstacles through the client, opens the plugin from the reply
# row's menu (a right click, then its second item: the first is lcm-spy's
# own viewer) and saves the plugin's window for a person to look at.  It
# fails when the window does not open, or draws nothing: the window must
# hold pixels of the obstacles' and the arm's colours (selfmotion-plot's),
# which the frame before it opened has none of.
#   tools/spy-plugin-shot.sh [OUT.png]      (default docs/lcm-spy-plugin.png)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
shot=${1:-$root/docs/lcm-spy-plugin.png}
mkdir -p "$(dirname "$shot")"
work=$(mktemp -d)
. "$root/tools/spy-session.sh"
sleep 2
import -window root "$work/before.png"
# The rows are sorted by channel name: LCM_SELF_TEST, then the five
# SELFMOTION_* channels, SELFMOTION_TRAJECTORY last (the 6th row).
xdotool mousemove 60 107 click 3
sleep 1
xdotool key Down Down Return
sleep 3
# lcm-spy titles a plugin's window with the channel's name.
windows=$(xdotool search --name "^SELFMOTION_TRAJECTORY$" 2>/dev/null || true)
[ -n "$windows" ] || { echo "spy-plugin-shot: the plugin's window did not open" >&2; exit 1; }
w=$(echo "$windows" | head -1)
xdotool windowmove "$w" 0 0 windowsize "$w" 900 760
sleep 2
import -window "$w" "$shot"

# Pixels within a few percent of a colour.
count() { convert "$1" -fuzz 6% -fill black +opaque "$2" -fill white -opaque "$2" -format "%[fx:int(mean*w*h+0.5)]" info:; }
status=0
for colour in "#9a9a9a obstacles" "#7f9fbf postures" "#2ca02c start" "#6a3d9a goal"; do
  set -- $colour
  before=$(count "$work/before.png" "$1") now=$(count "$shot" "$1")
  echo "spy-plugin-shot: $2 ($1): $now pixels in the plugin's window, $before before it opened"
  if [ "$now" -lt $((10 * before + 50)) ]; then status=1; fi   # lcm-spy has a few greys of its own
done
[ "$status" -eq 0 ] || { echo "spy-plugin-shot: the plugin drew nothing of that" >&2; exit 1; }
echo "$shot"
