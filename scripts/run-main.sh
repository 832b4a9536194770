#!/usr/bin/env bash
# Installs, builds and runs the main job: the agitated bed, reference case
# (all flags pass through; --help lists them). MIXSTRESS_CC, MIXSTRESS_CXX
# and MIXSTRESS_BUILD_DIR as for scripts/build.sh.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
"./${MIXSTRESS_BUILD_DIR:-build}/scenarios/agitated_bed" "$@"
