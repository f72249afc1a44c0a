#!/usr/bin/env bash
# Sets up, builds, plans every shared case with selfmotion-plan and prints a
# table of the answers.  The full JSON results land in build/demo/.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
"$root/tools/setup.sh"
"$root/tools/build.sh" >/dev/null
cases=${SM_CASES_DIR:-$root/../shared/cases}
out=$root/build/demo
mkdir -p "$out"
for c in "$cases"/*.json; do
  name=$(basename "$c" .json)
  # Exit code 1 (infeasible) is an answer, not a failure.
  rc=0; "$root/build/selfmotion-plan" "$c" >"$out/$name.json" || rc=$?
  [ "$rc" -le 1 ] || { echo "demo: $name failed with exit code $rc" >&2; exit 1; }
done
"$root/.venv/bin/python" - "$out"/*.json <<'PY'
import json, sys
print(f"{'case':<20} {'status':<11} {'a6':>12} {'objective':>10} {'flags':<12} {'ms':>7}")
for path in sys.argv[1:]:
    r = json.load(open(path))
    print(f"{r['name']:<20} {r['status']:<11} {r['a6']:>12.5f} {r['objective']:>10.6f} "
          f"{r['flag_names'] or '-':<12} {1e3 * r['solve_seconds']:>7.2f}")
PY
echo "results: $out"
