#!/usr/bin/env bash
# Installs the Debian packages, configures and builds (Release) into build/.
# The compiler is Clang: on the mixer benchmark it is 15-20 % faster than
# GCC 12 with the same sources (docs/performance.md). GCC builds and passes
# the tests too: MIXSTRESS_CC=gcc MIXSTRESS_CXX=g++; MIXSTRESS_BUILD_DIR
# names another build folder, MIXSTRESS_BUILD_TYPE another build type, and
# MIXSTRESS_CMAKE_ARGS adds options (e.g. "-DMIXSTRESS_WERROR=ON"; the
# options are listed in README.md and docs/ci.md).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
dir=${MIXSTRESS_BUILD_DIR:-build}
# shellcheck disable=SC2086  # the extra options are split on purpose
cmake -S . -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE="${MIXSTRESS_BUILD_TYPE:-Release}" \
  -DCMAKE_C_COMPILER="${MIXSTRESS_CC:-clang}" -DCMAKE_CXX_COMPILER="${MIXSTRESS_CXX:-clang++}" ${MIXSTRESS_CMAKE_ARGS:-} >/dev/null
# MIXSTRESS_BUILD_TARGET: one target instead of all (e.g. unit_tests).
cmake --build "$dir" ${MIXSTRESS_BUILD_TARGET:+--target "$MIXSTRESS_BUILD_TARGET"}
