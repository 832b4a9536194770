#!/usr/bin/env bash
# Installs, builds and runs the main job: the mixer benchmark (all flags pass through).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
./build/scenarios/bench_mixer "$@"
