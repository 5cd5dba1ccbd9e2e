#!/usr/bin/env bash
# Builds the libFuzzer targets of tests/fuzz/ with clang (ASan + UBSan) in build-fuzz/ and runs
# each for FUZZ_SECONDS (default 600) on a corpus seeded from configs/, tests/fuzz/seeds/ and
# (dataset) a tiny dataset made by build/bin/orpose when it exists.
#   scripts/fuzz.sh [target...]      targets: config dataset bvh table openpose toml opencv npy
#                                    ground_truth sensors (default: all)
# Findings (crash-*, leak-*, timeout-*, oom-*) land in build-fuzz/fuzz/findings/<target>/.
# The fuzzers run at nice 19 (FUZZ_NICE) so that they take only idle CPU on a shared machine;
# FUZZ_TIMEOUT (s, default 10) is the wall-clock limit per input: raise it on a loaded machine.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BUILD="${FUZZ_BUILD_DIR:-$ROOT/build-fuzz}"
SECONDS_PER_TARGET="${FUZZ_SECONDS:-600}"
TARGETS=("$@")
[ ${#TARGETS[@]} -eq 0 ] && TARGETS=(config dataset bvh table openpose toml opencv npy ground_truth sensors)
SEEDS="$ROOT/tests/fuzz/seeds"

if [ -z "${FUZZ_NO_BUILD:-}" ]; then  # FUZZ_NO_BUILD=1: run what is built (parallel runs)
  CC=clang CXX=clang++ cmake -S "$ROOT" -B "$BUILD" -DCMAKE_BUILD_TYPE=Release -DORPOSE_FUZZ=ON \
    >/dev/null
  cmake --build "$BUILD" -j"${JOBS:-2}" --target "${TARGETS[@]/%/_fuzzer}"
fi

for target in "${TARGETS[@]}"; do
  corpus="$BUILD/fuzz/corpus/$target"
  findings="$BUILD/fuzz/findings/$target"
  mkdir -p "$corpus" "$findings"
  case "$target" in
    config) find "$ROOT/configs" -name '*.yaml' -exec cp {} "$corpus/" \; ;;
    dataset)  # a tiny dataset (2 views, 8×8 heatmaps, 4 frames) from the normal build's CLI
      if [ -x "$ROOT/build/bin/orpose" ] && [ ! -e "$corpus/tiny.h5" ]; then
        "$ROOT/build/bin/orpose" synth --config "$ROOT/configs/sim/builtin.yaml" \
          --out "$corpus/tiny.h5" --set 'crop={heatmap_size: 8}' --set motion.subsample=60 \
          --set 'rig.cameras=[cam1, cam3]' >/dev/null
      fi ;;
    bvh) cp "$SEEDS"/*.bvh "$corpus/" ;;
    table) cp "$SEEDS"/two_joints.txt "$corpus/" ;;
    openpose) cp "$SEEDS"/*.json "$corpus/" ;;
    toml) cp "$SEEDS"/*.toml "$corpus/" ;;
    opencv) cp "$SEEDS"/camera.yml "$SEEDS"/calibration.txt "$corpus/" ;;
    npy) cp "$SEEDS"/*.npy "$SEEDS"/*.npz "$corpus/" ;;
    ground_truth) cp "$SEEDS"/gt.csv "$SEEDS"/gt.trc "$SEEDS"/gt_skel_gbl_pos.txt "$corpus/" ;;
    sensors) cp "$SEEDS"/*.sensors "$SEEDS"/*_calib_imu_*.txt "$corpus/" ;;
  esac
  max_len=65536
  [ "$target" = dataset ] && max_len=262144
  echo "== $target: ${SECONDS_PER_TARGET} s" >&2
  ASAN_OPTIONS="detect_leaks=0:${ASAN_OPTIONS:-}" nice -n "${FUZZ_NICE:-19}" \
    "$BUILD/fuzz/${target}_fuzzer" "$corpus" -max_total_time="$SECONDS_PER_TARGET" \
    -max_len="$max_len" -rss_limit_mb=2048 -timeout="${FUZZ_TIMEOUT:-10}" -artifact_prefix="$findings/" \
    -print_final_stats=1 2>&1 | grep -E "^(#[0-9]+.*DONE|stat::number_of_executed_units|stat::peak_rss_mb|==.*ERROR|SUMMARY)" || true
  echo "findings: $(ls "$findings" | wc -l) in $findings" >&2
done
