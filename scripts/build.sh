#!/usr/bin/env bash
# Configures and builds scenelab into build/ (or $SCENELAB_BUILD_DIR) with the given extra
# CMake arguments. Used by the README's Quick start and by .ci/run.
set -euo pipefail
cd "$(dirname "$0")/.."
build_dir=${SCENELAB_BUILD_DIR:-build}
jobs=${SCENELAB_JOBS:-$(nproc)}
cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=Release -DSCENELAB_WERROR=ON "$@"
cmake --build "$build_dir" -j "$jobs"
