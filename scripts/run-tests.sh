#!/usr/bin/env bash
# Installs, builds and runs the whole test suite (ctest, two tests at a time:
# each test sets its own thread count). MIXSTRESS_CC, MIXSTRESS_CXX and
# MIXSTRESS_BUILD_DIR as for scripts/build.sh.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
ctest --test-dir "${MIXSTRESS_BUILD_DIR:-build}" --output-on-failure -j2
