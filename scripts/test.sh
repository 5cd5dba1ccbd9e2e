#!/usr/bin/env bash
# Installs what is missing, builds in build/ and runs every test.
#   scripts/test.sh --sanitize [ctest args]: the same in build-sanitize/ with ASan + UBSan
#   (docs/reliability.md).
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
if [ "${1:-}" = "--sanitize" ]; then
  shift
  BUILD_DIR="${SANITIZE_BUILD_DIR:-$ORPOSE_ROOT/build-sanitize}"
  # -O1, as the sanitizers advise: about half the compile time of -O3 for Ceres/Eigen code.
  cmake -S "$ORPOSE_ROOT" -B "$BUILD_DIR" -DORPOSE_SANITIZE=ON \
    -DCMAKE_CXX_FLAGS_RELEASE="-O1 -DNDEBUG" -DCMAKE_C_FLAGS_RELEASE="-O1 -DNDEBUG" >/dev/null
  # Leak checking is off: HDF5, glog and gflags keep process-lifetime allocations.
  export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=0:strict_string_checks=1}"
  export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
fi
orpose_install_dependencies
orpose_build
cd "$BUILD_DIR"
ctest --output-on-failure -j"$JOBS" "$@"
BUILD_DIR="$BUILD_DIR" "$ORPOSE_ROOT/scripts/test_slurm.sh"
