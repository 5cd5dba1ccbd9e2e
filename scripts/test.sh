#!/usr/bin/env bash
# Installs what is missing, builds in build/ and runs every test.
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
orpose_install_dependencies
orpose_build
cd "$BUILD_DIR"
ctest --output-on-failure -j"$JOBS" "$@"
BUILD_DIR="$BUILD_DIR" "$ORPOSE_ROOT/scripts/test_slurm.sh"
