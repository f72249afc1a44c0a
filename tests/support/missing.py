#!/usr/bin/env python3
"""missing.py REASON: stands in for a test that this configuration could
not build (CMake found no JUnit, say): CTest reports it skipped with the
reason, or, under SM_REQUIRE_ALL, failed (require.py)."""
import sys

import require

if __name__ == "__main__":
    sys.exit(require.exit_code(" ".join(sys.argv[1:]) or "a part this test needs was not found at configure time"))
