#!/usr/bin/env bash
# Sets up, builds and runs every test: the normal build (build/); the tests
# that cross the LCM boundary again built with GCC -O3 -flto (build-o3/: LCM's
# C code puns doubles through int64_t, and each optimisation level inlines it
# differently: built without -fno-strict-aliasing, -O2 lost request fields in
# test_lcm_glue and test_lcm_contract, -O3 in test_lcm_contract only); then
# the whole suite again built with AddressSanitizer and UndefinedBehavior-
# Sanitizer (build-sanitize/, where any report fails its test).  CI runs
# exactly this.  --quick runs the normal build only.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
"$root/tools/setup.sh"
"$root/tools/build.sh"
(cd "$root/build" && ctest --output-on-failure -j "$(nproc)")
[ "${1:-}" = --quick ] && exit 0
echo "test: the LCM tests again, built with -O3 -flto (build-o3/)"
CC=gcc cmake -S "$root" -B "$root/build-o3" -G Ninja -DSM_WERROR=ON -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$root/build-o3"
(cd "$root/build-o3" && ctest --output-on-failure -j "$(nproc)" -L lcm)
echo "test: again with ASan and UBSan (build-sanitize/)"
cmake -S "$root" -B "$root/build-sanitize" -G Ninja -DSM_WERROR=ON -DSM_SANITIZE=ON >/dev/null
cmake --build "$root/build-sanitize"
cd "$root/build-sanitize"
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1 \
  ctest --output-on-failure -j "$(nproc)"
