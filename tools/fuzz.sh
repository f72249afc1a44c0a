#!/usr/bin/env bash
# Runs the two libFuzzer harnesses (tests/fuzz: the JSON request path and
# the LCM path) for SECONDS each (600 by default), built with clang, ASan and
# UBSan in build-fuzz/.  Each starts from the seed corpus tests/fuzz/corpus/
# NAME and keeps what it finds in build-fuzz/corpus-NAME; --merge adds the
# new inputs that reach new code to the seed corpus (CTest replays it).  A
# crash is saved as build-fuzz/crash-NAME-*; reproduce it with
# build/fuzz_NAME_replay FILE.
#   tools/fuzz.sh [SECONDS] [--merge]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
seconds=600 merge=0
for a in "$@"; do
  case $a in
    --merge) merge=1 ;;
    *) seconds=$a ;;
  esac
done
# libFuzzer's runtime is not in Debian's clang package but in
# libclang-rt-N-dev, N clang's major version.
"$root/tools/setup.sh" clang
"$root/tools/setup.sh" "libclang-rt-$(clang -dumpversion | cut -d. -f1)-dev"
CC=clang cmake -S "$root" -B "$root/build-fuzz" -G Ninja -DSM_FUZZ=ON >/dev/null
cmake --build "$root/build-fuzz" --target fuzz_json fuzz_lcm
status=0
for name in json lcm; do
  work=$root/build-fuzz/corpus-$name
  mkdir -p "$work"
  echo "fuzz: $name for $seconds s"
  (cd "$root/build-fuzz" &&
    ./fuzz_$name -max_total_time="$seconds" -timeout=20 -rss_limit_mb=2048 -max_len=16384 \
      -print_final_stats=1 -artifact_prefix="crash-$name-" "$work" "$root/tests/fuzz/corpus/$name" \
      2>&1 | tee "fuzz-$name.log" | grep -E "^#[0-9]+ +(INITED|DONE)|stat::|ERROR|SUMMARY") || status=1
  if ((merge)); then
    (cd "$root/build-fuzz" && ./fuzz_$name -merge=1 "$root/tests/fuzz/corpus/$name" "$work" 2>&1 | tail -n 1)
  fi
done
exit $status
