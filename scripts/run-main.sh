#!/usr/bin/env bash
# Installs, builds and runs the main job: the agitated bed, reference case
# (all flags pass through; --help lists them).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
./build/scenarios/agitated_bed "$@"
