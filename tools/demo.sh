#!/usr/bin/env bash
# Sets up, builds, starts selfmotiond on LCM's own multicast URL with ttl=0
# (nothing leaves the host), sends it every shared case over LCM and prints a
# table made from the replies, then stops the daemon.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
"$root/tools/setup.sh"
"$root/tools/build.sh" >/dev/null
url=${SM_DEMO_URL:-udpm://239.255.76.67:7667?ttl=0}
cases=${SM_CASES_DIR:-$root/../shared/cases}

"$root/build/selfmotiond" --lcm-url "$url" --log-level warn &
daemon=$!
trap 'kill "$daemon" 2>/dev/null || true' EXIT
"$root/.venv/bin/python" "$root/tools/lcm_cases.py" --lcm-url "$url" "$cases"/*.json
kill -TERM "$daemon"
wait "$daemon"
trap - EXIT
