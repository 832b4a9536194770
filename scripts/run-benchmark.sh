#!/usr/bin/env bash
# Installs, builds and runs the mixer benchmark (all flags pass through).
# MIXSTRESS_CC, MIXSTRESS_CXX and MIXSTRESS_BUILD_DIR as for scripts/build.sh.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
"./${MIXSTRESS_BUILD_DIR:-build}/scenarios/bench_mixer" "$@"
