#!/usr/bin/env bash
# Sets up, builds and runs every test, twice: the normal build (build/), then
# the whole suite again built with AddressSanitizer and UndefinedBehavior-
# Sanitizer (build-sanitize/, where any report fails its test).  CI runs
# exactly this.  --quick runs the normal build only.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
"$root/tools/setup.sh"
"$root/tools/build.sh"
(cd "$root/build" && ctest --output-on-failure -j "$(nproc)")
[ "${1:-}" = --quick ] && exit 0
echo "test: again with ASan and UBSan (build-sanitize/)"
cmake -S "$root" -B "$root/build-sanitize" -G Ninja -DSM_WERROR=ON -DSM_SANITIZE=ON >/dev/null
cmake --build "$root/build-sanitize"
cd "$root/build-sanitize"
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1 \
  ctest --output-on-failure -j "$(nproc)"
