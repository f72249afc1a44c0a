#!/usr/bin/env bash
# Starts lcm-spy (from the project's LCM) with selfmotion's generated types on
# the classpath, so every SELFMOTION_* channel decodes.
#   tools/spy.sh [LCM_URL]     (default: $LCM_DEFAULT_URL, else LCM's own ttl=0 URL)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
url=${1:-${LCM_DEFAULT_URL:-udpm://239.255.76.67:7667?ttl=0}}
jar=$root/build/lcmtypes/selfmotion_lcmtypes.jar
[ -f "$jar" ] || { "$root/tools/setup.sh" && "$root/tools/build.sh" >/dev/null; }
spy=$(ls "$root"/.venv/lib/python3*/site-packages/bin/lcm-spy | head -n 1)
CLASSPATH="$jar${CLASSPATH:+:$CLASSPATH}" exec "$spy" --lcm-url="$url"
