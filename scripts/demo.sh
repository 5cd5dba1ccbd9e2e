#!/usr/bin/env bash
# Installs what is missing, builds, synthesizes the built-in dataset (procedural motion, no
# external data needed) and runs the demo experiment on it without and with ORN fusion,
# printing the results tables; then draws one frame before and after the fusion.
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
orpose_install_dependencies
orpose_build --target orpose
cd "$ORPOSE_ROOT"
ORPOSE="$BUILD_DIR/bin/orpose"
mkdir -p data
"$ORPOSE" synth --config configs/sim/builtin.yaml --out data/builtin.h5
echo
echo "== without fusion (SN heatmaps) =="
"$ORPOSE" run --config configs/experiments/demo.yaml --out results/demo
echo
echo "== with ORN cross-view fusion =="
"$ORPOSE" run --config configs/experiments/demo.yaml --set fusion.type=orn_cross_view \
  --out results/demo_orn
echo
echo "== one frame's heatmaps before and after fusion (the paper's Fig. 4) =="
"$ORPOSE" figure --data data/builtin.h5 --frame 40 --out results/demo_fusion.png
