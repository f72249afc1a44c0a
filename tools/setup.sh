#!/usr/bin/env bash
# Installs what the build, the tests and the tools need: Debian packages
# (apt-get) and the project's Python virtual environment (.venv).  Safe to run
# again; when everything is present it only checks, in well under a second.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)

# Extra Debian packages may be named on the command line (tools/spy-shot.sh
# asks for xvfb, x11-utils, xdotool and imagemagick).
# systemd brings systemd-analyze, which verifies the installed unit file.
debs=(cmake ninja-build make gcc g++ libc6-dev libccd-dev libnlopt-dev libcjson-dev libcmocka-dev valgrind systemd "$@")
# A python3 that can make a virtual environment may come from elsewhere
# (pyenv); only ask Debian for one when it cannot.
python3 -c 'import ensurepip, venv' 2>/dev/null || debs+=(python3 python3-venv)
# javac and jar build the LCM types' jar and the plugins for lcm-spy; JUnit
# 5 (Debian's) runs the plugins' unit test.
command -v javac >/dev/null && command -v jar >/dev/null || debs+=(default-jdk-headless)
debs+=(junit5)

missing=()
for p in "${debs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "setup: installing ${missing[*]}"
  sudo=; [ "$(id -u)" -eq 0 ] || sudo=sudo
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

# The Python packages, pinned in pyproject.toml (its dependencies and its
# test extra), so that every machine runs the same tools; read by the
# venv's Python (tomllib: 3.11 or later), and a failure stops here.
venv=$root/.venv
[ -x "$venv/bin/python" ] || python3 -m venv "$venv"
pins=$("$venv/bin/python" - "$root/pyproject.toml" <<'PY'
import sys, tomllib
with open(sys.argv[1], "rb") as f:
    project = tomllib.load(f)["project"]
print("\n".join(project["dependencies"] + project["optional-dependencies"]["test"]))
PY
)
mapfile -t pips <<<"$pins"
((${#pips[@]})) && [ -n "${pips[0]}" ] || { echo "setup: no pins in pyproject.toml" >&2; exit 1; }
if ! "$venv/bin/python" - "${pips[@]}" <<'PY' 2>/dev/null
import sys
from importlib.metadata import version
sys.exit(any(version(n) != v for n, v in (p.split("==") for p in sys.argv[1:])))
PY
then
  echo "setup: installing ${pips[*]} into .venv"
  "$venv/bin/pip" install -q --disable-pip-version-check "${pips[@]}"
fi
