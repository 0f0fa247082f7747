#!/usr/bin/env bash
# The whole test suite from nothing: install, configure (warnings are errors), build, run every
# test; then the sanitizer stages (docs/testing.md: Sanitizers), each building only what it runs:
#   ASan + UBSan  the debug preset (-O1): the unit tests and the fuzz harnesses' replay of their
#                 seeds and regressions, but for the few too slow under ASan (debug-unit presets)
#   TSan          the tsan preset: the daemon's threaded tests (planner.Daemon*)
# Usage: scripts/test.sh [extra ctest arguments, e.g. -R dynamics]   (for the main run only)
# TANDEM_NO_SANITIZERS=1 runs the main stage alone (a quick local run); CI runs them all.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
scripts/setup.sh --test
cmake --preset ci -DTANDEM_PYTHON="$root/.venv/bin/python" >/dev/null
cmake --build --preset ci
ctest --preset ci --timeout 900 "$@"
if [[ -n ${TANDEM_NO_SANITIZERS:-} ]]; then
  exit 0
fi

cmake --preset debug -DTANDEM_PYTHON="$root/.venv/bin/python" >/dev/null
cmake --build --preset debug-unit
ctest --preset debug-unit

cmake --preset tsan -DTANDEM_PYTHON="$root/.venv/bin/python" >/dev/null
cmake --build --preset tsan
ctest --preset tsan --timeout 900
