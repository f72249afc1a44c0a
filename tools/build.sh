#!/usr/bin/env bash
# Configures and builds into build/ (warnings are errors, as in CI).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cmake -S "$root" -B "$root/build" -G Ninja -DSM_WERROR=ON >/dev/null
cmake --build "$root/build"
