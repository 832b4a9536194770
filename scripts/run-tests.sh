#!/usr/bin/env bash
# Installs, builds and runs the whole test suite (ctest, two tests at a time:
# each test sets its own thread count). MIXSTRESS_CC, MIXSTRESS_CXX,
# MIXSTRESS_BUILD_DIR, MIXSTRESS_BUILD_TYPE and MIXSTRESS_CMAKE_ARGS as for
# scripts/build.sh; MIXSTRESS_CTEST_ARGS adds ctest options (e.g. "-LE long").
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
# shellcheck disable=SC2086
ctest --test-dir "${MIXSTRESS_BUILD_DIR:-build}" --output-on-failure -j2 ${MIXSTRESS_CTEST_ARGS:-}
