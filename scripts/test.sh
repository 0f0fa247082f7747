#!/usr/bin/env bash
# The whole test suite from nothing: install, configure (warnings are errors), build, run.
# Usage: scripts/test.sh [extra ctest arguments, e.g. -R dynamics]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
scripts/setup.sh --test
cmake --preset ci -DTANDEM_PYTHON="$root/.venv/bin/python" >/dev/null
cmake --build --preset ci
ctest --preset ci --timeout 900 "$@"
