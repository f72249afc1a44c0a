#!/usr/bin/env bash
# Configures and builds a preset of CMakePresets.json (default: build/,
# warnings are errors, as in CI).   tools/build.sh [default|ci|sanitize]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
preset=${1:-default}
cd "$root"
# Of the configure's report, only what it leaves out.
cmake --preset "$preset" | { grep -E "skipped" || true; }
cmake --build --preset "$preset" -j "$(nproc)"
