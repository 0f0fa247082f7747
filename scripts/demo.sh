#!/usr/bin/env bash
# The demo from nothing: install (with the Python venv of the plots), build (Release), run
# `tandem demo`.
# Usage: scripts/demo.sh [demo arguments]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
scripts/setup.sh --tools
cmake --preset release >/dev/null
cmake --build --preset release --target tandem
# OpenBLAS's threads only spin against MUMPS on small machines: one thread is faster.
OPENBLAS_NUM_THREADS=1 build/release/apps/tandem demo "$@"
