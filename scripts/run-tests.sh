#!/usr/bin/env bash
# Installs, builds and runs the whole test suite (ctest, two tests at a time:
# each test sets its own thread count).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
ctest --test-dir build --output-on-failure -j2
